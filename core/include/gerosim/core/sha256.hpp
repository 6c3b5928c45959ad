#pragma once
// SHA-256 of a file (OpenSSL), for the provenance of tables built from CAD files.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace gerosim {
/// Lower-case hex digest; throws IoError if the file cannot be read.
std::string sha256_file(const std::filesystem::path& path);
/// Lower-case hex digest of bytes in memory.
std::string sha256_text(std::string_view text);

/// A digest fed piece by piece (the bytes of a file as they are written).
class Sha256 {
public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t size);
  /// Lower-case hex digest of everything fed so far; ends the digest.
  std::string hex();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace gerosim
