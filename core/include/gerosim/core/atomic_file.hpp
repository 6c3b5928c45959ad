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
#include <functional>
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

/// A set of files written together into one folder (a run's or sweep's results): the folder's
/// manifest.json, listing every file with its size and SHA-256, is removed when the set is
/// opened and written last by commit(), so a folder with a manifest that matches its files holds
/// one complete set, and one without (or with a mismatch) holds a partial or mixed one.
///
/// While a ResultSet is alive, every file that write_file_atomically() puts into its folder (or
/// below it) joins the set, so that library code writing plots and tables needs no change.
class ResultSet {
public:
  /// Removes `folder`/manifest.json (the set is incomplete from now on) and creates the folder.
  /// `kind` names the producer ("gerosim-solve run").
  ResultSet(std::filesystem::path folder, std::string kind);
  ~ResultSet();
  ResultSet(const ResultSet&) = delete;
  ResultSet& operator=(const ResultSet&) = delete;
  /// Records a file written by other means (it must exist).
  void add_existing(const std::string& name);
  /// Writes manifest.json last. Files of an earlier set that this one did not write are removed
  /// first when `remove_others` is set, so that the folder never mixes two runs.
  void commit(const std::vector<std::string>& remove_others = {});
  const std::filesystem::path& folder() const { return folder_; }
  /// Called by write_file_atomically for every file it writes.
  void record(const std::filesystem::path& written);

private:
  std::filesystem::path folder_;
  std::string kind_;
  std::vector<std::string> files_;
};

/// Checks `folder`/manifest.json against the files beside it; throws IoError naming the first
/// file that is missing or differs (or the missing manifest). Returns the manifest's "kind".
std::string verify_result_set(const std::filesystem::path& folder);

}  // namespace gerosim
