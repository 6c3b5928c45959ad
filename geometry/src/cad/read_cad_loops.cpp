// One interface for every CAD format: read_cad_loops() picks the reader by the file's extension.
// A new format is one reader (cad/NAME.cpp, declared in cad/readers.hpp) and one row below.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <mutex>

#include "cad/readers.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Sectioning a STEP file costs about a second, and both rotors often come from one file: the
// last result is kept, keyed by the file's identity and the options.
std::vector<Profile> read_step_cached(const std::filesystem::path& path, const CadReadOptions& options) {
#ifdef GEROSIM_WITH_STEP
  static std::mutex mutex;
  static std::string last_key;
  static StepSection last;
  const std::array<double, 3> axis = options.axis_direction.value_or(std::array<double, 3>{0, 0, 0});
  const std::string key = fmt::format("{}|{}|{}|{}|{}|{},{},{}", std::filesystem::absolute(path).string(),
                                      std::filesystem::file_size(path),
                                      std::filesystem::last_write_time(path).time_since_epoch().count(),
                                      options.slice_z.value_or(std::nan("")), options.step_resolution_mm, axis[0], axis[1],
                                      axis[2]);
  StepSection section;
  bool cached = false;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (key == last_key) section = last, cached = true;
  }
  if (!cached) {
    section = read_step_slice(path, options.slice_z, options.step_resolution_mm, options.axis_direction);
    const std::lock_guard<std::mutex> lock(mutex);
    last_key = key, last = section;
  }
  if (options.found && !options.axis_direction)
    options.found->push_back(fmt::format("axis_direction = [{:.6g}, {:.6g}, {:.6g}]  # the normal of the largest planar "
                                         "faces; {} of {} parts read from their own curves",
                                         section.axis[0], section.axis[1], section.axis[2], section.exact_parts,
                                         section.exact_parts + section.sectioned_parts));
  return section.loops;
#else
  (void)options;
  throw InputError(fmt::format("{}: this gerosim was built without STEP support: install Debian's "
                               "libocct-data-exchange-dev and reconfigure (GEROSIM_WITH_STEP=ON), or export "
                               "the part as STL or DXF", path.string()));
#endif
}

struct Reader {
  std::vector<const char*> extensions;  ///< lower case, with the dot
  std::vector<Profile> (*read)(const std::filesystem::path&, const CadReadOptions&);
};

const std::vector<Reader>& readers() {
  static const std::vector<Reader> all = {
      {{".txt", ".dat", ".csv", ".xy"}, [](const auto& path, const auto&) { return read_txt(path); }},
      {{".stl"}, [](const auto& path, const auto& options) { return read_stl_slice(path, options.slice_z); }},
      {{".dxf"}, [](const auto& path, const auto& options) { return read_dxf_loops(path, options.arc_resolution); }},
      {{".step", ".stp"}, read_step_cached},
  };
  return all;
}

}  // namespace

std::vector<Profile> read_cad_loops(const std::filesystem::path& path, const CadReadOptions& options) {
  require_input_file(path, "CAD file");
  const std::string ext = lowercase_extension(path);
  for (const Reader& reader : readers())
    for (const char* e : reader.extensions)
      if (ext == e) return reader.read(path, options);
  throw InputError(fmt::format("{}: unknown CAD file type '{}'; expected .txt, .stl, .dxf or .step",
                               path.string(), ext));
}

Profile pick_loop(const std::vector<Profile>& loops, LoopRole role, std::optional<Vec2> pick_point,
                  const std::string& file) {
  auto area = [](const Profile& p) { return std::abs(signed_area(p.points)); };
  // Each loop with where it lies (its box), so that a pick point can be read off: a rotor's
  // material lies between its outline and its bore, an outer rotor's working loop is the one
  // nested in its outside loop.
  auto listing = [&] {
    std::string text;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (Vec2 q : loops[i].points) x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
      text += fmt::format("\n  loop {}: {} points, area {:.3f}, x {:.3f} .. {:.3f}, y {:.3f} .. {:.3f}, first point ({:.4f}, {:.4f})", i,
                          loops[i].points.size(), area(loops[i]), x0, x1, y0, y1,
                          loops[i].points.empty() ? 0.0 : loops[i].points[0].x,
                          loops[i].points.empty() ? 0.0 : loops[i].points[0].y);
    }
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

}  // namespace gerosim::geometry
