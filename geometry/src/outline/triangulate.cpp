// Polygons with holes cut into triangles, for viewers (VTK) that draw concave cells wrongly.
// CGAL's constrained Delaunay triangulation of the boundary edges; the faces inside are those an
// odd number of constraints away from the infinite face (the nesting flood of CGAL's polygon
// triangulation example), so holes and crossing edges come out right without orientation rules.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <deque>

#include "outline/exact.hpp"

namespace gerosim::geometry::exact {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceInfo {
  int nesting = -1;  // constraints crossed from the infinite face; -1: not reached yet
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Exact_predicates_tag: crossing constraints are allowed (a chamber pinched at a seal may touch
// itself); the crossing point is constructed in floating point.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

void insert_loop(Cdt& cdt, const std::vector<Vec2>& loop) {
  std::vector<Cdt::Vertex_handle> v;
  for (Vec2 p : loop) v.push_back(cdt.insert(K::Point_2(p.x, p.y)));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] != v[(i + 1) % v.size()]) cdt.insert_constraint(v[i], v[(i + 1) % v.size()]);
}

// Breadth-first from the infinite face: a face's nesting is its neighbour's, plus one across a
// constraint.
void mark_nesting(Cdt& cdt) {
  std::deque<std::pair<Cdt::Face_handle, int>> border{{cdt.infinite_face(), 0}};
  while (!border.empty()) {
    auto [start, level] = border.front();
    border.pop_front();
    if (start->info().nesting != -1) continue;
    std::deque<Cdt::Face_handle> queue{start};
    while (!queue.empty()) {
      Cdt::Face_handle f = queue.front();
      queue.pop_front();
      if (f->info().nesting != -1) continue;
      f->info().nesting = level;
      for (int i = 0; i < 3; ++i) {
        Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained({f, i})) border.emplace_back(n, level + 1);
        else queue.push_back(n);
      }
    }
  }
}
}  // namespace

Triangulation triangulate(const std::vector<Vec2>& outline, const std::vector<std::vector<Vec2>>& holes) {
  Cdt cdt;
  insert_loop(cdt, outline);
  for (const auto& hole : holes) insert_loop(cdt, hole);
  mark_nesting(cdt);
  Triangulation out;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    v->info() = static_cast<int>(out.points.size());
    out.points.push_back({v->point().x(), v->point().y()});
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().nesting % 2 == 1)
      out.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return out;
}

}  // namespace gerosim::geometry::exact
