#pragma once
// The outer rotor running in the housing bore as a hydrodynamic journal bearing of finite
// length (paper figure 1, journal-bearing model; docs/theory-solver.md derives the method).
//
// Reynolds' equation for an incompressible isoviscous film with cavitation (pressure clipped at
// zero, Reynolds/Swift-Stieber condition), solved by finite differences with projected SOR
// (Christopherson 1941) over the whole film. Booker's transformation (J. Lubr. Technol. 1965,
// "Dynamically loaded journal bearings: mobility method of solution") turns a journal spinning
// at omega with centre velocity V into a pure squeeze film of velocity V - (omega / 2) z x e, so
// one dimensionless table of squeeze forces over (eccentricity ratio, direction of the squeeze
// velocity) serves every speed, viscosity, load and motion: the film force for a given state,
// and its inverse, the centre velocity for a given load (the mobility method).
#include <array>
#include <memory>

namespace gerosim::solver {

struct BearingParameters {
  double radius_m = 0.03;      ///< journal (outer-rotor outside) radius R
  double width_m = 0.01;       ///< bearing length L
  double clearance_m = 20e-6;  ///< radial clearance c
  void check() const;          ///< throws InputError naming the value
};

using Vec = std::array<double, 2>;

/// State of the film at one instant.
struct BearingState {
  double eccentricity_ratio = 0;   ///< |e| / c
  double min_film_m = 0;           ///< c (1 - eps)
  double load_N = 0;               ///< |film force|
  double attitude_deg = 0;         ///< angle from the line of centres to the load, in the sense of rotation
  double friction_torque_Nm = 0;   ///< viscous drag on the journal (Petroff term / sqrt(1 - eps^2) + e W sin(phi) / 2)
};

class JournalBearing {
public:
  /// Builds (or takes from a process-wide cache, keyed by L / D) the squeeze-force table.
  explicit JournalBearing(const BearingParameters& parameters);
  ~JournalBearing();
  JournalBearing(JournalBearing&&) noexcept;

  const BearingParameters& parameters() const { return p_; }
  double max_eccentricity_ratio() const;  ///< the table's range (0.95)

  /// Film force on the journal (N, housing frame) for centre displacement e (m, from the bore
  /// centre) and centre velocity v (m/s), journal speed omega (rad/s), viscosity mu (Pa s).
  Vec force(const Vec& e, const Vec& v, double omega, double mu) const;
  /// The centre velocity at which the film force equals `film_force` (N): the mobility method.
  /// Throws NumericalError beyond the table's eccentricity range (the film would collapse).
  /// `beta_hint`, if given, holds the squeeze direction of a nearby earlier call (radians from
  /// the line of centres) to start from, and receives this call's: an integration calls this
  /// at states close together, and the search then takes a few steps instead of a scan.
  Vec velocity(const Vec& e, const Vec& film_force, double omega, double mu, double* beta_hint = nullptr) const;
  /// Film figures for a state (force from force(), friction torque on the journal).
  BearingState state(const Vec& e, const Vec& v, double omega, double mu) const;
  /// The displacement at which a steady journal (v = 0) carries `film_force` (quasi-static
  /// equilibrium, for fixed-position runs); throws NumericalError if no such position exists.
  Vec steady_position(const Vec& film_force, double omega, double mu) const;

  struct Table;

private:
  BearingParameters p_;
  std::shared_ptr<const Table> table_;
  Vec squeeze_force(const Vec& e, const Vec& v_squeeze, double mu) const;
  /// 6 mu R^3 L / c^3: the film force per unit squeeze speed and unit table value (N s/m).
  double film_constant(double mu) const;
};

/// Short-bearing (Ocvirk) closed form with the half-Sommerfeld film, for checks: load (N) and
/// attitude angle (deg) of a journal at eccentricity ratio eps spinning at omega.
std::pair<double, double> ocvirk_short_bearing(const BearingParameters& p, double eps, double omega, double mu);

}  // namespace gerosim::solver
