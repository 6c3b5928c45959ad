#include "gerosim/core/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

#include "gerosim/core/error.hpp"

namespace gerosim {

namespace {

// Locks this process holds, by the lock file's device and inode, with how many FolderLocks share
// each: flock is per open file, so a second flock of the same file from this process (a result
// set opened inside a run's lock) would wait for itself.
struct Held {
  int fd = -1;
  int users = 0;
  pid_t pid = 0;  // a child forked while the lock was held inherits the entry, not the lock
};
std::mutex held_mutex;
std::map<std::pair<dev_t, ino_t>, Held> held;

// Opens the lock file without following a symlink and refuses anything but a plain file with
// one name: a planted link must not make the lock's truncation clobber another file.
int open_lock_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) {
    const int saved = errno;
    if (saved == ELOOP)
      throw IoError(fmt::format("{}: the lock file is a symlink; remove it (gerosim never follows links for its lock)",
                                path.string()));
    throw IoError(fmt::format("{}: cannot open the lock file: {}", path.string(), std::strerror(saved)));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode) || info.st_nlink != 1) {
    ::close(fd);
    throw IoError(fmt::format("{}: the lock file is not a plain file with one name (a hard link or special file); "
                              "remove it",
                              path.string()));
  }
  return fd;
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& folder, const std::string& holder, Wait wait,
                       const std::string& name) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder.string(), ec.message()));
  const std::filesystem::path path = folder / name;
  const int fd = open_lock_file(path);
  struct stat info {};
  ::fstat(fd, &info);
  key_ = {info.st_dev, info.st_ino};
  const std::lock_guard<std::mutex> guard(held_mutex);
  if (auto it = held.find(key_); it != held.end()) {
    if (it->second.pid == ::getpid()) {
      ::close(fd);
      ++it->second.users;
      return;
    }
    held.erase(it);  // the parent's: this process must take the lock itself
  }
  if (::flock(fd, LOCK_EX | (wait == Wait::no ? LOCK_NB : 0)) != 0) {
    const int saved = errno;
    char text[512] = {};
    const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
    ::close(fd);
    if (saved == EWOULDBLOCK)
      throw IoError(fmt::format("{}: the folder is in use by another gerosim process ({}); wait for it to finish or "
                                "choose another output folder",
                                folder.string(), n > 0 ? std::string(text, static_cast<std::size_t>(n)) : "unknown"));
    throw IoError(fmt::format("{}: cannot lock: {}", path.string(), std::strerror(saved)));
  }
  held[key_] = {fd, 1, ::getpid()};
  const std::string me = fmt::format("pid {}, {}", static_cast<long>(::getpid()), holder);
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, me.data(), me.size(), 0) < 0) {
    // The lock holds without the note; only the other process's message loses the pid.
  }
}

FolderLock::~FolderLock() {
  const std::lock_guard<std::mutex> guard(held_mutex);
  auto it = held.find(key_);
  if (it == held.end() || it->second.pid != ::getpid() || --it->second.users > 0) return;
  ::close(it->second.fd);  // closing releases the flock
  held.erase(it);
}

}  // namespace gerosim
