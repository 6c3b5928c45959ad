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
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "gerosim/core/error.hpp"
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

void write_file_atomically(const fs::path& requested, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  static std::atomic<unsigned> counter{0};
  const fs::path path = checked_output_path(requested);
  std::error_code ec;
  const fs::path folder = path.parent_path();
  if (!folder.empty()) fs::create_directories(folder, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder.string(), ec.message()));
  remove_stale_temporaries(folder);
  const fs::path temporary =
      folder / fmt::format(".{}{}{}.{}", path.filename().string(), temp_marker, static_cast<long>(::getpid()), counter++);
  const int slot = add_pending(temporary);
  try {
    {
      std::ofstream out(temporary, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throw IoError(fmt::format("{}: cannot write here: {}", requested.string(), reason()));
      write(out);
      out.flush();
      if (!out) throw IoError(fmt::format("{}: write failed: {} (disk full?)", requested.string(), reason()));
    }
    const int fd = ::open(temporary.c_str(), O_RDONLY);
    if (fd >= 0) {
      const int synced = ::fsync(fd);
      const int saved = errno;
      ::close(fd);
      if (synced != 0)
        throw IoError(fmt::format("{}: write failed: {} (disk full?)", requested.string(), std::strerror(saved)));
    }
    maybe_killed_at_rename();
    fs::rename(temporary, path, ec);
    if (ec) throw IoError(fmt::format("{}: cannot rename into place: {}", requested.string(), ec.message()));
    fsync_path(folder, true);
  } catch (...) {
    fs::remove(temporary, ec);
    drop_pending(slot);
    throw;
  }
  drop_pending(slot);
  const std::lock_guard<std::mutex> lock(sets_mutex);
  for (ResultSet* set : active_sets) set->record(requested);
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  write_file_atomically(path, [&](std::ostream& out) { out << contents; }, true);
}

ResultSet::ResultSet(fs::path folder, std::string kind) : folder_(std::move(folder)), kind_(std::move(kind)) {
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder_.string(), ec.message()));
  const fs::path manifest = folder_ / "manifest.json";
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
  const std::lock_guard<std::mutex> lock(sets_mutex);
  std::erase(active_sets, this);
}

void ResultSet::record(const fs::path& written) {
  std::error_code ec;
  const fs::path relative = fs::relative(fs::weakly_canonical(written, ec), fs::weakly_canonical(folder_, ec), ec);
  if (ec || relative.empty() || *relative.begin() == "..") return;
  const std::string name = relative.generic_string();
  if (name == "manifest.json") return;
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void ResultSet::add_existing(const std::string& name) {
  if (!fs::is_regular_file(folder_ / name))
    throw IoError(fmt::format("{}: missing from the result set", (folder_ / name).string()));
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void ResultSet::commit(const std::vector<std::string>& remove_others) {
  std::error_code ec;
  for (const auto& name : remove_others) {
    const bool written = std::any_of(files_.begin(), files_.end(), [&](const std::string& f) {
      return f == name || f.rfind(name + "/", 0) == 0;
    });
    if (!written) fs::remove_all(folder_ / name, ec);
  }
  nlohmann::json manifest{{"kind", kind_}, {"files", nlohmann::json::array()}};
  for (const auto& name : files_)
    manifest["files"].push_back({{"name", name},
                                 {"bytes", fs::file_size(folder_ / name)},
                                 {"sha256", sha256_file(folder_ / name)}});
  {
    const std::lock_guard<std::mutex> lock(sets_mutex);
    std::erase(active_sets, this);  // the manifest is not part of the set
  }
  write_file_atomically(folder_ / "manifest.json", manifest.dump(2) + "\n");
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
    manifest = nlohmann::json::parse(in);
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
