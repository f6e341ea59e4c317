#include "planner/bound/reachable_set.hpp"

#include "planner/bound/interval.hpp"

#include <algorithm>
#include <cmath>

namespace symdock {

double doubleIntegratorMaxDisplacement(double v, double t, double max_rate, double max_accel) {
  const double V = max_rate, A = max_accel;
  const double p = 0.5 * (v + A * t);  // peak of the triangular profile min(A s, v + A (t - s))
  if (p <= V) return (2.0 * p * p - v * v) / (2.0 * A);
  return (2.0 * V * V - v * v) / (2.0 * A) + V * (t - (2.0 * V - v) / A);
}

namespace lb {

double rateRootError(double t, double V, double A, double scale) {
  // The roots are sqrt(arg) with |arg| <= 4 A scale, arg rounded by a few eps: |error| <= sqrt(32 eps A scale).
  return std::sqrt(32.0 * kEps * A * scale) + 16.0 * kEps * (V + A * t);
}

double rateLowerRoot(double D, double t, double V, double A) {
  const double At = A * t, m = std::min(V, At);
  if (D <= doubleIntegratorMaxDisplacement(-m, t, V, A)) return -m;
  if (D > doubleIntegratorMaxDisplacement(m, t, V, A)) return kInf;
  const double vb = 2.0 * V - At;  // triangular profiles for v <= vb, trapezoidal above
  double v;
  if (At <= V || (vb > -m && D <= doubleIntegratorMaxDisplacement(vb, t, V, A))) {
    v = At - std::sqrt(std::max(0.0, 2.0 * At * At - 4.0 * A * D));
  } else {
    v = V - std::sqrt(std::max(0.0, 2.0 * A * V * t - V * V - 2.0 * A * D));
  }
  return std::clamp(v, -m, m);
}

bool rateLowerSlope(double D, double t, double V, double A, double& v, double& slope) {
  const double At = A * t, m = std::min(V, At);
  const double dmax = doubleIntegratorMaxDisplacement(m, t, V, A);
  if (!(D < dmax * (1.0 - 1e-9))) return false;
  if (D <= doubleIntegratorMaxDisplacement(-m, t, V, A)) {
    v = -m;
    slope = 0.0;
    return true;
  }
  const double vb = 2.0 * V - At;
  const bool triangular = At <= V || (vb > -m && D <= doubleIntegratorMaxDisplacement(vb, t, V, A));
  const double arg = triangular ? 2.0 * At * At - 4.0 * A * D : 2.0 * A * V * t - V * V - 2.0 * A * D;
  if (!(arg > 1e-6 * (At * At + V * V))) return false;
  v = std::max((triangular ? At : V) - std::sqrt(arg), -m);
  slope = (triangular ? 2.0 * A : A) / std::sqrt(arg);
  return true;
}

}  // namespace lb

bool doubleIntegratorTerminalRates(double D_lo, double D_hi, double t, double max_rate, double max_accel, double& v_lo,
                                   double& v_hi) {
  using lb::kEps;
  const double V = max_rate, A = max_accel;
  t = std::max(0.0, t);
  const double At = A * t, m = std::min(V, At);
  const double mo = m * (1.0 + 4.0 * kEps);
  const double scale = std::abs(D_lo) + std::abs(D_hi) + V * t + At * t + V * V / A;
  const double xm = 16.0 * kEps * scale;  // rounding of x_max and of the branch tests
  const double dmax = doubleIntegratorMaxDisplacement(m, t, V, A);
  if (!(D_lo <= D_hi) || D_lo > dmax + xm || D_hi < -dmax - xm) return false;
  const double vm = lb::rateRootError(t, V, A, scale);
  const double r1 = std::min(m, lb::rateLowerRoot(D_lo - xm, t, V, A));
  const double r2 = std::min(m, lb::rateLowerRoot(-D_hi - xm, t, V, A));
  v_lo = std::max(-mo, r1 - vm);
  v_hi = std::min(mo, -r2 + vm);
  return v_lo <= v_hi;
}

}  // namespace symdock
