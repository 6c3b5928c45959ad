#pragma once
// The memories of a pump run (memory.hpp): each says how its part of the state forgets the start
// and how far from periodic it is at a cycle's end. docs/theory-solver.md, "Periodic steady state".
#include <optional>
#include <vector>

#include "memory.hpp"
#include "run_context.hpp"

namespace gerosim::solver::steady {

/// The chamber and port pressures of a pump between held boundaries (or behind a fast delivery
/// volume): a chamber forgets its start as soon as it opens to a port, so a cycle that ends
/// where it began is the periodic one. Mismatch: the largest pressure change over the cycle in
/// units of steady_tolerance times the pressure difference at the cycle's start (at least 1 bar).
class HeldChambers : public Memory {
public:
  HeldChambers(const RunContext& run, double delivery_at_cycle_start_Pa);
  void judge(const std::vector<double>& cycle_start, const std::vector<double>& end, double mean_delivery_Pa,
             double mean_mass_out_kg_s, Verdict& verdict) override;

private:
  const RunContext& run_;
  double tolerance_Pa_;
};

/// A delivery volume behind a load orifice (no line, no inlet restriction): one memory of time
/// constant C R, measured from each cycle's means; its decay per cycle is exp(-T / (C R)).
class DeliveryVolume : public Memory {
public:
  DeliveryVolume(const RunContext& run, const DeliverySide& side) : run_(run), side_(side) {}
  void judge(const std::vector<double>& cycle_start, const std::vector<double>& end, double mean_delivery_Pa,
             double mean_mass_out_kg_s, Verdict& verdict) override;
  /// exp(-T / (C R)) for a cycle of T s, C in m3/Pa and R in Pa s/m3 (0 for no resistance).
  static double decay_per_cycle(double cycle_s, double compliance_m3_per_Pa, double resistance_Pa_s_per_m3);

private:
  const RunContext& run_;
  const DeliverySide& side_;
};

/// A moving outer rotor's centre. Its pre-roll samples the centre once per chamber pitch and,
/// after the fifth, jumps over the rest of the approach by the fitted pitch-to-pitch map
/// (rotor_orbit.hpp), whose spectral radius to the power z_o is then the first cycle's decay.
/// Mismatch: the centre's change over the cycle in units of max(1 nm, steady_tolerance times the
/// bearing clearance); decay: the ratio of the last two cycles' mismatches.
class RotorOrbitMemory : public Memory {
public:
  /// `pitches`: the pre-roll's length (0: the run starts at the cycle, no pre-roll).
  RotorOrbitMemory(const RunContext& run, int pitches) : run_(run), pitches_(pitches) {}
  bool pre_roll(CvodeIntegrator& integrator, std::vector<double>& y, double t_start) override;
  void judge(const std::vector<double>& cycle_start, const std::vector<double>& end, double mean_delivery_Pa,
             double mean_mass_out_kg_s, Verdict& verdict) override;

private:
  const RunContext& run_;
  int pitches_;
  double first_cycle_decay_ = 1.0;  ///< unknown unless the pre-roll measures it
  double previous_mismatch_ = 0;    ///< the last cycle's, in tolerances
};

/// A delivery line: its pressures never repeat to the tolerance at one instant (integration
/// noise), so it is accepted on cycle means (CycleMeans). Its pre-roll integrates pitch by pitch
/// and, where the pitch means of the delivery pressure fall like one geometric mode, takes the
/// mode's error off the port and the line (Aitken's limit).
class LineStart : public Memory {
public:
  LineStart(const RunContext& run, int pitches) : run_(run), pitches_(pitches) {}
  bool pre_roll(CvodeIntegrator& integrator, std::vector<double>& y, double t_start) override;
  struct Mode {
    double limit;         ///< Aitken's limit of the means
    double error_at_end;  ///< the mode's error at the last pitch's end (its mean's error times decay / (e^decay - 1))
  };
  /// The geometric mode that the last five pitch means follow (the last three ratios agree and
  /// lie in (0.02, 0.9)), if they do.
  static std::optional<Mode> geometric_mode(const std::vector<double>& means);

private:
  const RunContext& run_;
  int pitches_;
};

}  // namespace gerosim::solver::steady
