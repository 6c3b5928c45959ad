// STEP input through OpenCASCADE: the solids sectioned by the plane z = slice_z (default: half-way
// through their bounding box, mid-width of extruded rotors), the section's edges tessellated and
// chained into loops like DXF entities. The only OpenCASCADE translation unit.
#include <BRepAdaptor_Curve.hxx>
#include <BRepAlgoAPI_Section.hxx>
#include <BRepBndLib.hxx>
#include <Bnd_Box.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <GCPnts_UniformAbscissa.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <fmt/format.h>
#include <gp_Pln.hxx>

#include <algorithm>
#include <cmath>

#include "cad_formats.hpp"
#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

namespace {
/// Points that tessellating the section of one STEP file may make.
constexpr std::size_t max_step_points = 2'000'000;
}  // namespace

std::vector<Profile> read_step_slice(const std::filesystem::path& path, std::optional<double> slice_z,
                                     double resolution) {
  const std::string where = path.string();
  // OpenCASCADE reports to stdout, which carries gerosim's JSON: silence it once.
  static const bool silenced = [] {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    return true;
  }();
  (void)silenced;
  try {
    STEPControl_Reader reader;
    if (reader.ReadFile(where.c_str()) != IFSelect_RetDone)
      throw InputError(fmt::format("{}: not a readable STEP file (OpenCASCADE could not parse it)", where));
    if (reader.TransferRoots() == 0)
      throw InputError(fmt::format("{}: the STEP file holds no shape that OpenCASCADE can transfer", where));
    const TopoDS_Shape shape = reader.OneShape();
    Bnd_Box box;
    BRepBndLib::Add(shape, box);
    if (box.IsVoid()) throw InputError(fmt::format("{}: the STEP file's shapes are empty", where));
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const double z = slice_z.value_or(0.5 * (z0 + z1));
    if (!(z > z0 && z < z1))
      throw InputError(fmt::format("{}: slice plane z = {} lies outside the shapes (z from {} to {} mm)", where, z, z0, z1));
    BRepAlgoAPI_Section section(shape, gp_Pln(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)), Standard_False);
    section.Approximation(Standard_False);
    section.Build();
    if (!section.IsDone()) throw InputError(fmt::format("{}: sectioning the shapes at z = {} failed", where, z));
    std::vector<std::pair<Vec2, Vec2>> segments;
    std::size_t budget = max_step_points;
    double extent = 0;
    for (TopExp_Explorer edges(section.Shape(), TopAbs_EDGE); edges.More(); edges.Next()) {
      const BRepAdaptor_Curve curve(TopoDS::Edge(edges.Current()));
      const double length = GCPnts_AbscissaPoint::Length(curve);
      const double wanted = std::max(2.0, std::ceil(length / resolution));
      if (!(wanted <= static_cast<double>(budget)))
        throw InputError(fmt::format("{}: the section at z = {} needs more than the budget of {} points at a {} mm "
                                     "resolution (docs/case-file.md)",
                                     where, z, max_step_points, resolution));
      const int n = static_cast<int>(wanted);
      budget -= static_cast<std::size_t>(n);
      GCPnts_UniformAbscissa abscissa(curve, n + 1);
      if (!abscissa.IsDone()) throw InputError(fmt::format("{}: an edge of the section cannot be sampled", where));
      Vec2 prev{};
      for (int i = 1; i <= abscissa.NbPoints(); ++i) {
        const gp_Pnt p = curve.Value(abscissa.Parameter(i));
        const Vec2 q{p.X(), p.Y()};
        extent = std::max({extent, std::abs(q.x), std::abs(q.y)});
        if (i > 1) segments.push_back({prev, q});
        prev = q;
      }
    }
    if (segments.empty())
      throw InputError(fmt::format("{}: the plane z = {} does not cut any solid of the STEP file", where, z));
    std::vector<Profile> loops = chain_segments(segments, std::max(1e-9, 1e-7 * extent), where);
    for (Profile& loop : loops) loop.source = fmt::format("{} (section z = {})", where, z);
    return loops;
  } catch (const Standard_Failure& failure) {
    throw InputError(fmt::format("{}: OpenCASCADE failed on the STEP file: {}", where, failure.GetMessageString()));
  }
}

}  // namespace gerosim::geometry
