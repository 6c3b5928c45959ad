#include "gerosim/core/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <fstream>

#include "gerosim/core/error.hpp"

namespace gerosim {

namespace fs = std::filesystem;

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec)
    throw IoError(fmt::format("{}: cannot create folder: {}", path.parent_path().string(),
                              ec.message()));
  const fs::path temporary =
      path.string() + fmt::format(".tmp{}.{}", static_cast<long>(::getpid()), counter++);
  try {
    std::ofstream out(temporary, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw IoError(fmt::format("{}: cannot open for writing", temporary.string()));
    write(out);
    out.flush();
    if (!out) throw IoError(fmt::format("{}: write failed (disk full?)", temporary.string()));
    out.close();
    fs::rename(temporary, path, ec);
    if (ec)
      throw IoError(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  write_file_atomically(path, [&](std::ostream& out) { out << contents; }, true);
}

}  // namespace gerosim
