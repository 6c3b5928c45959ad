#pragma once
// One bracketing root finder for the whole project (contact rotation, gap lengths, the journal
// bearing's mobility and equilibrium).
#include <cmath>

namespace gerosim {

/// Illinois regula falsi on a bracket [a, b] whose ends have values of opposite signs:
/// superlinear, and it never leaves the bracket. Stops when |f| <= f_tolerance or the bracket is
/// narrower than x_tolerance, and returns the last secant point.
template <class F>
double illinois_root(F&& f, double a, double fa, double b, double fb, double x_tolerance, double f_tolerance,
                     int max_iterations) {
  int side = 0;
  for (int it = 0; it < max_iterations && std::abs(b - a) > x_tolerance; ++it) {
    const double c = (a * fb - b * fa) / (fb - fa);
    const double fc = f(c);
    if (std::abs(fc) <= f_tolerance) return c;
    if ((fc > 0) == (fb > 0)) {
      b = c, fb = fc;
      if (side == -1) fa /= 2;
      side = -1;
    } else {
      a = c, fa = fc;
      if (side == +1) fb /= 2;
      side = +1;
    }
  }
  return (a * fb - b * fa) / (fb - fa);
}

}  // namespace gerosim
