// The chambers, rotors and ports for ParaView: legacy-VTK polydata, one file per frame and a
// .vtk.series index. Every region is cut into triangles (VTK 9 draws a concave POLYGON cell as
// if it were convex: chambers bulged across the flanks, kidneys became half discs) and its
// boundary is added as polylines, so the outline stays crisp over any colouring.
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/text_file.hpp"
#include "gerosim/geometry/audit.hpp"
#include "outline/exact.hpp"
#include "rotor_bodies.hpp"

namespace gerosim::geometry {

namespace {

// One cell group: an area (outline minus holes) carrying one value per field.
struct Region {
  std::vector<Vec2> outline;
  std::vector<std::vector<Vec2>> holes;
  std::vector<double> values;
};

struct Field {
  std::string name;
  bool integer = false;
};

// Lines (every boundary loop, closed) first, then the triangles: VTK orders cell data that way.
std::string vtk_regions(const std::string& title, const std::vector<Region>& regions, const std::vector<Field>& fields) {
  std::string points, lines, polys;
  std::size_t n_points = 0, n_lines = 0, n_line_entries = 0, n_polys = 0;
  std::vector<std::size_t> lines_of, triangles_of;
  for (const Region& r : regions) {
    std::size_t region_lines = 0;
    auto add_loop = [&](const std::vector<Vec2>& loop) {
      if (loop.size() < 2) return;
      lines += std::to_string(loop.size() + 1);
      const std::size_t first = n_points;
      for (Vec2 p : loop) points += fmt::format("{:.6f} {:.6f} 0\n", p.x, p.y), lines += fmt::format(" {}", n_points++);
      lines += fmt::format(" {}\n", first);
      ++n_lines, ++region_lines, n_line_entries += loop.size() + 2;
    };
    add_loop(r.outline);
    for (const auto& hole : r.holes) add_loop(hole);
    lines_of.push_back(region_lines);
    const exact::Triangulation t = exact::triangulate(r.outline, r.holes);
    const std::size_t base = n_points;
    for (Vec2 p : t.points) points += fmt::format("{:.6f} {:.6f} 0\n", p.x, p.y), ++n_points;
    for (const auto& tri : t.triangles) polys += fmt::format("3 {} {} {}\n", base + tri[0], base + tri[1], base + tri[2]);
    n_polys += t.triangles.size();
    triangles_of.push_back(t.triangles.size());
  }
  std::string out = fmt::format("# vtk DataFile Version 3.0\n{}\nASCII\nDATASET POLYDATA\nPOINTS {} double\n{}", title, n_points, points);
  out += fmt::format("LINES {} {}\n{}POLYGONS {} {}\n{}", n_lines, n_line_entries, lines, n_polys, 4 * n_polys, polys);
  // The first field as the cells' SCALARS (what a viewer colours by), the others as a FIELD
  // block: legacy readers load every FIELD array, but of several SCALARS only the first unless
  // asked.
  out += fmt::format("CELL_DATA {}\n", n_lines + n_polys);
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if (f == 0) out += fmt::format("SCALARS {} {} 1\nLOOKUP_TABLE default\n", fields[f].name, fields[f].integer ? "int" : "double");
    else {
      if (f == 1) out += fmt::format("FIELD attributes {}\n", fields.size() - 1);
      out += fmt::format("{} 1 {} {}\n", fields[f].name, n_lines + n_polys, fields[f].integer ? "int" : "double");
    }
    auto value = [&](const Region& r) {
      return fields[f].integer ? fmt::format("{}\n", static_cast<long>(std::lround(r.values[f])))
                               : fmt::format("{:.6g}\n", std::isfinite(r.values[f]) ? r.values[f] : 0.0);
    };
    for (std::size_t i = 0; i < regions.size(); ++i)
      for (std::size_t n = 0; n < lines_of[i]; ++n) out += value(regions[i]);
    for (std::size_t i = 0; i < regions.size(); ++i)
      for (std::size_t n = 0; n < triangles_of[i]; ++n) out += value(regions[i]);
  }
  return out;
}

// Both rotors as solids at one angle (rotor_bodies.hpp).
std::string rotors_vtk(const Pump& pump, const Snapshot& s, const std::string& when) {
  RotorBodies b = rotor_bodies(pump.design(), s);
  Region inner{std::move(b.inner), {}, {0}};
  if (!b.bore.empty()) inner.holes.push_back(std::move(b.bore));
  Region outer{std::move(b.rim), {std::move(b.outer)}, {1}};
  return vtk_regions(fmt::format("gerosim rotors {} (rotor: 0 inner, 1 outer; mm)", when), {inner, outer}, {{"rotor", true}});
}

void write_ports(const std::filesystem::path& folder, const Pump& pump) {
  std::vector<Region> parts{{pump.design().suction.points, {}, {0}}, {pump.design().delivery.points, {}, {1}}};
  for (const Groove& g : pump.design().grooves) parts.push_back({g.outline(), {}, {2.0 + g.port}});
  write_file_atomically(folder / "ports.vtk",
                        vtk_regions("gerosim port plate (part: 0 suction, 1 delivery, 2 suction groove, 3 delivery groove; mm)",
                                    parts, {{"part", true}}));
}

struct Frame {
  double series_time;  // what ParaView shows as time
  double shaft_angle_deg;
  std::vector<Field> fields;                   // after "dc"
  std::vector<std::vector<double>> chamber_values;  // per chamber, one per field
  std::string when;
};

void write_frames(const std::filesystem::path& folder, const Pump& pump, const std::vector<Frame>& frames) {
  nlohmann::json chambers = {{"file-series-version", "1.0"}, {"files", nlohmann::json::array()}};
  nlohmann::json rotors = chambers;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Frame& frame = frames[f];
    const Snapshot s = pump.evaluate(std::fmod(frame.shaft_angle_deg, pump.period_deg()));
    std::vector<Field> fields{{"dc", true}, {"volume_mm3", false}};
    fields.insert(fields.end(), frame.fields.begin(), frame.fields.end());
    std::vector<Region> regions;
    for (int k = 0; k < pump.chambers(); ++k) {
      Region r{s.chamber_polygons[k], {}, {double(k), s.chambers[k].volume_mm3}};
      if (!frame.chamber_values.empty()) r.values.insert(r.values.end(), frame.chamber_values[k].begin(), frame.chamber_values[k].end());
      regions.push_back(std::move(r));
    }
    const std::string chamber_file = fmt::format("chambers_{:04d}.vtk", f), rotor_file = fmt::format("rotors_{:04d}.vtk", f);
    write_file_atomically(folder / chamber_file, vtk_regions(fmt::format("gerosim chambers {} (mm)", frame.when), regions, fields));
    write_file_atomically(folder / rotor_file, rotors_vtk(pump, s, frame.when));
    chambers["files"].push_back({{"name", chamber_file}, {"time", frame.series_time}});
    rotors["files"].push_back({{"name", rotor_file}, {"time", frame.series_time}});
  }
  write_file_atomically(folder / "chambers.vtk.series", chambers.dump(1));
  write_file_atomically(folder / "rotors.vtk.series", rotors.dump(1));
  write_ports(folder, pump);
}

}  // namespace

void write_vtk_series(const std::filesystem::path& folder, const Pump& pump, int frames) {
  std::vector<Frame> list;
  for (int f = 0; f < frames; ++f) {
    const double angle = pump.period_deg() * f / frames;
    list.push_back({angle, angle, {}, {}, fmt::format("at shaft angle {:.4f} deg", angle)});
  }
  write_frames(folder, pump, list);
}

SolutionSeries read_solution_series(const std::filesystem::path& csv) {
  const std::string text = read_text_file(csv);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream cells(line); std::getline(cells, line, ',');) header.push_back(line);
  if (header.size() < 2 || header[0] != "time_s" || header[1] != "shaft_angle_deg")
    throw InputError(csv.string(), 1, 1, "expected a solve's time_series.csv, whose header starts 'time_s,shaft_angle_deg'");
  // Per-chamber columns: NAME_dcK or NAME_dcK_UNIT, painted on DC K as NAME or NAME_UNIT.
  const std::regex per_chamber(R"(^(.+)_dc([0-9]+)(_[A-Za-z0-9]+)?$)");
  SolutionSeries series;
  std::map<std::string, std::size_t> field_index;
  std::vector<std::pair<std::size_t, int>> column_target(header.size(), {0, -1});
  for (std::size_t c = 2; c < header.size(); ++c) {
    std::smatch m;
    if (!std::regex_match(header[c], m, per_chamber)) continue;
    const std::string name = m[1].str() + m[3].str();
    if (!field_index.count(name)) field_index[name] = series.fields.size(), series.fields.push_back(name);
    const int dc = std::stoi(m[2].str());
    if (dc >= 1000) throw InputError(csv.string(), 1, 0, fmt::format("column {}: DC {} (at most 999 chambers)", header[c], dc));
    column_target[c] = {field_index[name], dc};
    series.chambers = std::max(series.chambers, dc + 1);
  }
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    for (std::stringstream s(line); std::getline(s, line, ',');) cells.push_back(line);
    if (cells.size() + 1 < header.size() || cells.size() > header.size())
      throw InputError(csv.string(), row, 0, fmt::format("{} cells where the header has {}", cells.size(), header.size()));
    SolutionSeries::Sample sample;
    sample.values.assign(series.fields.size(), std::vector<double>(static_cast<std::size_t>(series.chambers), 0.0));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c >= 2 && column_target[c].second < 0) continue;
      char* end = nullptr;
      const double v = cells[c].empty() ? std::nan("") : std::strtod(cells[c].c_str(), &end);
      if (!cells[c].empty() && (end == cells[c].c_str() || *end != '\0'))
        throw InputError(csv.string(), row, 0, fmt::format("column {}: '{}' is not a number", header[c], cells[c]));
      if (c == 0) sample.time_s = v;
      else if (c == 1) sample.shaft_angle_deg = v;
      else sample.values[column_target[c].first][static_cast<std::size_t>(column_target[c].second)] = v;
    }
    if (!std::isfinite(sample.time_s) || !std::isfinite(sample.shaft_angle_deg))
      throw InputError(csv.string(), row, 0, "time_s and shaft_angle_deg must be numbers");
    series.samples.push_back(std::move(sample));
  }
  if (series.samples.empty()) throw InputError(csv.string(), 2, 0, "no samples below the header");
  return series;
}

void write_vtk_solution(const std::filesystem::path& folder, const Pump& pump, const SolutionSeries& series, int frames) {
  if (series.chambers != pump.chambers())
    throw InputError(fmt::format("the solve has {} chambers, the case's pump {}: a time series of another pump", series.chambers,
                                 pump.chambers()));
  std::vector<Field> fields;
  for (const std::string& name : series.fields) fields.push_back({name, false});
  const std::size_t n = series.samples.size(), count = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(frames, 1)));
  const double t0 = series.samples.front().time_s;
  std::vector<Frame> list;
  for (std::size_t f = 0; f < count; ++f) {
    const SolutionSeries::Sample& s = series.samples[f * n / count];
    Frame frame{s.time_s - t0, s.shaft_angle_deg, fields, {}, fmt::format("at t = {:.6g} s, shaft angle {:.3f} deg", s.time_s, s.shaft_angle_deg)};
    for (int k = 0; k < series.chambers; ++k) {
      std::vector<double> v;
      for (const auto& field : s.values) v.push_back(field[static_cast<std::size_t>(k)]);
      frame.chamber_values.push_back(std::move(v));
    }
    list.push_back(std::move(frame));
  }
  write_frames(folder, pump, list);
}

}  // namespace gerosim::geometry
