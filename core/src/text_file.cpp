#include "gerosim/core/text_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "gerosim/core/error.hpp"

namespace gerosim {

std::string normalised_text(std::string bytes, const std::string& where) {
  const auto starts = [&](std::string_view prefix) { return bytes.compare(0, prefix.size(), prefix) == 0; };
  if (starts("\xFF\xFE") || starts("\xFE\xFF") || starts(std::string_view("\0\0\xFE\xFF", 4)))
    throw InputError(fmt::format("{}: the file is UTF-16 or UTF-32 encoded (it starts with a byte-order mark): save it "
                                 "as UTF-8 or plain ASCII text",
                                 where));
  if (bytes.find('\0') != std::string::npos)
    throw InputError(fmt::format("{}: the file holds NUL bytes at byte {}: it is binary or UTF-16 encoded, not text; "
                                 "save it as UTF-8 or plain ASCII text",
                                 where, bytes.find('\0')));
  if (starts("\xEF\xBB\xBF")) bytes.erase(0, 3);
  if (bytes.find('\r') != std::string::npos && bytes.find('\n') == std::string::npos)
    std::replace(bytes.begin(), bytes.end(), '\r', '\n');
  return bytes;
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(fmt::format("{}: cannot open for reading", path.string()));
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw IoError(fmt::format("{}: cannot read", path.string()));
  return normalised_text(std::move(bytes), path.string());
}

}  // namespace gerosim
