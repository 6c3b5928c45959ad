// The OpenCASCADE side of STEP input, built as a module (gerosim_step.so) that the STEP reader
// loads with dlopen in a child process only (cad_step.cpp): no gerosim process loads the 17
// OpenCASCADE libraries (40 ms at every start) unless it reads a STEP file, and a crash of
// OpenCASCADE on a malformed file kills only the child. The module knows nothing of gerosim but
// this protocol, written to `fd`: 'S', the z of the plane, the segment count, then x0 y0 x1 y1
// per segment (doubles); or 'E' and the message.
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
#include <gp_Pln.hxx>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "gerosim/core/ranges.hpp"

namespace {

/// Points that tessellating the section of one STEP file may make.
constexpr double max_step_points = double(gerosim::caps::step_points);

std::string number(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

bool write_all(int fd, const std::string& bytes) {
  const char* p = bytes.data();
  std::size_t size = bytes.size();
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n <= 0) return false;
    p += n, size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int gerosim_step_section(const char* path, int has_z, double z_given,
                                                                          double resolution, int fd) {
  const std::string where = path;
  std::string out;
  auto put = [&](const void* data, std::size_t size) { out.append(static_cast<const char*>(data), size); };
  try {
    // OpenCASCADE reports to stdout, which carries gerosim's JSON.
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    STEPControl_Reader reader;
    if (reader.ReadFile(path) != IFSelect_RetDone)
      throw std::runtime_error(where + ": not a readable STEP file (OpenCASCADE could not parse it)");
    if (reader.TransferRoots() == 0)
      throw std::runtime_error(where + ": the STEP file holds no shape that OpenCASCADE can transfer");
    const TopoDS_Shape shape = reader.OneShape();
    Bnd_Box box;
    BRepBndLib::Add(shape, box);
    if (box.IsVoid()) throw std::runtime_error(where + ": the STEP file's shapes are empty");
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const double z = has_z ? z_given : 0.5 * (z0 + z1);
    if (!(z > z0 && z < z1))
      throw std::runtime_error(where + ": slice plane z = " + number(z) + " lies outside the shapes (z from " +
                               number(z0) + " to " + number(z1) + " mm)");
    BRepAlgoAPI_Section section(shape, gp_Pln(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)), Standard_False);
    section.Approximation(Standard_False);
    section.Build();
    if (!section.IsDone()) throw std::runtime_error(where + ": sectioning the shapes at z = " + number(z) + " failed");
    std::vector<double> segments;
    double budget = max_step_points;
    for (TopExp_Explorer edges(section.Shape(), TopAbs_EDGE); edges.More(); edges.Next()) {
      const BRepAdaptor_Curve curve(TopoDS::Edge(edges.Current()));
      const double wanted = std::max(2.0, std::ceil(GCPnts_AbscissaPoint::Length(curve) / resolution));
      if (!(wanted <= budget))
        throw std::runtime_error(where + ": the section at z = " + number(z) + " needs more than the budget of " +
                                 number(max_step_points) + " points at a " + number(resolution) +
                                 " mm resolution (docs/case-file.md)");
      budget -= wanted;
      GCPnts_UniformAbscissa abscissa(curve, static_cast<int>(wanted) + 1);
      if (!abscissa.IsDone()) throw std::runtime_error(where + ": an edge of the section cannot be sampled");
      gp_Pnt prev;
      for (int i = 1; i <= abscissa.NbPoints(); ++i) {
        const gp_Pnt p = curve.Value(abscissa.Parameter(i));
        if (i > 1) segments.insert(segments.end(), {prev.X(), prev.Y(), p.X(), p.Y()});
        prev = p;
      }
    }
    if (segments.empty())
      throw std::runtime_error(where + ": the plane z = " + number(z) + " does not cut any solid of the STEP file");
    out.assign(1, 'S');
    put(&z, sizeof z);
    const std::uint64_t count = segments.size() / 4;
    put(&count, sizeof count);
    put(segments.data(), segments.size() * sizeof(double));
  } catch (const Standard_Failure& failure) {
    out.assign(1, 'E');
    out += where + ": OpenCASCADE failed on the STEP file: " + failure.GetMessageString();
  } catch (const std::exception& e) {
    out.assign(1, 'E');
    out += e.what();
  }
  return write_all(fd, out) ? 0 : 1;
}
