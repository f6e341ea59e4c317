// symdock — outward-rounded interval arithmetic of the certified lower bound
// (planner/bound/lower_bound.hpp; docs/physics.md §3 forward kinematics, §11.4 goal set): sin/cos
// ranges of an angle interval, hull consistency of one term of a linear form, and the docking-axis
// slabs alpha + [-tol, tol] + 2 pi Z.
// Rounding: every returned bound is pushed outward so that it encloses the exact real range of the
// floating-point inputs (sin/cos ends by kTrigInflation = 1e-15, far above the <= 1 ulp error of
// std::sin/std::cos; quotients by 4 eps relative). Internal to the bound (not installed; namespace lb).
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

namespace symdock::lb {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kEps = std::numeric_limits<double>::epsilon();
inline constexpr double kTrigInflation = 1e-15;  ///< outward, on every sin/cos bound
inline constexpr double kPhiInflation = 1e-12;   ///< relative to the magnitudes summed into an angle
inline constexpr double kMarginFactor = 1e-11;   ///< relative to l (1 + sum r) + |target|: the enclosures

/// Outward bounds [lo, hi] of cos over the angle interval [a, b] (a <= b; width >= 2 pi: [-1, 1]).
void cosRange(double a, double b, double& lo, double& hi);
/// Outward bounds [lo, hi] of sin over [a, b].
void sinRange(double a, double b, double& lo, double& hi);
/// Both, from the end values ca = cos a, sa = sin a, cb = cos b, sb = sin b (computed by the caller).
void trigRanges(double a, double b, double ca, double sa, double cb, double sb, double& clo, double& chi, double& slo,
                double& shi);

/// Hull consistency of one term a y (a != 0) of a linear form whose terms sum to [Slo, Shi] (this
/// term's own range included) and must meet [Tlo, Thi] (+- margin): narrows [ylo, yhi], outward by
/// 4 eps relative; false when it becomes empty (or NaN).
bool contractTerm(double a, double Slo, double Shi, double Tlo, double Thi, double margin, double& ylo, double& yhi);

/// contractTerm() given the term's own range [t1, t2] = [min, max](a ylo, a yhi), as the caller
/// computed it for the sums. The same result. When neither end can move it returns before the two
/// divisions: the new ends are (z_lo, z_hi) / a, rounded outward, and for either sign of a the lower
/// end stays when z_lo <= min(a ylo, a yhi) and the upper one when z_hi >= max(a ylo, a yhi) (real
/// numbers; the quotient is then on the outer side of y, and rounding is monotone). t1, t2 are the
/// products rounded, so the tests take them 4 eps relative further (beyond their rounding), and not
/// below 1e-290, where a rounded product has no relative accuracy.
inline bool contractTermFrom(double a, double t1, double t2, double Slo, double Shi, double Tlo, double Thi,
                             double margin, double& ylo, double& yhi) {
  const double rest_lo = Slo - t1, rest_hi = Shi - t2;
  const double zlo = Tlo - rest_hi - margin, zhi = Thi - rest_lo + margin;
  if (std::abs(t1) >= 1e-290 && std::abs(t2) >= 1e-290 && zlo < t1 - 4.0 * kEps * std::abs(t1) &&
      zhi > t2 + 4.0 * kEps * std::abs(t2)) {
    return ylo <= yhi;
  }
  double nlo = (a > 0.0 ? zlo : zhi) / a, nhi = (a > 0.0 ? zhi : zlo) / a;
  nlo -= 4.0 * kEps * std::abs(nlo);
  nhi += 4.0 * kEps * std::abs(nhi);
  if (nlo > ylo) ylo = nlo;
  if (nhi < yhi) yhi = nhi;
  return ylo <= yhi;
}

/// The slabs alpha + 2 pi k + [-tol, tol] (k integer) meeting [lo, hi]: k in [kmin, kmax] (exact
/// floor/ceil; the caller pads lo, hi outward). False when none does.
bool axisSlabs(double lo, double hi, double alpha, double tol, double& kmin, double& kmax);

}  // namespace symdock::lb
