#pragma once
// Safe file output and input (docs/output-integrity.md).
//
// Every output goes to a temporary file beside its target, is flushed and fsync'ed, then renamed
// over the target and the folder fsync'ed, so that a crash or a full disk never leaves a half-
// written result where a good one used to be. The target must be a regular file or absent: a
// device, FIFO, socket or folder is refused; a symlink is followed and its target replaced (in
// the target's folder). An output that is one of the process's inputs (any file opened through
// open_input_file or registered with register_input) is refused. Temporary files are removed on
// every exit path (exceptions, SIGINT, SIGTERM, SIGHUP); those of killed runs are recognised by
// their name and dead process id and removed by the next write in their folder.
#include <filesystem>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace gerosim {

/// Calls write(stream) on a temporary file in the target's folder and renames it to path.
/// Creates missing parent folders. Throws IoError naming the path and the OS's reason.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

/// Convenience overload for text already in memory.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

/// Where an output to `path` really goes (a symlink's final target), after the checks above.
/// Throws IoError for a path that must not be written.
std::filesystem::path checked_output_path(const std::filesystem::path& path);

/// Records a file this process reads, so that no output replaces it.
void register_input(const std::filesystem::path& path);

/// Checks that `path` names an existing regular file (following symlinks) and registers it as
/// an input. `what` ("table", "case file") goes into the message. Throws IoError: "not found",
/// "is a directory", "is not a regular file".
void require_input_file(const std::filesystem::path& path, const std::string& what);

class FolderLock;

/// A set of files written together into one folder (a run's or sweep's results): the folder's
/// manifest.json, listing every file with its size and SHA-256, is removed when the set is
/// opened and written last by commit(), so a folder with a manifest that matches its files holds
/// one complete set, and one without (or with a mismatch) holds a partial or mixed one.
///
/// While a ResultSet is alive, every file that write_file_atomically() puts into its folder (or
/// below it) joins the set, with the size and digest of the bytes written, so that library code
/// writing plots and tables needs no change. A set holds the folder's ".gerosim-outputs.lock"
/// while it lives (another process's set waits). It replaces or removes only files that an
/// earlier set in the folder wrote (its manifest, or the claims of one killed before it): a
/// user's own files in the folder are never touched.
class ResultSet {
public:
  /// Reads the earlier set's file list from `folder`/manifest.json, removes the manifest (the
  /// set is incomplete from now on) and creates the folder. `kind` names the producer
  /// ("gerosim-solve run").
  ResultSet(std::filesystem::path folder, std::string kind);
  ~ResultSet();
  ResultSet(const ResultSet&) = delete;
  ResultSet& operator=(const ResultSet&) = delete;
  /// Records a file written by other means (it must exist).
  void add_existing(const std::string& name);
  /// Keeps every file of the earlier set (but `except`) in this one, as written: a set that
  /// adds a file to a finished one (gerosim-solve report).
  void keep_earlier(const std::string& except = "");
  /// Removes the files the earlier set listed and this one did not write (a run without a
  /// bearing writes no orbit.svg), then writes manifest.json last.
  void commit();
  const std::filesystem::path& folder() const { return folder_; }
  /// Called by write_file_atomically before it writes into the folder: a file that exists there
  /// and that no earlier set of gerosim's lists (a user's own) is refused with IoError, never
  /// replaced. The claim is saved at once (FOLDER/.gerosim-set.list), so that a run killed
  /// before its manifest leaves the names of what it wrote for the next one.
  void claim(const std::filesystem::path& target);
  /// Called by write_file_atomically for every file it writes.
  void record(const std::filesystem::path& written, std::uintmax_t bytes, const std::string& sha256);

private:
  struct File {
    std::string name;
    std::uintmax_t bytes = 0;
    std::string sha256;
  };
  std::optional<std::string> name_in_set(const std::filesystem::path& written) const;
  void start_claims();
  std::filesystem::path folder_;
  std::string kind_;
  std::unique_ptr<FolderLock> lock_;
  int claims_fd_ = -1;  ///< FOLDER/.gerosim-set.list, appended to by claim()
  std::vector<std::string> earlier_;  ///< files of earlier sets: the only ones it may replace or remove
  std::vector<std::string> claims_;   ///< files this set has begun to write
  std::vector<File> files_;
};

/// Removes the files that `folder`/manifest.json lists, and the manifest (a study's --fresh):
/// nothing else in the folder.
void remove_result_set(const std::filesystem::path& folder);

/// Checks `folder`/manifest.json against the files beside it; throws IoError naming the first
/// file that is missing or differs (or the missing manifest). Returns the manifest's "kind".
std::string verify_result_set(const std::filesystem::path& folder);

}  // namespace gerosim
