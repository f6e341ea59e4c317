#include "planner/bound/interval.hpp"

#include <algorithm>

namespace symdock::lb {

namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

// Is an extremum x0 + 2 pi k inside [a, b]?
inline bool hits(double a, double b, double x0) { return x0 + std::ceil((a - x0) / kTwoPi) * kTwoPi <= b; }

inline void widen(double& lo, double& hi) {
  lo = std::max(-1.0, lo - kTrigInflation);
  hi = std::min(1.0, hi + kTrigInflation);
}

}  // namespace

void cosRange(double a, double b, double& lo, double& hi) {
  if (!(b - a < kTwoPi)) {
    lo = -1.0;
    hi = 1.0;
    return;
  }
  const double ca = std::cos(a), cb = std::cos(b);
  lo = std::min(ca, cb);
  hi = std::max(ca, cb);
  if (hits(a, b, 0.0)) hi = 1.0;
  if (hits(a, b, kPi)) lo = -1.0;
  widen(lo, hi);
}

void sinRange(double a, double b, double& lo, double& hi) {
  if (!(b - a < kTwoPi)) {
    lo = -1.0;
    hi = 1.0;
    return;
  }
  const double sa = std::sin(a), sb = std::sin(b);
  lo = std::min(sa, sb);
  hi = std::max(sa, sb);
  if (hits(a, b, kHalfPi)) hi = 1.0;
  if (hits(a, b, -kHalfPi)) lo = -1.0;
  widen(lo, hi);
}

void trigRanges(double a, double b, double ca, double sa, double cb, double sb, double& clo, double& chi, double& slo,
                double& shi) {
  if (!(b - a < kTwoPi)) {
    clo = slo = -1.0;
    chi = shi = 1.0;
    return;
  }
  clo = std::min(ca, cb);
  chi = std::max(ca, cb);
  slo = std::min(sa, sb);
  shi = std::max(sa, sb);
  if (hits(a, b, 0.0)) chi = 1.0;
  if (hits(a, b, kPi)) clo = -1.0;
  if (hits(a, b, kHalfPi)) shi = 1.0;
  if (hits(a, b, -kHalfPi)) slo = -1.0;
  widen(clo, chi);
  widen(slo, shi);
}

bool contractTerm(double a, double Slo, double Shi, double Tlo, double Thi, double margin, double& ylo, double& yhi) {
  const double t1 = std::min(a * ylo, a * yhi), t2 = std::max(a * ylo, a * yhi);
  return contractTermFrom(a, t1, t2, Slo, Shi, Tlo, Thi, margin, ylo, yhi);
}

bool axisSlabs(double lo, double hi, double alpha, double tol, double& kmin, double& kmax) {
  kmin = std::ceil((lo - alpha - tol) / kTwoPi);
  kmax = std::floor((hi - alpha + tol) / kTwoPi);
  return kmin <= kmax;
}

}  // namespace symdock::lb
