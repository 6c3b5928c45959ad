// STL input (sliced by a walk over a clean mesh, else with CGAL's polygon mesh slicer) and
// output (extruded profiles, caps by a constrained Delaunay triangulation). One of the two CGAL
// translation units.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <list>
#include <sstream>

#include "cad/readers.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/text_file.hpp"
#include "gerosim/geometry/cad_io.hpp"
#include "cad/stl_slice.hpp"

namespace gerosim::geometry {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;
namespace PMP = CGAL::Polygon_mesh_processing;

struct Soup {
  std::vector<Point3> points;
  std::vector<std::array<std::size_t, 3>> triangles;
};

Soup parse_stl(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open", path.string()));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string where = path.string();
  require_input_file(path, "STL file");
  Soup soup;
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
  const bool binary = bytes.size() >= 84 && bytes.size() == 84 + 50ull * count;
  if (binary) {
    for (std::uint32_t t = 0; t < count; ++t) {
      const char* facet = bytes.data() + 84 + 50ull * t + 12;  // skip the normal
      std::array<std::size_t, 3> tri;
      for (int v = 0; v < 3; ++v) {
        float xyz[3];
        std::memcpy(xyz, facet + 12 * v, 12);
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
          throw InputError(fmt::format("{}: binary STL facet {} has a non-finite vertex", where, t));
        tri[v] = soup.points.size();
        soup.points.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
      soup.triangles.push_back(tri);
    }
  } else {
    // ASCII as editors save it (a UTF-8 byte-order mark, CR-only line ends; UTF-16 named); other
    // bytes with NULs are a damaged binary file, whose size mismatch says more.
    const bool utf16 = bytes.compare(0, 2, "\xFF\xFE") == 0 || bytes.compare(0, 2, "\xFE\xFF") == 0;
    if (utf16 || bytes.find('\0') == std::string::npos) bytes = normalised_text(std::move(bytes), where);
    if (bytes.compare(0, 5, "solid") != 0)
      throw InputError(fmt::format("{}: neither ASCII STL (no 'solid' header) nor binary STL "
                                   "(size {} bytes does not match 84 + 50 x {} facets)",
                                   where, bytes.size(), count));
    std::istringstream text(bytes);
    std::string line;
    int line_number = 0;
    std::vector<std::size_t> pending;
    while (std::getline(text, line)) {
      ++line_number;
      std::istringstream fields(line);
      std::string keyword;
      fields >> keyword;
      if (keyword == "vertex") {
        double x, y, z;
        std::string rest;
        if (!(fields >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || (fields >> rest))
          throw InputError(where, line_number, 0, "malformed 'vertex x y z' line: expected three finite numbers and nothing else");
        pending.push_back(soup.points.size());
        soup.points.emplace_back(x, y, z);
      } else if (keyword == "endloop") {
        if (pending.size() != 3)
          throw InputError(where, line_number, 0,
                           fmt::format("facet has {} vertices; STL facets are triangles", pending.size()));
        soup.triangles.push_back({pending[0], pending[1], pending[2]});
        pending.clear();
      }
    }
  }
  // A facet with a repeated vertex has no area and no orientation: CGAL's repair skips it for
  // array-typed soups and its orientation pass then never ends (reliability D2). Drop them.
  std::erase_if(soup.triangles, [&](const std::array<std::size_t, 3>& t) {
    return soup.points[t[0]] == soup.points[t[1]] || soup.points[t[1]] == soup.points[t[2]] ||
           soup.points[t[0]] == soup.points[t[2]] || CGAL::collinear(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]]);
  });
  if (soup.triangles.empty()) throw InputError(fmt::format("{}: the STL holds no facets with an area", where));
  return soup;
}
// The slicer also cuts the diagonals of the wall quads of an extruded solid, adding a point
// half-way along every facet edge: collinear, harmless, but it doubles the work downstream.
// A point goes when it lies between its two neighbours and on their chord (a test against the
// loop as sliced, so the points kept do not depend on where a slicer starts the loop or which
// way it runs it: the walk and CGAL's slicer keep the same ones), and a run of such points only
// if all of them lie on the chord that replaces them (a dense, gently curved run stays).
void drop_collinear(std::vector<Vec2>& pts) {
  double extent = 0;
  for (Vec2 p : pts) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  const double tolerance = 1e-9 * std::max(extent, 1e-30);
  const std::size_t n = pts.size();
  auto on_chord = [&](Vec2 prev, Vec2 p, Vec2 next) {
    const Vec2 chord = next - prev;
    const double length = norm(chord);
    return length > 0 && dot(p - prev, chord) > 0 && dot(next - p, chord) > 0 &&
           std::abs(cross(chord, p - prev)) / length < tolerance;
  };
  std::vector<char> drop(n);
  std::size_t first_kept = n;
  for (std::size_t i = 0; i < n; ++i) {
    drop[i] = on_chord(pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
    if (!drop[i] && first_kept == n) first_kept = i;
  }
  if (first_kept == n) return;
  for (std::size_t a = first_kept, steps = 0; steps < n;) {  // each run between kept points a and b
    std::size_t b = (a + 1) % n, length = 1;
    while (drop[b]) b = (b + 1) % n, ++length;
    bool straight = true;
    for (std::size_t i = (a + 1) % n; i != b && straight; i = (i + 1) % n) straight = on_chord(pts[a], pts[i], pts[b]);
    for (std::size_t i = (a + 1) % n; i != b && !straight; i = (i + 1) % n) drop[i] = 0;
    a = b, steps += length;
  }
  std::vector<Vec2> kept;
  for (std::size_t i = 0; i < n; ++i)
    if (!drop[i]) kept.push_back(pts[i]);
  if (kept.size() >= 3) pts = std::move(kept);
}
}  // namespace

std::vector<Profile> read_stl_slice(const std::filesystem::path& path, std::optional<double> slice_z, bool general_slicer) {
  Soup soup = parse_stl(path);
  double z_lo = soup.points[0].z(), z_hi = z_lo;
  for (const auto& p : soup.points) z_lo = std::min(z_lo, p.z()), z_hi = std::max(z_hi, p.z());
  const double z = slice_z.value_or(0.5 * (z_lo + z_hi));
  if (z <= z_lo || z >= z_hi)
    throw InputError(fmt::format("{}: slice plane z = {} lies outside the mesh (z from {} to {})",
                                 path.string(), z, z_lo, z_hi));
  std::vector<Profile> loops;
  auto add_loop = [&](std::vector<Vec2> points) {
    Profile loop;
    loop.source = fmt::format("{} (slice z = {})", path.string(), z);
    loop.points = std::move(points);
    drop_collinear(loop.points);
    loops.push_back(std::move(loop));
  };
  if (!general_slicer) {
    std::vector<std::array<double, 3>> corners;
    corners.reserve(3 * soup.triangles.size());
    for (const auto& t : soup.triangles)
      for (std::size_t v : t) corners.push_back({soup.points[v].x(), soup.points[v].y(), soup.points[v].z()});
    if (auto walked = slice_closed_mesh(corners, z); walked && !walked->empty()) {
      for (auto& points : *walked) add_loop(std::move(points));
      return loops;
    }
  }
  // STL repeats every vertex per facet: merge them so that the slicer sees a connected mesh.
  PMP::repair_polygon_soup(soup.points, soup.triangles);
  PMP::orient_polygon_soup(soup.points, soup.triangles);
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.triangles, mesh);
  CGAL::Polygon_mesh_slicer<Mesh, K> slicer(mesh);
  std::list<std::vector<Point3>> polylines;
  slicer(K::Plane_3(0, 0, 1, -z), std::back_inserter(polylines));
  int open = 0;
  for (const auto& polyline : polylines) {
    if (polyline.size() < 4 || polyline.front() != polyline.back()) {
      ++open;
      continue;
    }
    std::vector<Vec2> points;
    for (std::size_t i = 0; i + 1 < polyline.size(); ++i) points.push_back({polyline[i].x(), polyline[i].y()});
    add_loop(std::move(points));
  }
  if (loops.empty())
    throw InputError(open > 0 ? fmt::format("{}: the slice at z = {} gives no closed loop ({} open polylines): "
                                            "the mesh is not closed (watertight)",
                                            path.string(), z, open)
                              : fmt::format("{}: the plane z = {} cuts no facet of the mesh (z from {} to {}): "
                                            "set slice_z to a height through the parts",
                                            path.string(), z, z_lo, z_hi));
  return loops;
}

void write_stl(const std::filesystem::path& path, const Profile& outline, const Profile* hole,
               double width, bool ascii) {
  using CDT = CGAL::Constrained_Delaunay_triangulation_2<K>;
  CDT cdt;
  auto insert_loop = [&](const std::vector<Vec2>& pts) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec2 a = pts[i], b = pts[(i + 1) % pts.size()];
      cdt.insert_constraint(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y));
    }
  };
  insert_loop(outline.points);
  if (hole) insert_loop(hole->points);
  std::vector<std::array<Vec2, 3>> caps;
  for (auto face = cdt.finite_faces_begin(); face != cdt.finite_faces_end(); ++face) {
    std::array<Vec2, 3> tri;
    for (int v = 0; v < 3; ++v) tri[v] = {face->vertex(v)->point().x(), face->vertex(v)->point().y()};
    const Vec2 centroid = (1.0 / 3.0) * (tri[0] + tri[1] + tri[2]);
    if (!contains(outline.points, centroid) || (hole && contains(hole->points, centroid))) continue;
    if (cross(tri[1] - tri[0], tri[2] - tri[0]) < 0) std::swap(tri[1], tri[2]);
    caps.push_back(tri);
  }
  struct Facet {
    std::array<double, 3> v[3];
  };
  std::vector<Facet> facets;
  for (const auto& t : caps) {
    facets.push_back({{{t[0].x, t[0].y, width}, {t[1].x, t[1].y, width}, {t[2].x, t[2].y, width}}});
    facets.push_back({{{t[0].x, t[0].y, 0}, {t[2].x, t[2].y, 0}, {t[1].x, t[1].y, 0}}});
  }
  // Side walls: outward for the CCW outline, inward (reversed) for the hole.
  auto walls = [&](const std::vector<Vec2>& pts, bool reversed) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      Vec2 a = pts[i], b = pts[(i + 1) % pts.size()];
      if (reversed) std::swap(a, b);
      facets.push_back({{{a.x, a.y, 0}, {b.x, b.y, 0}, {b.x, b.y, width}}});
      facets.push_back({{{a.x, a.y, 0}, {b.x, b.y, width}, {a.x, a.y, width}}});
    }
  };
  walls(outline.points, false);
  if (hole) walls(hole->points, true);
  auto normal_of = [](const Facet& f) {
    const double ux = f.v[1][0] - f.v[0][0], uy = f.v[1][1] - f.v[0][1], uz = f.v[1][2] - f.v[0][2];
    const double vx = f.v[2][0] - f.v[0][0], vy = f.v[2][1] - f.v[0][1], vz = f.v[2][2] - f.v[0][2];
    std::array<double, 3> n{uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c = l > 0 ? c / l : 0;
    return n;
  };
  write_file_atomically(path, [&](std::ostream& out) {
    if (ascii) {
      out << "solid gerosim\n";
      for (const Facet& f : facets) {
        const auto n = normal_of(f);
        out << fmt::format(" facet normal {:.9g} {:.9g} {:.9g}\n  outer loop\n", n[0], n[1], n[2]);
        for (const auto& v : f.v) out << fmt::format("   vertex {:.9f} {:.9f} {:.9f}\n", v[0], v[1], v[2]);
        out << "  endloop\n endfacet\n";
      }
      out << "endsolid gerosim\n";
      return;
    }
    char header[80] = {};
    std::snprintf(header, sizeof header, "gerosim binary STL");
    out.write(header, 80);
    const auto count = static_cast<std::uint32_t>(facets.size());
    out.write(reinterpret_cast<const char*>(&count), 4);
    for (const Facet& f : facets) {
      const auto n = normal_of(f);
      float data[12] = {float(n[0]), float(n[1]), float(n[2])};
      for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c) data[3 + 3 * v + c] = static_cast<float>(f.v[v][c]);
      out.write(reinterpret_cast<const char*>(data), sizeof data);
      const std::uint16_t attributes = 0;
      out.write(reinterpret_cast<const char*>(&attributes), 2);
    }
  }, true);
}

}  // namespace gerosim::geometry
