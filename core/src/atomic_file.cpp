#include "gerosim/core/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <streambuf>

#include "gerosim/core/error.hpp"
#include "gerosim/core/folder_lock.hpp"
#include "gerosim/core/json_limits.hpp"
#include "gerosim/core/sha256.hpp"

namespace gerosim {

namespace fs = std::filesystem;

namespace {

// Inputs of this process, by device and inode (a path can name a file in many ways).
std::mutex inputs_mutex;
std::set<std::pair<dev_t, ino_t>> inputs;

// Temporary files being written, for the signal handler: a fixed table of C strings, because a
// handler may only call async-signal-safe functions (unlink, _exit, raise).
constexpr int max_pending = 64;
char pending_paths[max_pending][4096];
std::atomic<bool> pending_used[max_pending];

void remove_pending_and_reraise(int signal_number) {
  for (int i = 0; i < max_pending; ++i)
    if (pending_used[i].load()) ::unlink(pending_paths[i]);
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

void install_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int s : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      ::sigaction(s, nullptr, &old);
      if (old.sa_handler == SIG_DFL) ::signal(s, remove_pending_and_reraise);
    }
  });
}

int add_pending(const fs::path& path) {
  install_handlers_once();
  const std::string text = path.string();
  if (text.size() >= sizeof pending_paths[0]) return -1;
  for (int i = 0; i < max_pending; ++i) {
    bool expected = false;
    if (pending_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(pending_paths[i], text.c_str(), text.size() + 1);
      return i;
    }
  }
  return -1;
}
void drop_pending(int slot) {
  if (slot >= 0) pending_used[slot].store(false);
}

// Temporary names: ".NAME.gerosim-tmp.PID.N" beside the target.
constexpr std::string_view temp_marker = ".gerosim-tmp.";
// A result set's list of the files it claimed, until its manifest replaces it.
// A set's names while it is being written: one JSON string per line, appended as it claims them.
constexpr const char* claimed_list_name = ".gerosim-set.list";

// Removes temporary files in `folder` left by processes that no longer run.
void remove_stale_temporaries(const fs::path& folder) {
  std::error_code ec;
  for (fs::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto at = name.find(temp_marker);
    if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
    const std::string rest = name.substr(at + temp_marker.size());
    const long pid = std::strtol(rest.c_str(), nullptr, 10);
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

void fsync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.empty() ? "." : path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::string reason() { return std::strerror(errno); }

// "write failed: REASON (HINT)" with the hint that fits the error.
std::string write_failure(const fs::path& file, int error) {
  const char* hint = error == EFBIG    ? "a file-size limit is set: see ulimit -f"
                     : error == ENOSPC ? "the disk is full"
                     : error == EDQUOT ? "the disk quota is used up"
                                       : nullptr;
  return fmt::format("{}: write failed: {}{}", file.string(), std::strerror(error), hint ? fmt::format(" ({})", hint) : "");
}

std::mutex sets_mutex;
std::vector<ResultSet*> active_sets;

// Fault injection for the tests (docs/output-integrity.md): GEROSIM_TEST_KILL_AT_RENAME=N kills
// the process with SIGKILL just before its N-th rename into place.
void maybe_killed_at_rename() {
  // Read at every rename (not once): a test sets it in a forked child.
  const char* v = std::getenv("GEROSIM_TEST_KILL_AT_RENAME");
  if (!v) return;
  static std::atomic<long> renames{0};
  if (++renames == std::strtol(v, nullptr, 10)) ::raise(SIGKILL);
}

}  // namespace

fs::path checked_output_path(const fs::path& requested) {
  fs::path path = requested;
  // A symlink is followed (to any depth) and its final target replaced.
  for (int hops = 0; hops < 40; ++hops) {
    struct stat link {};
    if (::lstat(path.c_str(), &link) != 0 || !S_ISLNK(link.st_mode)) break;
    std::error_code ec;
    const fs::path target = fs::read_symlink(path, ec);
    if (ec) throw IoError(fmt::format("{}: cannot read the symlink: {}", requested.string(), ec.message()));
    path = target.is_absolute() ? target : path.parent_path() / target;
  }
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {
    const char* kind = S_ISDIR(info.st_mode)    ? "a folder"
                       : S_ISCHR(info.st_mode)  ? "a character device"
                       : S_ISBLK(info.st_mode)  ? "a block device"
                       : S_ISFIFO(info.st_mode) ? "a FIFO"
                       : S_ISSOCK(info.st_mode) ? "a socket"
                                                : nullptr;
    if (kind)
      throw IoError(fmt::format("{}: is {}; outputs go to regular files only (nothing was written)",
                                requested.string(), kind));
    const std::lock_guard<std::mutex> lock(inputs_mutex);
    if (inputs.count({info.st_dev, info.st_ino}))
      throw IoError(fmt::format("{}: is one of this run's inputs; choose another output path (nothing was written)",
                                requested.string()));
  }
  return path;
}

void register_input(const fs::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  inputs.insert({info.st_dev, info.st_ino});
}

void require_input_file(const fs::path& path, const std::string& what) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    throw IoError(fmt::format("{}: file not found (the {}: {})", path.string(), what, reason()));
  if (S_ISDIR(info.st_mode)) throw IoError(fmt::format("{}: the {} is a folder, not a file", path.string(), what));
  if (!S_ISREG(info.st_mode))
    throw IoError(fmt::format("{}: the {} is not a regular file (a device, FIFO or socket)", path.string(), what));
  register_input(path);
}

namespace {

// A stream buffer over a file descriptor that hashes what it writes, so that a result set's
// manifest records the bytes this process wrote, not whatever is on disk when it is committed.
class HashingFileBuffer : public std::streambuf {
public:
  explicit HashingFileBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof buffer_); }
  int error() const { return error_; }
  std::uintmax_t bytes() const { return bytes_; }
  std::string digest() { return hash_.hex(); }

protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

private:
  bool drain() {
    for (const char* at = pbase(); at < pptr();) {
      const ssize_t n = ::write(fd_, at, static_cast<std::size_t>(pptr() - at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = n < 0 ? errno : ENOSPC;
        return false;
      }
      hash_.update(at, static_cast<std::size_t>(n));
      bytes_ += static_cast<std::uintmax_t>(n);
      at += n;
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return true;
  }
  int fd_;
  int error_ = 0;
  std::uintmax_t bytes_ = 0;
  Sha256 hash_;
  char buffer_[1 << 16];
};

// Creates the temporary file beside the target with a name nobody can predict, never through a
// symlink and never over an existing file (O_EXCL | O_NOFOLLOW), so that a link planted in a
// shared folder cannot redirect the write.
int create_temporary(const fs::path& folder, const fs::path& target, fs::path& temporary) {
  static std::atomic<unsigned> counter{0};
  thread_local std::mt19937 random{std::random_device{}()};
  for (int attempt = 0; attempt < 64; ++attempt) {
    temporary = folder / fmt::format(".{}{}{}.{}.{:08x}", target.filename().string(), temp_marker,
                                     static_cast<long>(::getpid()), counter++, static_cast<unsigned>(random()));
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) break;
  }
  throw IoError(fmt::format("{}: cannot write here: {}", target.string(), reason()));
}

struct Written {
  std::uintmax_t bytes = 0;
  std::string sha256;
};

// Writes the temporary file to its end (and onto the disk if `sync`); throws IoError naming `requested`.
Written write_and_sync(int fd, const fs::path& requested, const std::function<void(std::ostream&)>& write, bool sync) {
  HashingFileBuffer buffer(fd);
  std::ostream out(&buffer);
  write(out);
  out.flush();
  if (!out || buffer.error() != 0)
    throw IoError(write_failure(requested, buffer.error() ? buffer.error() : EIO));
  if (sync && ::fsync(fd) != 0) throw IoError(write_failure(requested, errno));
  return {buffer.bytes(), buffer.digest()};
}

}  // namespace

namespace {

// What is written: a result file joins the result sets open on its folder (which may refuse it
// first) and goes onto the disk before its rename; a set's own list of claims only has to survive
// a killed process, not a power cut, so it skips the fsyncs (a plot of 3600 VTK frames writes it
// 3600 times) and the fault injection.
enum class WriteKind { result_file, set_bookkeeping };

void write_atomically(const fs::path& requested, const std::function<void(std::ostream&)>& write, WriteKind what) {
  const bool in_sets = what == WriteKind::result_file;
  const fs::path path = checked_output_path(requested);
  if (in_sets) {
    const std::lock_guard<std::mutex> lock(sets_mutex);
    for (ResultSet* set : active_sets) set->claim(requested);
  }
  std::error_code ec;
  const fs::path folder = path.parent_path();
  if (!folder.empty()) fs::create_directories(folder, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder.string(), ec.message()));
  remove_stale_temporaries(folder);
  fs::path temporary;
  const int fd = create_temporary(folder, requested, temporary);
  const int slot = add_pending(temporary);
  Written written;
  try {
    try {
      written = write_and_sync(fd, requested, write, in_sets);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0)
      throw IoError(write_failure(requested, errno));
    if (in_sets) maybe_killed_at_rename();
    fs::rename(temporary, path, ec);
    if (ec) throw IoError(fmt::format("{}: cannot rename into place: {}", requested.string(), ec.message()));
    if (in_sets) fsync_path(folder, true);
  } catch (...) {
    fs::remove(temporary, ec);
    drop_pending(slot);
    throw;
  }
  drop_pending(slot);
  if (!in_sets) return;
  const std::lock_guard<std::mutex> lock(sets_mutex);
  for (ResultSet* set : active_sets) set->record(requested, written.bytes, written.sha256);
}

}  // namespace

void write_file_atomically(const fs::path& requested, const std::function<void(std::ostream&)>& write, bool) {
  write_atomically(requested, write, WriteKind::result_file);
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  write_file_atomically(path, [&](std::ostream& out) { out << contents; }, true);
}

namespace {

// The files an earlier set in `folder` listed: the only ones a new set may remove. Names that
// leave the folder (absolute, "..") are ignored, so that an edited manifest cannot aim a removal
// elsewhere; an unreadable manifest lists nothing.
void add_if_inside(std::vector<std::string>& names, const std::string& text) {
  const fs::path name = text;
  const bool inside = !name.empty() && name.is_relative() &&
                      std::none_of(name.begin(), name.end(), [](const fs::path& part) { return part == ".."; });
  if (inside && std::find(names.begin(), names.end(), name.generic_string()) == names.end())
    names.push_back(name.generic_string());
}

std::vector<std::string> files_of_manifest(const fs::path& manifest) {
  std::vector<std::string> names;
  std::ifstream in(manifest, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!json_depth_within(text, max_json_depth)) return names;
  const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_object() || !parsed.contains("files") || !parsed["files"].is_array()) return names;
  for (const auto& file : parsed["files"]) {
    if (file.is_object() && file.contains("name") && file["name"].is_string()) add_if_inside(names, file["name"].get<std::string>());
  }
  return names;
}

// The names in a set's claims list (a line that is not one JSON string is skipped: the last one
// of a killed set may be cut short).
std::vector<std::string> files_of_claims(const fs::path& list) {
  std::vector<std::string> names;
  std::ifstream in(list, std::ios::binary);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json name = nlohmann::json::parse(line, nullptr, false);
    if (name.is_string()) add_if_inside(names, name.get<std::string>());
  }
  return names;
}

std::vector<std::string> files_of_list(const fs::path& list) {
  return list.filename() == claimed_list_name ? files_of_claims(list) : files_of_manifest(list);
}

// Removes a file an earlier set wrote (never a folder or a link's target) and then its folders
// below the set's folder if that left them empty.
void remove_earlier_file(const fs::path& folder, const std::string& name) {
  std::error_code ec;
  const fs::path path = folder / name;
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return;
  fs::remove(path, ec);
  for (fs::path parent = path.parent_path(); parent != folder && fs::is_empty(parent, ec) && !ec;
       parent = parent.parent_path())
    fs::remove(parent, ec);
}

}  // namespace

ResultSet::ResultSet(fs::path folder, std::string kind) : folder_(std::move(folder)), kind_(std::move(kind)) {
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder_.string(), ec.message()));
  // One writer of a set per folder at a time (other processes wait), so two runs never mix.
  lock_ = std::make_unique<FolderLock>(folder_, kind_, FolderLock::Wait::yes, ".gerosim-outputs.lock");
  // The files gerosim wrote here: the last complete set's, and those a set killed before its
  // manifest had claimed (its list of what it wrote, kept until its commit).
  const fs::path manifest = folder_ / "manifest.json", claimed = folder_ / claimed_list_name;
  earlier_ = files_of_claims(claimed);
  for (const std::string& name : files_of_manifest(manifest)) add_if_inside(earlier_, name);
  start_claims();  // before the manifest goes, so that a kill now loses no name
  if (fs::exists(fs::symlink_status(manifest))) {
    checked_output_path(manifest);
    fs::remove(manifest, ec);
    if (ec) throw IoError(fmt::format("{}: cannot remove the old manifest: {}", manifest.string(), ec.message()));
    fsync_path(folder_, true);
  }
  const std::lock_guard<std::mutex> lock(sets_mutex);
  active_sets.push_back(this);
}

ResultSet::~ResultSet() {
  if (claims_fd_ >= 0) ::close(claims_fd_);
  const std::lock_guard<std::mutex> lock(sets_mutex);
  std::erase(active_sets, this);
}

std::optional<std::string> ResultSet::name_in_set(const fs::path& written) const {
  std::error_code ec;
  const fs::path relative = fs::relative(fs::weakly_canonical(written, ec), fs::weakly_canonical(folder_, ec), ec);
  if (ec || relative.empty() || *relative.begin() == "..") return std::nullopt;
  const std::string name = relative.generic_string();
  if (name == "manifest.json") return std::nullopt;
  return name;
}

void ResultSet::record(const fs::path& written, std::uintmax_t bytes, const std::string& sha256) {
  const std::optional<std::string> name = name_in_set(written);
  if (!name) return;
  std::erase_if(files_, [&](const File& f) { return f.name == *name; });
  files_.push_back({*name, bytes, sha256});
}

void ResultSet::keep_earlier(const std::string& except) {
  for (const std::string& name : earlier_)
    if (name != except) add_existing(name);
}

void ResultSet::add_existing(const std::string& name) {
  if (!fs::is_regular_file(folder_ / name))
    throw IoError(fmt::format("{}: missing from the result set", (folder_ / name).string()));
  record(folder_ / name, fs::file_size(folder_ / name), sha256_file(folder_ / name));
}

void ResultSet::claim(const fs::path& target) {
  const std::optional<std::string> name = name_in_set(target);
  if (!name || std::find(claims_.begin(), claims_.end(), *name) != claims_.end()) return;
  const bool ours = std::find(earlier_.begin(), earlier_.end(), *name) != earlier_.end();
  if (!ours && fs::exists(fs::symlink_status(target)))
    throw IoError(fmt::format("{}: exists and no gerosim result set in {} lists it (a file of yours?): it is left as it "
                              "is; move it, or choose another output folder",
                              target.string(), folder_.string()));
  claims_.push_back(*name);
  // Appended, not rewritten: a plot of 3600 VTK frames claims 3600 names.
  const std::string line = nlohmann::json(*name).dump() + '\n';
  if (::write(claims_fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
    throw IoError(write_failure(folder_ / claimed_list_name, errno));
}

// The claims list starts with the earlier sets' names (written whole, then kept open to append).
void ResultSet::start_claims() {
  write_atomically(
      folder_ / claimed_list_name,
      [&](std::ostream& out) {
        for (const std::string& name : earlier_) out << nlohmann::json(name).dump() << '\n';
      },
      WriteKind::set_bookkeeping);
  claims_fd_ = ::open((folder_ / claimed_list_name).c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
  if (claims_fd_ < 0)
    throw IoError(fmt::format("{}: cannot open for writing: {}", (folder_ / claimed_list_name).string(), reason()));
}

void ResultSet::commit() {
  for (const auto& name : earlier_)
    if (std::none_of(files_.begin(), files_.end(), [&](const File& f) { return f.name == name; }))
      remove_earlier_file(folder_, name);
  nlohmann::json manifest{{"kind", kind_}, {"files", nlohmann::json::array()}};
  for (const File& f : files_) manifest["files"].push_back({{"name", f.name}, {"bytes", f.bytes}, {"sha256", f.sha256}});
  {
    const std::lock_guard<std::mutex> lock(sets_mutex);
    std::erase(active_sets, this);  // the manifest is not part of the set
  }
  write_file_atomically(folder_ / "manifest.json", manifest.dump(2) + "\n");
  ::close(claims_fd_);
  claims_fd_ = -1;
  std::error_code ec;
  fs::remove(folder_ / claimed_list_name, ec);  // the manifest says it all now
}

void remove_result_set(const fs::path& folder) {
  std::error_code ec;
  for (const char* list : {"manifest.json", claimed_list_name}) {
    const fs::path path = folder / list;
    if (!fs::exists(fs::symlink_status(path))) continue;
    for (const auto& name : files_of_list(path)) remove_earlier_file(folder, name);
    fs::remove(path, ec);
  }
}

std::string verify_result_set(const fs::path& folder) {
  const fs::path path = folder / "manifest.json";
  std::ifstream in(path);
  if (!in)
    throw IoError(fmt::format("{}: no manifest.json: the results there are incomplete (a run was killed or "
                              "failed while writing them); run again",
                              folder.string()));
  nlohmann::json manifest;
  try {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!json_depth_within(text, max_json_depth))
      throw IoError(fmt::format("{}: unreadable manifest (nested deeper than {} levels); run again", path.string(),
                                max_json_depth));
    manifest = nlohmann::json::parse(text);
    for (const auto& file : manifest.at("files")) {
      const fs::path f = folder / file.at("name").get<std::string>();
      if (!fs::is_regular_file(f) || fs::file_size(f) != file.at("bytes").get<std::uintmax_t>() ||
          sha256_file(f) != file.at("sha256").get<std::string>())
        throw IoError(fmt::format("{}: does not match {} (missing, changed or from another run): the result set is "
                                  "mixed; run again",
                                  f.string(), path.string()));
    }
    return manifest.at("kind").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: unreadable manifest ({}); run again", path.string(), e.what()));
  }
}

}  // namespace gerosim
