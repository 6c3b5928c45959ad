#pragma once
// SHA-256 of a file (OpenSSL), for the provenance of tables built from CAD files.
#include <filesystem>
#include <string>

namespace gerosim {
/// Lower-case hex digest; throws IoError if the file cannot be read.
std::string sha256_file(const std::filesystem::path& path);
}  // namespace gerosim
