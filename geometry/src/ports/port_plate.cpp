// Port plate designer (port_plate.hpp, docs/port-plate.md).
#include "gerosim/geometry/port_plate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180;

double wrap_positive(double a) {  // into [0, 2 pi)
  a = std::fmod(a, 2 * pi);
  return a < 0 ? a + 2 * pi : a;
}

double segment_distance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto point_segment = [](Vec2 p, Vec2 s0, Vec2 s1) { return norm(p - closest_on_segment(p, s0, s1)); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if ((d1 > 0) != (d2 > 0) && (d3 > 0) != (d4 > 0)) return 0;  // they cross
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b), point_segment(d, a, b)});
}

// One kidney end at the instant it times a chamber: from the kidney's inner side along the ray
// from the inner-rotor centre to the seal's inner point, across the seal gap, then along the ray
// from the outer-rotor centre through the seal's outer point to the kidney's outer side. Both
// outlines are star-shaped about their axes, so those rays run inside rotor material: at that
// instant only the seal gap joins the chamber to the kidney.
struct Edge {
  Vec2 inner_end, inner_point, outer_point, outer_end;
  double shaft_deg = 0;  ///< the event it times
  int seal = 0;          ///< and the seal that times it
  std::vector<Vec2> polyline() const { return {inner_end, inner_point, outer_point, outer_end}; }
};

double polyline_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = 1e300;
  for (std::size_t i = 0; i + 1 < a.size(); ++i)
    for (std::size_t j = 0; j + 1 < b.size(); ++j) d = std::min(d, segment_distance(a[i], a[i + 1], b[j], b[j + 1]));
  return d;
}

// The radius within which the outer outline is star-shaped about its axis: the smallest radius at
// which it starts to turn back in polar angle by more than `tolerance_mm` of arc (a pin ring
// whose bore lies beyond the pins' tangent circle folds back at sqrt(R^2 - r^2)); its largest
// radius if it never does. A kidney's outer side must stay inside it: beyond it the ray from
// the outer centre through a seal leaves the pin again into fluid of the next chamber.
double star_radius(const std::vector<Vec2>& outline, double tolerance_mm) {
  const std::size_t n = outline.size();
  double largest = 0, fold = 1e300;
  for (Vec2 p : outline) largest = std::max(largest, norm(p));
  auto turn = [&](std::size_t i) {
    const Vec2 a = outline[i % n], b = outline[(i + 1) % n];
    return std::atan2(cross(a, b), dot(a, b));
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!(turn(i) < 0) || turn(i + n - 1) < 0) continue;  // not the start of a run turning back
    double back_mm = 0;
    for (std::size_t j = i; j < i + n && turn(j) < 0; ++j) back_mm += -turn(j) * norm(outline[j % n]);
    if (back_mm > tolerance_mm) fold = std::min(fold, norm(outline[i]));
  }
  return std::min(largest, fold);
}

// A seal that times a port lies between a rotor's root circle and the kidney side the margin
// asks for: the side must come closer to the root there (design_port_plate).
struct SideBeyondSeal {
  bool inner;           ///< the inner side (else the outer one)
  double seal_radius;   ///< the seal's distance from that rotor's centre (mm)
  double shaft_deg;
};

// The kidney side circles: the rotors' root circles with the margins, or where a timing seal lies
// within a margin, sides placed between that root and the seal.
struct BandSides {
  std::optional<double> inner_mm, outer_mm;
};

class Designer {
public:
  Designer(const PumpDesign& design, const PortTiming& timing, const BandSides& sides = {})
      : timing_(timing), pump_(nominal(design)) {
    const PumpDesign& d = pump_.design();
    inner_root_ = 1e300;
    for (Vec2 p : d.inner.points) inner_root_ = std::min(inner_root_, norm(p));
    outer_root_ = star_radius(d.outer.points, star_tolerance_mm(d.outer));
    const double inner_root = inner_root_, outer_root = outer_root_;
    const Snapshot s = pump_.seals(0);
    inner_centre_ = s.inner_pose.apply({0, 0});
    outer_centre_ = s.outer_pose.apply({0, 0});
    r_in_ = sides.inner_mm.value_or(inner_root + timing.inner_margin_mm);
    r_out_ = sides.outer_mm.value_or(outer_root - timing.outer_margin_mm);
    if (!(r_out_ > r_in_ + norm(inner_centre_ - outer_centre_)))
      throw InputError(fmt::format(
          "port plate: the kidney band is empty: the inner-rotor root circle ({:.3f} mm) plus inner_margin_mm {} and the "
          "eccentricity {:.3f} mm reach beyond the outer-rotor root circle ({:.3f} mm) minus outer_margin_mm {}: reduce "
          "the margins",
          inner_root, timing.inner_margin_mm, norm(inner_centre_ - outer_centre_), outer_root, timing.outer_margin_mm));
    period_ = pump_.period_deg();
    check_counter_clockwise();
    find_dead_centres();
  }

  double inner_root() const { return inner_root_; }
  double outer_root() const { return outer_root_; }

  PortPlate design() {
    PortPlate plate;
    plate.timing = timing_;
    plate.tdc_deg = tdc_, plate.bdc_deg = bdc_, plate.period_deg = period_;
    plate.inner_radius_mm = r_in_, plate.outer_radius_mm = r_out_;
    events(timing_.land_tdc_deg, timing_.land_bdc_deg);  // the asked timing must leave room already
    // The land at each dead centre is widened (the earlier port closes earlier, the pre-angles
    // stay) until the material between the kidneys is at least min_land_width_mm.
    const auto [land_bdc, width_bdc] = widened_land(bdc_, timing_.precompression_deg, timing_.land_bdc_deg, "BDC", plate);
    const auto [land_tdc, width_tdc] =
        widened_land(tdc_ + period_, timing_.predecompression_deg, timing_.land_tdc_deg, "TDC", plate);
    plate.land_bdc_deg = land_bdc, plate.land_tdc_deg = land_tdc;
    plate.land_width_bdc_mm = width_bdc, plate.land_width_tdc_mm = width_tdc;
    const Events e = events(land_tdc, land_bdc);
    plate.suction_opens_deg = e.suction_opens, plate.suction_closes_deg = e.suction_closes;
    plate.delivery_opens_deg = e.delivery_opens, plate.delivery_closes_deg = e.delivery_closes;
    const Edge ends[2][2] = {{edge(plate.suction_opens_deg, front_seal), edge(plate.suction_closes_deg, rear_seal)},
                             {edge(plate.delivery_opens_deg, front_seal), edge(plate.delivery_closes_deg, rear_seal)}};
    plate.suction = kidney(ends[0][0], ends[0][1], "suction");
    plate.delivery = kidney(ends[1][0], ends[1][1], "delivery");
    for (std::size_t i = 0; i < timing_.grooves.size(); ++i) {
      const GrooveSpec& g = timing_.grooves[i];
      const int port = g.port == "suction" ? 0 : 1;
      plate.grooves.push_back(groove(g, i, ends[port][g.end == "opening" ? 0 : 1], port == 0 ? plate.delivery : plate.suction));
    }
    if (!plate.grooves.empty()) check_grooves(plate, ends);
    return plate;
  }

private:
  static constexpr int rear_seal = 0, front_seal = 1;  // DC 0 lies between seals 0 and 1
  PortTiming timing_;
  Pump pump_;
  Vec2 inner_centre_, outer_centre_;
  double r_in_ = 0, r_out_ = 0, period_ = 0, tdc_ = 0, bdc_ = 0;
  double inner_root_ = 0, outer_root_ = 0;

  // With grooves, DC 0 is followed through both dead centres (0.25 deg steps over the land and
  // 12 deg either side; the table's audit checks every table angle): no angle may open it to both
  // ports. Each groove's advance is measured to 0.1 deg.
  void check_grooves(PortPlate& plate, const Edge (&ends)[2][2]) const {
    const Pump grooved(with_port_plate(pump_.design(), plate));
    auto areas = [&](double shaft_deg) {
      const ChamberFeatures f = grooved.evaluate_ports(shaft_deg).chambers.front();
      return std::array<double, 4>{f.port_area_mm2[0], f.port_area_mm2[1], f.groove_area_mm2[0], f.groove_area_mm2[1]};
    };
    const double windows[2][2] = {{plate.delivery_closes_deg - 12, plate.suction_opens_deg + period_ + 12},
                                  {plate.suction_closes_deg - 12, plate.delivery_opens_deg + 12}};
    for (const auto& [from, to] : windows)
      for (double a = from; a <= to; a += 0.25) {
        const auto x = areas(a);
        if (x[0] > 0 && x[1] > 0)
          throw InputError(fmt::format(
              "port plate: with its grooves DC 0 is open to both ports at {:.2f} deg shaft angle (suction {:.4g} mm², of "
              "which grooves {:.4g}; delivery {:.4g} mm², of which grooves {:.4g}): shorten the grooves or lengthen the "
              "land (land_tdc_deg = {:.3f}, land_bdc_deg = {:.3f})",
              std::fmod(a, period_), x[0], x[2], x[1], x[3], plate.land_tdc_deg, plate.land_bdc_deg));
      }
    for (std::size_t i = 0; i < plate.grooves.size(); ++i) {
      Groove& g = plate.grooves[i];
      const GrooveSpec& spec = timing_.grooves[i];
      const Edge& e = ends[g.port][spec.end == "opening" ? 0 : 1];
      const double step = spec.end == "opening" ? -0.1 : 0.1;
      int n = 0;
      while (n < 600 && areas(e.shaft_deg + step * (n + 1))[2 + g.port] > 0) ++n;
      g.advance_deg = 0.1 * n;
    }
  }

  // DC 0's port events (shaft deg) for these lands and the asked pre-angles. Both kidneys need a
  // positive span between their opening and closing.
  struct Events {
    double suction_opens, suction_closes, delivery_opens, delivery_closes;
  };
  Events events(double land_tdc, double land_bdc) const {
    const Events e{tdc_ + timing_.predecompression_deg, bdc_ + timing_.precompression_deg - land_bdc,
                   bdc_ + timing_.precompression_deg, tdc_ + period_ + timing_.predecompression_deg - land_tdc};
    if (!(e.suction_closes > e.suction_opens) || !(e.delivery_closes > e.delivery_opens))
      throw InputError(fmt::format(
          "port plate: the lands ({:.2f} deg at TDC, {:.2f} deg at BDC) and pre-angles leave no shaft angle for a kidney "
          "(suction {:.2f} to {:.2f} deg, delivery {:.2f} to {:.2f} deg; BDC at {:.2f}, TDC at {:.2f} deg): shorten the "
          "lands or the minimum land width",
          land_tdc, land_bdc, e.suction_opens, e.suction_closes, e.delivery_opens, e.delivery_closes, bdc_, tdc_));
    return e;
  }

  static PumpDesign nominal(PumpDesign d) {
    d.placement.inner_offset_mm = {};
    d.placement.outer_offset_mm = {};
    d.placement.relative_rotation_deg = 0;
    d.placement.contact_rotation = false;
    // Stand-in ports far outside the rotors: the designer reads seals and chambers, and the
    // ports it designs replace these.
    const Profile square{{{1e4, 1e4}, {1e4 + 1, 1e4}, {1e4 + 1, 1e4 + 1}, {1e4, 1e4 + 1}}, "port plate designer"};
    d.suction = square, d.delivery = square;
    return d;
  }

  double chamber_area(double shaft_deg) const { return pump_.evaluate_ports(shaft_deg).chambers[0].area_mm2; }

  void check_counter_clockwise() const {
    const Vec2 a = pump_.seals(0).seals[front_seal].outer_point, b = pump_.seals(1).seals[front_seal].outer_point;
    if (!(cross(a - outer_centre_, b - outer_centre_) > 0))
      throw GeometryError("port plate: the seals move clockwise with the shaft angle; the designer expects the "
                          "counter-clockwise drive of docs/conventions.md");
  }

  // DC 0's minimum and maximum volume: the extremes of 48 steps over the period, refined by
  // golden-section search within a step either side (the volume curve is smooth there), one
  // new area per iteration, to 0.618^24 = 1e-5 of the bracket (2e-4 deg for the G78).
  void find_dead_centres() {
    const int n = 48;
    std::vector<double> area(n);
    for (int j = 0; j < n; ++j) area[static_cast<std::size_t>(j)] = chamber_area(period_ * j / n);
    const auto [lo, hi] = std::minmax_element(area.begin(), area.end());
    const double h = period_ / n;
    auto refine = [&](double centre, double sign) {
      const double g = (std::sqrt(5.0) - 1) / 2;
      double a = centre - h, b = centre + h, c = b - g * (b - a), d = a + g * (b - a);
      double fc = sign * chamber_area(c), fd = sign * chamber_area(d);
      for (int i = 0; i < 24; ++i) {
        if (fc > fd) {
          b = d, d = c, fd = fc, c = b - g * (b - a), fc = sign * chamber_area(c);
        } else {
          a = c, c = d, fc = fd, d = a + g * (b - a), fd = sign * chamber_area(d);
        }
      }
      return 0.5 * (a + b);
    };
    tdc_ = refine(h * static_cast<double>(lo - area.begin()), -1);
    bdc_ = refine(h * static_cast<double>(hi - area.begin()), +1);
    tdc_ = std::fmod(tdc_ + period_, period_);
    while (bdc_ < tdc_) bdc_ += period_;
    while (bdc_ > tdc_ + period_) bdc_ -= period_;
  }

  Edge edge(double shaft_deg, int seal) const {
    const Seal q = pump_.seals(shaft_deg).seals[static_cast<std::size_t>(seal)];
    const Vec2 from_inner = q.inner_point - inner_centre_, from_outer = q.outer_point - outer_centre_;
    // Within a margin but clear of the root circle (by more than a micrometre): the side can move.
    if (!(norm(from_inner) > r_in_) && norm(from_inner) > inner_root_ + 1e-3) throw SideBeyondSeal{true, norm(from_inner), shaft_deg};
    if (!(norm(from_outer) < r_out_) && norm(from_outer) < outer_root_ - 1e-3)
      throw SideBeyondSeal{false, norm(from_outer), shaft_deg};
    if (!(norm(from_inner) > r_in_ && norm(from_outer) < r_out_))
      throw GeometryError(fmt::format(
          "port plate: the seal that times a port at {:.3f} deg shaft angle, at ({:.3f}, {:.3f}) mm, lies outside the "
          "kidney band ({:.3f} mm from the inner-rotor centre, the band's inner side at {:.3f} mm; {:.3f} mm from the "
          "outer-rotor centre, its outer side at {:.3f} mm): reduce inner_margin_mm or outer_margin_mm",
          shaft_deg, q.outer_point.x, q.outer_point.y, norm(from_inner), r_in_, norm(from_outer), r_out_));
    return {inner_centre_ + from_inner * (r_in_ / norm(from_inner)), q.inner_point, q.outer_point,
            outer_centre_ + from_outer * (r_out_ / norm(from_outer)), shaft_deg, seal};
  }

  // The land angle at a dead centre and the land width it gives: the closing edge (rear seal at
  // centre + pre - land) against the opening edge (front seal at centre + pre).
  std::pair<double, double> widened_land(double centre, double pre, double land, const char* name, PortPlate& plate) const {
    const Edge opening = edge(centre + pre, front_seal);
    auto width = [&](double l) {
      const Edge closing = edge(centre + pre - l, rear_seal);
      return polyline_distance(closing.polyline(), opening.polyline());
    };
    const double asked = width(land);
    if (asked >= timing_.min_land_width_mm) return {land, asked};
    double lo = land, hi = land;
    while (width(hi) < timing_.min_land_width_mm) {
      lo = hi, hi += 0.5;
      if (hi > land + 90)
        throw GeometryError(fmt::format("port plate: no land angle up to {:.1f} deg at {} gives the minimum land width "
                                        "{} mm: reduce min_land_width_mm",
                                        hi, name, timing_.min_land_width_mm));
    }
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      (width(mid) < timing_.min_land_width_mm ? lo : hi) = mid;
    }
    plate.notes.push_back(fmt::format("the land at {} is widened from {:.3f} to {:.3f} deg (the earlier port closes "
                                      "earlier): at {:.3f} deg it was {:.3f} mm wide, below min_land_width_mm = {} mm",
                                      name, land, hi, land, asked, timing_.min_land_width_mm));
    return {hi, width(hi)};
  }

  // A groove from a kidney end into the land: an arc about the outer-rotor centre, midway across
  // the kidney band where the end crosses it, backwards (clockwise) from an opening end and
  // forwards from a closing one. At the end's event DC 0 lies a little way along that arc (the
  // kidney end runs along the rays through the seal, the chamber's flank does not): the groove
  // reaches `length_mm` beyond that point, so it connects the chamber earlier (later) by the
  // angle its front (rear) takes to cover that length: `advance_deg`.
  Groove groove(const GrooveSpec& spec, std::size_t index, const Edge& end, const Profile& other_kidney) const {
    Groove g;
    g.port = spec.port == "suction" ? 0 : 1;
    g.v_shaped = spec.shape == "v";
    g.width_mm = spec.width_mm, g.depth_mm = spec.depth_mm;
    if (spec.shape == "law") g.section_law_mm2 = spec.section_mm2;
    g.name = fmt::format("groove {} ({} {} end)", index, spec.port, spec.end);
    const std::vector<Vec2> line = end.polyline();
    const double r_mid = 0.5 * (norm(end.inner_end - outer_centre_) + norm(end.outer_end - outer_centre_));
    Vec2 start = line.front();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const double r0 = norm(line[i] - outer_centre_), r1 = norm(line[i + 1] - outer_centre_);
      if ((r0 - r_mid) * (r1 - r_mid) > 0) continue;
      double lo = 0, hi = 1;  // bisection along the segment for the radius r_mid
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((norm(line[i] + mid * (line[i + 1] - line[i]) - outer_centre_) - r_mid) * (r0 - r_mid) > 0 ? lo : hi) = mid;
      }
      start = line[i] + lo * (line[i + 1] - line[i]);
      break;
    }
    const Vec2 s0 = start - outer_centre_;
    const double radius = norm(s0), a0 = std::atan2(s0.y, s0.x), sense = spec.end == "opening" ? -1 : 1;
    auto on_arc = [&](double s) {
      const double a = a0 + sense * s / radius;
      return outer_centre_ + radius * Vec2{std::cos(a), std::sin(a)};
    };
    const std::vector<Vec2> chamber = pump_.evaluate_ports(end.shaft_deg).chamber_polygons.front();
    double dead = -1;
    for (double s = 0; s < 0.5 * pi * radius; s += 0.01)
      if (contains(chamber, on_arc(s))) {
        dead = s;
        break;
      }
    if (dead < 0)
      throw GeometryError(fmt::format("port plate: DC 0 never crosses the arc of {} (radius {:.3f} mm about the outer-rotor "
                                      "centre) at the kidney's event ({:.3f} deg): no groove can reach it there",
                                      g.name, radius, end.shaft_deg));
    const double total = dead + spec.length_mm;
    const int pieces = std::max(8, static_cast<int>(std::ceil(total / std::min(timing_.resolution_mm, 0.1))));
    for (int i = 0; i <= pieces; ++i) g.centreline.push_back(on_arc(total * i / pieces));
    // It must stay in the kidney band and keep the minimum land width to the other kidney.
    const double half = 0.5 * spec.width_mm;
    double to_inner = 1e300, to_outer = 1e300;
    for (Vec2 p : g.centreline)
      to_inner = std::min(to_inner, norm(p - inner_centre_) - r_in_), to_outer = std::min(to_outer, r_out_ - norm(p - outer_centre_));
    if (!(half < std::min(to_inner, to_outer)))
      throw InputError(fmt::format("port plate: {} is {} mm wide, but the kidney band leaves {:.3f} mm either side of its "
                                   "centreline: make it narrower",
                                   g.name, spec.width_mm, std::min(to_inner, to_outer)));
    const std::vector<Vec2> outline = g.outline();
    double gap = 1e300;
    for (Vec2 p : outline)
      for (std::size_t i = 0; i < other_kidney.points.size(); ++i)
        gap = std::min(gap, norm(p - closest_on_segment(p, other_kidney.points[i],
                                                        other_kidney.points[(i + 1) % other_kidney.points.size()])));
    if (!(gap >= timing_.min_land_width_mm))
      throw InputError(fmt::format("port plate: {} ({} mm long) comes within {:.3f} mm of the other kidney, less than "
                                   "min_land_width_mm = {} mm: shorten it",
                                   g.name, spec.length_mm, gap, timing_.min_land_width_mm));
    return g;
  }

  // The rounded corner where a kidney end's ray meets a side circle: a fillet of radius
  // end_radius_mm tangent to the ray (at `on_ray`) and to the circle (at `on_circle`), inside the
  // kidney; with radius 0 both are the sharp corner. The ray runs from `from` (the seal's point)
  // through `corner`; `into` points from the ray into the kidney; `outside_circle` says which side
  // of the circle the kidney lies on (the inner side circle: outside it).
  struct Fillet {
    Vec2 on_ray, on_circle, centre;
  };
  Fillet fillet(Vec2 from, Vec2 corner, Vec2 into, Vec2 centre, double radius, bool outside_circle, const char* what) const {
    const double rho = timing_.end_radius_mm;
    if (rho == 0) return {corner, corner, corner};
    const Vec2 u = (corner - from) * (1.0 / norm(corner - from));
    const Vec2 d = from + rho * into - centre;
    const double reach = outside_circle ? radius + rho : radius - rho;
    const double b = dot(d, u), disc = b * b - norm2(d) + reach * reach;
    const double t = disc >= 0 ? -b + (outside_circle ? -1 : 1) * std::sqrt(disc) : -1;
    if (!(t > 0 && t < norm(corner - from)))
      throw InputError(fmt::format("port plate: end_radius_mm = {} does not fit the {} corner of a kidney end ({:.3f} mm "
                                   "from the seal to the corner): make it smaller",
                                   rho, what, norm(corner - from)));
    const Vec2 c = from + t * u + rho * into;
    return {from + t * u, centre + (c - centre) * (radius / norm(c - centre)), c};
  }

  void push_arc(std::vector<Vec2>& pts, Vec2 centre, double radius, Vec2 a, Vec2 b) const {
    if (timing_.end_radius_mm == 0) return;
    const double a0 = std::atan2(a.y - centre.y, a.x - centre.x);
    double sweep = std::atan2(b.y - centre.y, b.x - centre.x) - a0;
    while (sweep > pi) sweep -= 2 * pi;
    while (sweep <= -pi) sweep += 2 * pi;
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(sweep) * radius / timing_.resolution_mm)));
    for (int i = 0; i <= n; ++i) {
      const double angle = a0 + sweep * i / n;
      pts.push_back(centre + radius * Vec2{std::cos(angle), std::sin(angle)});
    }
  }

  // Outer side from the start edge to the end edge (counter-clockwise about the outer-rotor
  // centre), in along the end edge, inner side back (about the inner-rotor centre), out along the
  // start edge; the four corners rounded by end_radius_mm.
  Profile kidney(const Edge& start, const Edge& end, const char* name) const {
    // Into the kidney from each end: counter-clockwise (about the outer centre) of the start end,
    // clockwise of the end end.
    auto into = [&](const Edge& e, double sense, Vec2 a, Vec2 b) {
      Vec2 n = perp((b - a) * (1.0 / norm(b - a)));
      if (sense * dot(n, perp(e.outer_point - outer_centre_)) < 0) n = -1.0 * n;
      return n;
    };
    const Fillet so = fillet(start.outer_point, start.outer_end, into(start, 1, start.outer_point, start.outer_end),
                             outer_centre_, r_out_, false, "outer");
    const Fillet si = fillet(start.inner_point, start.inner_end, into(start, 1, start.inner_point, start.inner_end),
                             inner_centre_, r_in_, true, "inner");
    const Fillet eo = fillet(end.outer_point, end.outer_end, into(end, -1, end.outer_point, end.outer_end), outer_centre_,
                             r_out_, false, "outer");
    const Fillet ei = fillet(end.inner_point, end.inner_end, into(end, -1, end.inner_point, end.inner_end), inner_centre_,
                             r_in_, true, "inner");
    std::vector<Vec2> pts;
    const Vec2 o0 = so.on_circle - outer_centre_, o1 = eo.on_circle - outer_centre_;
    const double a0 = std::atan2(o0.y, o0.x), sweep_out = wrap_positive(std::atan2(o1.y, o1.x) - a0);
    const Vec2 i0 = si.on_circle - inner_centre_, i1 = ei.on_circle - inner_centre_;
    const double b0 = std::atan2(i0.y, i0.x), sweep_in = wrap_positive(std::atan2(i1.y, i1.x) - b0);
    if (sweep_out > pi || sweep_in > 1.5 * pi)
      throw GeometryError(fmt::format("port plate: the {} kidney would span {:.1f} deg of the outer side: the timing "
                                      "leaves it no room", name, sweep_out / deg));
    const double rho = timing_.end_radius_mm;
    push_arc(pts, so.centre, rho, so.on_ray, so.on_circle);
    const int n_out = std::max(4, static_cast<int>(std::ceil(sweep_out * r_out_ / timing_.resolution_mm)));
    for (int i = 0; i <= n_out; ++i) {
      const double a = a0 + sweep_out * i / n_out;
      pts.push_back(outer_centre_ + r_out_ * Vec2{std::cos(a), std::sin(a)});
    }
    push_arc(pts, eo.centre, rho, eo.on_circle, eo.on_ray);
    pts.push_back(end.outer_point), pts.push_back(end.inner_point);
    push_arc(pts, ei.centre, rho, ei.on_ray, ei.on_circle);
    const int n_in = std::max(4, static_cast<int>(std::ceil(sweep_in * r_in_ / timing_.resolution_mm)));
    for (int i = n_in; i >= 0; --i) {
      const double b = b0 + sweep_in * i / n_in;
      pts.push_back(inner_centre_ + r_in_ * Vec2{std::cos(b), std::sin(b)});
    }
    push_arc(pts, si.centre, rho, si.on_circle, si.on_ray);
    pts.push_back(start.inner_point), pts.push_back(start.outer_point);
    // Points closer than a nanometre (an arc's end on the next arc's start) would be "repeated".
    std::vector<Vec2> clean;
    for (Vec2 p : pts)
      if (clean.empty() || norm(p - clean.back()) > 1e-9) clean.push_back(p);
    while (clean.size() > 1 && norm(clean.front() - clean.back()) <= 1e-9) clean.pop_back();
    return validated({clean, fmt::format("port plate designer ({} kidney)", name)}, fmt::format("{} port", name));
  }
};

}  // namespace

const std::array<PortTimingField, 8>& port_timing_fields() {
  static const std::array<PortTimingField, 8> fields{{{"land_tdc_deg", &PortTiming::land_tdc_deg, 0, 90},
                                                      {"land_bdc_deg", &PortTiming::land_bdc_deg, 0, 90},
                                                      {"precompression_deg", &PortTiming::precompression_deg, -90, 90},
                                                      {"predecompression_deg", &PortTiming::predecompression_deg, -90, 90},
                                                      {"min_land_width_mm", &PortTiming::min_land_width_mm, 0, 100},
                                                      {"inner_margin_mm", &PortTiming::inner_margin_mm, 0, 100},
                                                      {"outer_margin_mm", &PortTiming::outer_margin_mm, 0, 100},
                                                      {"end_radius_mm", &PortTiming::end_radius_mm, 0, 20}}};
  return fields;
}

void PortTiming::check(const std::string& prefix) const {
  auto in = [&](const char* key, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi))
      throw InputError(fmt::format("'{}{}' = {} is out of range: expected {} to {}", prefix, key, value, lo, hi));
  };
  for (const PortTimingField& f : port_timing_fields()) in(f.key, this->*f.value, f.lower, f.upper);
  in("resolution_mm", resolution_mm, 1e-3, 10);
  for (std::size_t i = 0; i < grooves.size(); ++i) {
    const GrooveSpec& g = grooves[i];
    const std::string at = fmt::format("{}grooves[{}].", prefix, i);
    if (g.port != "suction" && g.port != "delivery")
      throw InputError(fmt::format("'{}port' = '{}': expected \"suction\" or \"delivery\"", at, g.port));
    if (g.end != "opening" && g.end != "closing")
      throw InputError(fmt::format("'{}end' = '{}': expected \"opening\" or \"closing\"", at, g.end));
    if (g.shape != "v" && g.shape != "u" && g.shape != "law")
      throw InputError(fmt::format("'{}shape' = '{}': expected \"v\", \"u\" or \"law\"", at, g.shape));
    for (auto [key, value] : {std::pair{"length_mm", g.length_mm}, std::pair{"width_mm", g.width_mm}, std::pair{"depth_mm", g.depth_mm}})
      if (!(value > 0 && value <= 100) && !(g.shape == "law" && std::string(key) == "depth_mm"))
        throw InputError(fmt::format("'{}{}' = {} is out of range: expected > 0 and <= 100", at, key, value));
    if (g.shape == "law") {
      if (g.section_mm2.size() < 2 || g.section_mm2.size() > 1000)
        throw InputError(fmt::format("'{}section_mm2' holds {} values: a law needs 2 to 1000 (kidney end to tip)", at,
                                     g.section_mm2.size()));
      for (double a : g.section_mm2)
        if (!(a >= 0 && a <= g.width_mm * 100))
          throw InputError(fmt::format("'{}section_mm2' holds {}: sections must be >= 0 mm² (and below width x 100 mm)", at, a));
      if (!(g.section_mm2.front() > 0))
        throw InputError(fmt::format("'{}section_mm2' starts with 0: the groove must be open at the kidney end", at));
    } else if (!g.section_mm2.empty()) {
      throw InputError(fmt::format("'{}section_mm2' is for shape = \"law\" only", at));
    }
  }
}

// The margins are what the designer aims at; a seal that times a port inside one (a tight valley
// at TDC, a small clearance above the root) moves that side halfway from the root to the seal,
// with a note, instead of refusing the pump: the kidney must reach the seal to time it.
PortPlate design_port_plate(const PumpDesign& design, const PortTiming& timing) {
  timing.check();
  BandSides sides;
  std::vector<std::string> notes;
  for (int attempt = 0;; ++attempt) {
    std::optional<Designer> designer;  // outside the try: the catch reads its root circles
    try {
      designer.emplace(design, timing, sides);
      PortPlate plate = designer->design();
      plate.notes.insert(plate.notes.begin(), notes.begin(), notes.end());
      return plate;
    } catch (const SideBeyondSeal& s) {
      if (attempt == 8 || !designer) throw GeometryError("port plate: the kidney sides do not settle between the seals");
      const double root = s.inner ? designer->inner_root() : designer->outer_root();
      const double side = root + 0.5 * (s.seal_radius - root);
      (s.inner ? sides.inner_mm : sides.outer_mm) = side;
      notes.push_back(fmt::format(
          "the seal that times a port at {:.3f} deg shaft angle lies {:.3f} mm from the {}-rotor centre, within {} = {} "
          "mm of its root circle ({:.3f} mm): the kidneys' {} side was placed at {:.3f} mm, halfway between the root and "
          "the seal",
          s.shaft_deg, s.seal_radius, s.inner ? "inner" : "outer", s.inner ? "inner_margin_mm" : "outer_margin_mm",
          s.inner ? timing.inner_margin_mm : timing.outer_margin_mm, root, s.inner ? "inner" : "outer", side));
    }
  }
}

PumpDesign with_port_plate(PumpDesign design, const PortPlate& plate) {
  design.suction = plate.suction, design.delivery = plate.delivery;
  design.grooves = plate.grooves;
  return design;
}

void write_port_plate_files(const std::filesystem::path& folder, const PortPlate& plate, const std::string& about) {
  write_txt(folder / "suction.txt", plate.suction, about + "\nsuction kidney, housing frame, mm");
  write_txt(folder / "delivery.txt", plate.delivery, about + "\ndelivery kidney, housing frame, mm");
  write_dxf(folder / "suction.dxf", {plate.suction});
  write_dxf(folder / "delivery.dxf", {plate.delivery});
  for (std::size_t i = 0; i < plate.grooves.size(); ++i) {
    const Profile outline{plate.grooves[i].outline(), plate.grooves[i].name};
    write_txt(folder / fmt::format("groove_{}.txt", i), outline,
              about + fmt::format("\n{}, plan outline, housing frame, mm (section law: docs/port-plate.md)", plate.grooves[i].name));
    write_dxf(folder / fmt::format("groove_{}.dxf", i), {outline});
  }
}

std::string port_plate_json(const PortPlate& p) {
  nlohmann::json j;
  j["timing_asked"] = nlohmann::json::object();
  for (const PortTimingField& f : port_timing_fields()) j["timing_asked"][f.key] = p.timing.*f.value;
  auto wrapped = [&](double a) { return p.period_deg > 0 ? std::fmod(std::fmod(a, p.period_deg) + p.period_deg, p.period_deg) : a; };
  j["period_deg"] = p.period_deg;
  j["dc0_min_volume_deg"] = wrapped(p.tdc_deg);
  j["dc0_max_volume_deg"] = wrapped(p.bdc_deg);
  j["dc0_events_deg"] = {{"suction_opens", wrapped(p.suction_opens_deg)},
                         {"suction_closes", wrapped(p.suction_closes_deg)},
                         {"delivery_opens", wrapped(p.delivery_opens_deg)},
                         {"delivery_closes", wrapped(p.delivery_closes_deg)}};
  j["land_tdc_deg"] = p.land_tdc_deg;
  j["land_bdc_deg"] = p.land_bdc_deg;
  j["land_width_tdc_mm"] = p.land_width_tdc_mm;
  j["land_width_bdc_mm"] = p.land_width_bdc_mm;
  j["kidney_inner_radius_mm"] = p.inner_radius_mm;
  j["kidney_outer_radius_mm"] = p.outer_radius_mm;
  j["suction_area_mm2"] = signed_area(p.suction.points);
  j["delivery_area_mm2"] = signed_area(p.delivery.points);
  j["notes"] = p.notes;
  j["grooves"] = nlohmann::json::array();
  for (std::size_t i = 0; i < p.grooves.size(); ++i) {
    const Groove& g = p.grooves[i];
    const GrooveSpec& spec = p.timing.grooves.at(i);
    j["grooves"].push_back({{"name", g.name},
                            {"port", spec.port},
                            {"end", spec.end},
                            {"shape", spec.shape},
                            {"length_mm", g.length_mm()},
                            {"width_mm", g.width_mm},
                            {"depth_mm", g.depth_mm},
                            {"section_at_kidney_mm2", g.section_mm2(0)},
                            {"section_law_mm2", g.section_law_mm2},
                            {"advance_deg", g.advance_deg},
                            {"start_mm", {g.centreline.front().x, g.centreline.front().y}},
                            {"tip_mm", {g.centreline.back().x, g.centreline.back().y}}});
  }
  return j.dump(2);
}

}  // namespace gerosim::geometry
