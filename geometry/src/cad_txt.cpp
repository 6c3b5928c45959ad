// TXT point lists and loop selection.
#include <fmt/format.h>

#include <mutex>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cad_formats.hpp"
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

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

std::vector<Profile> read_cad_loops(const std::filesystem::path& path, const CadReadOptions& options) {
  require_input_file(path, "CAD file");
  const std::string ext = lowercase_extension(path);
  if (ext == ".txt" || ext == ".dat" || ext == ".csv" || ext == ".xy") return read_txt(path);
  if (ext == ".stl") return read_stl_slice(path, options.slice_z);
  if (ext == ".dxf") return read_dxf_loops(path, options.arc_resolution);
  if (ext == ".step" || ext == ".stp") {
#ifdef GEROSIM_WITH_STEP
    // Sectioning a STEP file costs about a second, and both rotors often come from one file:
    // the last result is kept, keyed by the file's identity and the options.
    static std::mutex mutex;
    static std::string last_key;
    static std::vector<Profile> last_loops;
    const std::string key = fmt::format("{}|{}|{}|{}|{}", std::filesystem::absolute(path).string(),
                                        std::filesystem::file_size(path),
                                        std::filesystem::last_write_time(path).time_since_epoch().count(),
                                        options.slice_z.value_or(std::nan("")), options.step_resolution_mm);
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (key == last_key) return last_loops;
    }
    std::vector<Profile> loops = read_step_slice(path, options.slice_z, options.step_resolution_mm);
    const std::lock_guard<std::mutex> lock(mutex);
    last_key = key, last_loops = loops;
    return loops;
#else
    throw InputError(fmt::format("{}: this gerosim was built without STEP support: install Debian's "
                                 "libocct-data-exchange-dev and reconfigure (GEROSIM_WITH_STEP=ON), or export "
                                 "the part as STL or DXF", path.string()));
#endif
  }
  throw InputError(fmt::format("{}: unknown CAD file type '{}'; expected .txt, .stl, .dxf or .step",
                               path.string(), ext));
}

Profile pick_loop(const std::vector<Profile>& loops, LoopRole role, std::optional<Vec2> pick_point,
                  const std::string& file) {
  auto area = [](const Profile& p) { return std::abs(signed_area(p.points)); };
  auto listing = [&] {
    std::string text;
    for (std::size_t i = 0; i < loops.size(); ++i)
      text += fmt::format("\n  loop {}: {} points, area {:.3f}, first point ({:.4f}, {:.4f})", i,
                          loops[i].points.size(), area(loops[i]),
                          loops[i].points.empty() ? 0.0 : loops[i].points[0].x,
                          loops[i].points.empty() ? 0.0 : loops[i].points[0].y);
    return text;
  };
  if (loops.empty()) throw InputError(fmt::format("{}: no closed loop found", file));
  if (pick_point) {
    const Profile* best = nullptr;
    for (const Profile& loop : loops)
      if (contains(loop.points, *pick_point) && (!best || area(loop) < area(*best))) best = &loop;
    if (!best)
      throw InputError(fmt::format("{}: no loop contains the pick point ({}, {}); loops found:{}",
                                   file, pick_point->x, pick_point->y, listing()));
    return *best;
  }
  std::vector<const Profile*> by_area;
  for (const Profile& loop : loops) by_area.push_back(&loop);
  std::sort(by_area.begin(), by_area.end(), [&](auto* a, auto* b) { return area(*a) > area(*b); });
  if (role != LoopRole::rotor_working || loops.size() == 1) {
    // Several disjoint parts (side-by-side solids) are ambiguous without a pick point.
    int outermost = 0;
    for (const Profile* loop : by_area) {
      bool nested = false;
      for (const Profile* other : by_area)
        if (other != loop && area(*other) > area(*loop) && contains(other->points, loop->points[0]))
          nested = true;
      outermost += nested ? 0 : 1;
    }
    if (outermost > 1)
      throw InputError(fmt::format("{}: holds {} separate parts; set pick_point = [x, y] (file coordinates) to a point inside "
                                   "the wanted loop. Loops found:{}",
                                   file, outermost, listing()));
    return *by_area.front();
  }
  // Outer rotor: the largest loop nested in the outermost one is the working profile.
  for (std::size_t i = 1; i < by_area.size(); ++i)
    if (contains(by_area.front()->points, by_area[i]->points[0])) return *by_area[i];
  throw InputError(fmt::format("{}: found no inner (working) boundary of the outer rotor; set "
                               "pick_point = [x, y] (file coordinates). Loops found:{}",
                               file, listing()));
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
