// Writes g78_pair.step, the STEP78 example: the G78 rotors (tests' closed-form gerotor, 30 um
// clearance) as two B-spline solids in one STEP file, the way a CAD package exchanges a pump:
// outer ring at the origin, inner rotor 70 mm along +x turned by 10 deg, z from 0 to 10 mm.
// The outlines are periodic B-splines interpolating the generator's points (OpenCASCADE's
// GeomAPI_Interpolate), so the file holds curves, not polygons. Built when STEP support is on:
//   build/meshes/step78/write_step78 meshes/step78/g78_pair.step
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRep_Builder.hxx>
#include <GC_MakeCircle.hxx>
#include <GeomAPI_Interpolate.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Interface_Static.hxx>
#include <STEPControl_Writer.hxx>
#include <TColgp_HArray1OfPnt.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Circ.hxx>
#include <gp_Trsf.hxx>

#include <cmath>
#include <cstdio>

#include "gerosim/geometry/generator.hpp"

using gerosim::geometry::Vec2;

namespace {

TopoDS_Wire spline_wire(const std::vector<Vec2>& points) {
  Handle(TColgp_HArray1OfPnt) poles = new TColgp_HArray1OfPnt(1, static_cast<int>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) poles->SetValue(static_cast<int>(i) + 1, gp_Pnt(points[i].x, points[i].y, 0));
  GeomAPI_Interpolate interpolate(poles, Standard_True, 1e-7);
  interpolate.Perform();
  return BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(interpolate.Curve()));
}

TopoDS_Wire circle_wire(double radius) {
  return BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(gp_Circ(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), radius)));
}

// The solid between an outer boundary and a hole, extruded by `width`, then placed.
TopoDS_Shape solid(const TopoDS_Wire& boundary, const TopoDS_Wire& hole, double width, double turn_deg, double shift_x) {
  BRepBuilderAPI_MakeFace face(boundary);
  face.Add(TopoDS::Wire(hole.Reversed()));
  const TopoDS_Shape prism = BRepPrimAPI_MakePrism(face.Face(), gp_Vec(0, 0, width));
  gp_Trsf turn, move;
  turn.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), turn_deg * M_PI / 180);
  move.SetTranslation(gp_Vec(shift_x, 0, 0));
  return BRepBuilderAPI_Transform(prism, move * turn, Standard_True);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_step78 OUTPUT.step\n");
    return 2;
  }
  gerosim::geometry::GerotorParameters p;  // G78
  p.resolution_mm = 0.2;
  const auto rotors = gerosim::geometry::generate_rotors(p);
  TopoDS_Compound pair;
  BRep_Builder builder;
  builder.MakeCompound(pair);
  builder.Add(pair, solid(circle_wire(30.0), spline_wire(rotors.outer.points), p.width_mm, 0.0, 0.0));
  builder.Add(pair, solid(spline_wire(rotors.inner.points), circle_wire(5.0), p.width_mm, 10.0, 70.0));
  STEPControl_Writer writer;
  Interface_Static::SetCVal("write.step.unit", "MM");
  if (writer.Transfer(pair, STEPControl_AsIs) != IFSelect_RetDone || writer.Write(argv[1]) != IFSelect_RetDone) {
    std::fprintf(stderr, "write_step78: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
