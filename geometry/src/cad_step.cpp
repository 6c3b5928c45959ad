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

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "cad_formats.hpp"
#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

namespace {
/// Points that tessellating the section of one STEP file may make.
constexpr std::size_t max_step_points = 2'000'000;

std::vector<Profile> section_in_this_process(const std::filesystem::path& path, std::optional<double> slice_z,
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

// Writes everything to a pipe, whole or not at all.
bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n <= 0) return false;
    p += n, size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

// OpenCASCADE is not hardened against malformed STEP files: a fuzzed file dereferences a null
// entity inside its parser (StepGeom_CartesianPoint::NbCoordinates, found by tests/fuzz). The
// file is therefore read in a child process with a time limit: a crash, hang or memory blow-up
// there becomes a clear error here. The child sends the loops, or the error text, through a
// pipe: tag 'L' + count + per loop (source, points), or tag 'E' + exit code + message.
std::vector<Profile> read_step_slice(const std::filesystem::path& path, std::optional<double> slice_z,
                                     double resolution) {
  const std::string where = path.string();
  int fds[2];
  if (::pipe(fds) != 0) throw IoError(fmt::format("{}: cannot create a pipe to read it: {}", where, std::strerror(errno)));
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) throw IoError(fmt::format("{}: cannot fork to read it: {}", where, std::strerror(errno)));
  if (child == 0) {
    ::close(fds[0]);
    ::alarm(120);
    std::string bytes;
    auto put = [&](const void* data, std::size_t size) { bytes.append(static_cast<const char*>(data), size); };
    try {
      const std::vector<Profile> loops = section_in_this_process(path, slice_z, resolution);
      bytes.assign(1, 'L');
      const std::uint64_t count = loops.size();
      put(&count, sizeof count);
      for (const Profile& loop : loops) {
        const std::uint64_t chars = loop.source.size(), points = loop.points.size();
        put(&chars, sizeof chars), put(loop.source.data(), chars);
        put(&points, sizeof points), put(loop.points.data(), points * sizeof(Vec2));
      }
    } catch (const Error& e) {
      bytes.assign(1, 'E');
      const std::int32_t code = static_cast<std::int32_t>(e.code());
      put(&code, sizeof code);
      bytes += e.what();
    } catch (const std::exception& e) {
      bytes.assign(1, 'E');
      const std::int32_t code = static_cast<std::int32_t>(ExitCode::input);
      put(&code, sizeof code);
      bytes += fmt::format("{}: OpenCASCADE failed on the STEP file: {}", where, e.what());
    }
    ::_exit(write_all(fds[1], bytes.data(), bytes.size()) ? 0 : 1);
  }
  ::close(fds[1]);
  std::string bytes;
  char buffer[65536];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw InputError(fmt::format("{}: OpenCASCADE {} while reading this STEP file (signal {}): the file is malformed or "
                                 "not supported; re-export it, or export the parts as STL or DXF",
                                 where, WTERMSIG(status) == SIGALRM ? "took more than 120 s" : "crashed",
                                 WTERMSIG(status)));
  std::size_t at = 1;
  auto take = [&](void* data, std::size_t size) {
    if (at + size > bytes.size()) throw InputError(fmt::format("{}: reading the STEP file failed (incomplete answer)", where));
    std::memcpy(data, bytes.data() + at, size);
    at += size;
  };
  if (bytes.empty() || (bytes[0] != 'L' && bytes[0] != 'E'))
    throw InputError(fmt::format("{}: reading the STEP file failed (the reader exited with status {})", where,
                                 WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  if (bytes[0] == 'E') {
    std::int32_t code = 0;
    take(&code, sizeof code);
    const std::string message = bytes.substr(at);
    if (code == static_cast<std::int32_t>(ExitCode::io)) throw IoError(message);
    throw InputError(message);
  }
  std::uint64_t count = 0;
  take(&count, sizeof count);
  std::vector<Profile> loops;
  for (std::uint64_t l = 0; l < count; ++l) {
    std::uint64_t chars = 0, points = 0;
    take(&chars, sizeof chars);
    if (chars > bytes.size()) throw InputError(fmt::format("{}: reading the STEP file failed (bad answer)", where));
    Profile loop;
    loop.source.resize(chars);
    take(loop.source.data(), chars);
    take(&points, sizeof points);
    if (points > bytes.size() / sizeof(Vec2)) throw InputError(fmt::format("{}: reading the STEP file failed (bad answer)", where));
    loop.points.resize(points);
    take(loop.points.data(), points * sizeof(Vec2));
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace gerosim::geometry
