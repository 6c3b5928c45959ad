#include "gerosim/core/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "gerosim/core/error.hpp"

namespace gerosim {

FolderLock::FolderLock(const std::filesystem::path& folder, const std::string& holder, Wait wait,
                       const std::string& name) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", folder.string(), ec.message()));
  const std::filesystem::path path = folder / name;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(fmt::format("{}: cannot open the lock file: {}", path.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | (wait == Wait::no ? LOCK_NB : 0)) != 0) {
    const int saved = errno;
    char text[512] = {};
    const ssize_t n = ::pread(fd_, text, sizeof text - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (saved == EWOULDBLOCK)
      throw IoError(fmt::format("{}: the folder is in use by another gerosim process ({}); wait for it to finish or "
                                "choose another output folder",
                                folder.string(), n > 0 ? std::string(text, static_cast<std::size_t>(n)) : "unknown"));
    throw IoError(fmt::format("{}: cannot lock: {}", path.string(), std::strerror(saved)));
  }
  const std::string me = fmt::format("pid {}, {}", static_cast<long>(::getpid()), holder);
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, me.data(), me.size(), 0) < 0) {
    // The lock holds without the note; only the other process's message loses the pid.
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

}  // namespace gerosim
