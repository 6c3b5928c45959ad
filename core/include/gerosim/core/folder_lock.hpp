#pragma once
// Advisory locks on an output folder (flock on FOLDER/.gerosim.lock), held by the process for as
// long as the object lives and released by the kernel when the process dies, so a killed run
// never leaves a stale lock. The lock file is opened without following symlinks. Within one
// process the same lock may be taken again (a result set inside a run's lock): it is shared, and
// released when the last holder goes.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <utility>

namespace gerosim {

class FolderLock {
public:
  enum class Wait { no, yes };
  /// Takes the exclusive lock `name` (".gerosim.lock" by default) in `folder`, creating both.
  /// With Wait::no, throws IoError at once when another process holds it, naming that process
  /// (its pid and command, which the holder writes into the lock file) and what to do.
  FolderLock(const std::filesystem::path& folder, const std::string& holder, Wait wait = Wait::no,
             const std::string& name = ".gerosim.lock");
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

private:
  std::pair<dev_t, ino_t> key_{};
};

}  // namespace gerosim
