#pragma once
// SHA-256 of a file (OpenSSL), for the provenance of tables built from CAD files.
#include <filesystem>
#include <string>
#include <string_view>

namespace gerosim {
/// Lower-case hex digest; throws IoError if the file cannot be read.
std::string sha256_file(const std::filesystem::path& path);
/// Lower-case hex digest of bytes in memory.
std::string sha256_text(std::string_view text);
}  // namespace gerosim
