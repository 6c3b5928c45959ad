#pragma once
// Text input as editors write it: a UTF-8 byte-order mark is dropped and classic-Mac line ends
// (CR alone) read as line ends; UTF-16 or UTF-32 text, which every reader would misread as
// garbage, is refused with the encoding named.
#include <filesystem>
#include <string>

namespace gerosim {

/// Returns `bytes` as UTF-8 text with LF or CRLF line ends. `where` (the file's name) goes into
/// the InputError thrown for a UTF-16/32 file or one holding NUL bytes.
std::string normalised_text(std::string bytes, const std::string& where);

/// The whole file at `path`, normalised as above; IoError if it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace gerosim
