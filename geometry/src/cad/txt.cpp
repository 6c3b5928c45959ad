// TXT point lists: one "x y" (or "x, y", or "x y z") per line, "#" comments.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cad/readers.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/text_file.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {

// Text for a message: what cannot be printed becomes '?', and at most 40 characters of it, so
// that a binary file is not echoed to the terminal.
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  return text.size() > 40 ? out + "..." : out;
}

// The numbers of one line. Commas, semicolons, tabs and spaces all separate; but a comma between
// two digits in a line of several space-separated fields is a decimal comma ("12,5 3,25"), which
// would silently read as extra coordinates: refused.
std::vector<std::string> line_fields(std::string line, const std::string& where, int line_number) {
  std::replace(line.begin(), line.end(), ';', ' ');
  std::replace(line.begin(), line.end(), '\t', ' ');
  std::istringstream words(line);
  std::vector<std::string> spaced;
  for (std::string word; words >> word;) spaced.push_back(word);
  std::vector<std::string> fields;
  for (const std::string& word : spaced) {
    for (std::size_t at = word.find(','); at != std::string::npos; at = word.find(',', at + 1))
      if (spaced.size() > 1 && at > 0 && at + 1 < word.size() && std::isdigit(static_cast<unsigned char>(word[at - 1])) &&
          std::isdigit(static_cast<unsigned char>(word[at + 1])))
        throw InputError(where, line_number, 0,
                         fmt::format("'{}' has a decimal comma; write numbers with a point ('{}') and separate them "
                                     "by spaces or commas",
                                     printable(word), printable(std::string(word).replace(at, 1, "."))));
    std::istringstream parts(word);
    for (std::string part; std::getline(parts, part, ',');)
      if (!part.empty()) fields.push_back(part);
  }
  return fields;
}

}  // namespace

std::vector<Profile> read_txt(const std::filesystem::path& path) {
  std::istringstream in(read_text_file(path));
  Profile profile;
  profile.source = path.string();
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::vector<double> values;
    for (const std::string& token : line_fields(line, path.string(), line_number)) {
      double v = 0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
      if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(v))
        throw InputError(path.string(), line_number, 0,
                         fmt::format("'{}' is not a number; expected 'x y' or 'x y z'", printable(token)));
      values.push_back(v);
    }
    if (values.empty()) continue;
    if (values.size() != 2 && values.size() != 3)
      throw InputError(path.string(), line_number, 0,
                       fmt::format("found {} numbers; expected 'x y' or 'x y z'", values.size()));
    profile.points.push_back({values[0], values[1]});
  }
  if (profile.points.empty())
    throw InputError(path.string(), 0, 0, "holds no points; expected one 'x y' pair per line");
  return {profile};
}

void write_txt(const std::filesystem::path& path, const Profile& profile, const std::string& comment) {
  write_file_atomically(path, [&](std::ostream& out) {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) out << "# " << line << '\n';
    out << "# x_mm y_mm\n";
    for (Vec2 p : profile.points) out << fmt::format("{:.9f} {:.9f}\n", p.x, p.y);
  });
}

}  // namespace gerosim::geometry
