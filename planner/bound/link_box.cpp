#include "planner/bound/link_box.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace symdock::lb {

namespace {

/// Natural interval extension of Eq. 2 (X in l* + sum l_i [cos phi_i], Y in sum M_i l_i [sin phi_i])
/// from per-link cos/sin intervals: false when that box misses the target box p_mid +- (|s| + pad)
/// in either coordinate (no goal posture), true otherwise.
bool intervalEndAMeets(const SymmetricModel& model, const std::vector<double>& clo, const std::vector<double>& chi,
                       const std::vector<double>& slo, const std::vector<double>& shi, const Vec2& p_mid, const Vec2& s,
                       double pad) {
  double xlo = model.l_star, xhi = model.l_star, ylo = 0.0, yhi = 0.0;
  for (int k = 0; k < model.N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double lk = model.l(k), Mk = model.Ml(k);
    xlo += lk * clo[kk];
    xhi += lk * chi[kk];
    ylo += Mk >= 0.0 ? Mk * slo[kk] : Mk * shi[kk];
    yhi += Mk >= 0.0 ? Mk * shi[kk] : Mk * slo[kk];
  }
  const double hx = std::abs(s.x()) + pad, hy = std::abs(s.y()) + pad;
  return !(xlo > p_mid.x() + hx || xhi < p_mid.x() - hx || ylo > p_mid.y() + hy || yhi < p_mid.y() - hy);
}

/// The terms of one direction of the centred linear form (LinkBox::position()): a_i = -u0 l_i
/// sin c_i + u1 M_i l_i cos c_i and [min, max](a_i ylo_i, a_i yhi_i). Element-wise (vectorised).
void directionTerms(int N, double mu0, double u1, const double* __restrict l, const double* __restrict Ml,
                    const double* __restrict sc, const double* __restrict cc, const double* __restrict yl,
                    const double* __restrict yh, double* __restrict ta, double* __restrict tl, double* __restrict th) {
  for (int i = 0; i < N; ++i) {
    const double a = mu0 * l[i] * sc[i] + u1 * Ml[i] * cc[i];
    const double p = a * yl[i], q = a * yh[i];
    ta[i] = a;
    tl[i] = std::min(p, q);
    th[i] = std::max(p, q);
  }
}

}  // namespace

GoalTarget::GoalTarget(const Vec2& mid, const Vec2& half, double tolerance, const std::optional<double>& axis,
                       double axis_tolerance)
    : mid_(mid), half_(half), tolerance_(tolerance), has_axis_(axis.has_value() && axis_tolerance < kPi),
      axis_(axis.value_or(0.0)), axis_tolerance_(axis_tolerance) {
  setSegment(mid, half);
}

void GoalTarget::setSegment(const Vec2& mid, const Vec2& half) {
  mid_ = mid;
  half_ = half;
  magnitude_ = std::abs(mid_.x()) + std::abs(mid_.y()) + std::abs(half_.x()) + std::abs(half_.y()) + tolerance_;
}

Vec2 GoalTarget::residual(const Vec2& p) const {
  Vec2 q = mid_;
  const double ss = half_.squaredNorm();
  if (ss > 0.0) q += std::clamp((p - mid_).dot(half_) / ss, -1.0, 1.0) * half_;
  return p - q;
}

double GoalTarget::positionError(const Vec2& p) const {
  const Vec2 r = residual(p);
  return std::max(0.0, std::max(std::abs(r.x()), std::abs(r.y())) - tolerance_);
}

LinkBox::LinkBox(const SymmetricModel& model, const VecX& q0, const GoalTarget& target)
    : model_(model), N_(model.N), q0_(q0), target_(target) {
  scale_ = std::abs(model.l_star);
  for (int i = 0; i < N_; ++i) scale_ += model.l(i) + std::abs(model.Ml(i));
  const std::size_t n = static_cast<std::size_t>(N_);
  BoxCentre& c = centre_;
  for (auto* v : {&w_old_, &ylo_, &yhi_, &c.Jmid_x, &c.Jmid_y, &c.Jrad_x, &c.Jrad_y, &smid_, &srad_, &cmid_, &crad_,
                  &c.cos_c, &c.sin_c, &c.Jx, &c.Jy, &flo_, &fhi_, &jlo_, &jhi_, &c.phi, &c.radius, &sin_lo_, &sin_hi_,
                  &cos_lo_, &cos_hi_, &c.D_mid, &c.D_rad, &cos_a_, &sin_a_, &cos_b_, &sin_b_}) {
    v->assign(n, 0.0);
  }
  term_a_.assign(n, 0.0);
  term_lo_.assign(n, 0.0);
  term_hi_.assign(n, 0.0);
  trig_key_c_.assign(n, 0);
  trig_key_r_.assign(n, 0);
  trig_valid_.assign(n, 0);
  dirs_.reserve(n + 3);
}

void LinkBox::setJointBounds(int j, double lo, double hi) {
  jlo_[static_cast<std::size_t>(j)] = lo;
  jhi_[static_cast<std::size_t>(j)] = hi;
}

void LinkBox::setPositionTests(int support_directions, int passes) {
  support_directions_ = support_directions;
  passes_ = passes;
}

void LinkBox::rootBox(double* root_lo, double* root_hi) const {
  double lo = 0.0, hi = 0.0;
  for (int i = N_ - 1; i >= 0; --i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    lo += model_.c(i) * jlo_[ii];
    hi += model_.c(i) * jhi_[ii];
    const double pad = 1e-12 * (1.0 + std::abs(lo) + std::abs(hi));
    root_lo[ii] = lo - pad;
    root_hi[ii] = hi + pad;
  }
}

void LinkBox::load(const double* lo, const double* hi) {
  std::copy(lo, lo + N_, flo_.begin());
  std::copy(hi, hi + N_, fhi_.begin());
}
bool LinkBox::test() {
  for (int pass = 0; pass < passes_; ++pass) {
    for (std::size_t i = 0; i < flo_.size(); ++i) w_old_[i] = fhi_[i] - flo_[i];
    if (!contract()) return false;
    setUp();
    if (!position()) return false;
    double shrink = 0.0;
    for (std::size_t i = 0; i < flo_.size(); ++i) {
      if (w_old_[i] > 0.0) shrink = std::max(shrink, 1.0 - (fhi_[i] - flo_[i]) / w_old_[i]);
    }
    if (shrink < 0.2) break;
  }
  if (!contract()) return false;
  setUp();
  return true;
}
void LinkBox::store(double* lo, double* hi) const {
  std::copy(flo_.begin(), flo_.end(), lo);
  std::copy(fhi_.begin(), fhi_.end(), hi);
}
int LinkBox::widestLink() const {
  int split = -1;
  double best = 0.0;
  for (int i = 0; i < N_; ++i) {
    const double width = fhi_[static_cast<std::size_t>(i)] - flo_[static_cast<std::size_t>(i)];
    if (width > best) {
      best = width;
      split = i;
    }
  }
  return split;
}
bool LinkBox::tinyBox(int N, const double* lo, const double* hi) {
  for (int k = 0; k < N; ++k) {
    if (hi[k] - lo[k] > 1e-11 * (1.0 + std::abs(lo[k]))) return false;
  }
  return true;
}
void LinkBox::centrePosture(const double* lo, const double* hi, VecX& q) const {
  for (int j = 0; j < N_; ++j) {
    const double b = j + 1 < N_ ? 0.5 * (lo[j + 1] + hi[j + 1]) : 0.0;
    q(j) = (0.5 * (lo[j] + hi[j]) - b) / model_.c(j);
  }
}

bool LinkBox::contract() {
  const int N = N_;
  for (int pass = 0; pass < 2; ++pass) {
    double nlo = 0.0, nhi = 0.0;  // phi_{N+1} = 0
    for (int i = N - 1; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double ci = model_.c(i);
      const double lo = nlo + ci * jlo_[ii], hi = nhi + ci * jhi_[ii];
      const double pad = 4.0 * kEps * (std::abs(nlo) + std::abs(nhi) + ci * (std::abs(jlo_[ii]) + std::abs(jhi_[ii])));
      flo_[ii] = std::max(flo_[ii], lo - pad);
      fhi_[ii] = std::min(fhi_[ii], hi + pad);
      if (!(flo_[ii] <= fhi_[ii])) return false;
      nlo = flo_[ii];
      nhi = fhi_[ii];
    }
    for (int i = 0; i + 1 < N; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double ci = model_.c(i);
      const double lo = flo_[ii] - ci * jhi_[ii], hi = fhi_[ii] - ci * jlo_[ii];
      const double pad = 4.0 * kEps * (std::abs(flo_[ii]) + std::abs(fhi_[ii]) + ci * (std::abs(jlo_[ii]) + std::abs(jhi_[ii])));
      flo_[ii + 1] = std::max(flo_[ii + 1], lo - pad);
      fhi_[ii + 1] = std::min(fhi_[ii + 1], hi + pad);
      if (!(flo_[ii + 1] <= fhi_[ii + 1])) return false;
    }
  }
  if (target_.hasAxis()) {
    const double m = kPhiInflation * (1.0 + std::abs(flo_[0]) + std::abs(fhi_[0]) + std::abs(target_.axis()));
    double kmin, kmax;
    if (!axisSlabs(flo_[0] - m, fhi_[0] + m, target_.axis(), target_.axisTolerance(), kmin, kmax)) return false;
    if (kmin == kmax) {  // one slab: contract phi_1 to it
      flo_[0] = std::max(flo_[0], target_.axis() - target_.axisTolerance() + kTwoPi * kmin - m);
      fhi_[0] = std::min(fhi_[0], target_.axis() + target_.axisTolerance() + kTwoPi * kmin + m);
      if (!(flo_[0] <= fhi_[0])) return false;
    }
  }
  return true;
}

void LinkBox::setUp() {
  const int N = N_;
  double sx = 0.0, sy = 0.0, X = model_.l_star, Y = 0.0;
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    centre_.phi[ii] = flo_[ii] + 0.5 * (fhi_[ii] - flo_[ii]);
    centre_.radius[ii] =
        0.5 * (fhi_[ii] - flo_[ii]) * (1.0 + 1e-12) + kPhiInflation * (1.0 + std::abs(flo_[ii]) + std::abs(fhi_[ii]));
    // The trigonometry is a function of (centre, radius): kept per link while both are bitwise
    // the same (the links a split or a contraction did not touch).
    const std::uint64_t key_c = std::bit_cast<std::uint64_t>(centre_.phi[ii]);
    const std::uint64_t key_r = std::bit_cast<std::uint64_t>(centre_.radius[ii]);
    if (!trig_valid_[ii] || key_c != trig_key_c_[ii] || key_r != trig_key_r_[ii]) {
      centre_.cos_c[ii] = std::cos(centre_.phi[ii]);
      centre_.sin_c[ii] = std::sin(centre_.phi[ii]);
      const double a = centre_.phi[ii] - centre_.radius[ii], b = centre_.phi[ii] + centre_.radius[ii];
      cos_a_[ii] = std::cos(a);
      sin_a_[ii] = std::sin(a);
      cos_b_[ii] = std::cos(b);
      sin_b_[ii] = std::sin(b);
      trigRanges(a, b, cos_a_[ii], sin_a_[ii], cos_b_[ii], sin_b_[ii], cos_lo_[ii], cos_hi_[ii], sin_lo_[ii], sin_hi_[ii]);
      trig_key_c_[ii] = key_c;
      trig_key_r_[ii] = key_r;
      trig_valid_[ii] = 1;
    }
    const double lk = model_.l(i), Mk = model_.Ml(i), ck = model_.c(i);
    X += lk * centre_.cos_c[ii];
    Y += Mk * centre_.sin_c[ii];
    sx += lk * centre_.sin_c[ii];
    sy += Mk * centre_.cos_c[ii];
    centre_.Jx[ii] = -ck * sx;
    centre_.Jy[ii] = ck * sy;
    // Enclosure of J_v over the box (exact per-link intervals).
    smid_[ii] = 0.5 * (sin_lo_[ii] + sin_hi_[ii]);
    srad_[ii] = 0.5 * (sin_hi_[ii] - sin_lo_[ii]) + kTrigInflation;
    cmid_[ii] = 0.5 * (cos_lo_[ii] + cos_hi_[ii]);
    crad_[ii] = 0.5 * (cos_hi_[ii] - cos_lo_[ii]) + kTrigInflation;
  }
  centre_.endA = Vec2(X, Y);
  double mx = 0.0, my = 0.0, rx = 0.0, ry = 0.0;
  double acc = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double lk = model_.l(k), Mk = model_.Ml(k), ck = model_.c(k);
    mx += lk * smid_[kk];
    rx += lk * srad_[kk];
    my += Mk * cmid_[kk];
    ry += std::abs(Mk) * crad_[kk];
    acc += lk + std::abs(Mk);
    const double round = 8.0 * (k + 2) * kEps * acc;
    centre_.Jmid_x[kk] = -ck * mx;
    centre_.Jrad_x[kk] = ck * (rx + round);
    centre_.Jmid_y[kk] = ck * my;
    centre_.Jrad_y[kk] = ck * (ry + round);
  }
  for (int j = 0; j < N; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const double nc = j + 1 < N ? centre_.phi[jj + 1] : 0.0, nr = j + 1 < N ? centre_.radius[jj + 1] : 0.0;
    const double cj = model_.c(j);
    centre_.D_mid[jj] = (centre_.phi[jj] - nc) / cj - q0_(j);
    centre_.D_rad[jj] = (centre_.radius[jj] + nr) / cj * (1.0 + 1e-12) +
                        8.0 * kEps * (std::abs(centre_.phi[jj]) + std::abs(nc) + std::abs(q0_(j)) + 1.0) / cj;
  }
}

bool LinkBox::position() {
  const int N = N_;
  double sum_r = 0.0;
  for (int i = 0; i < N; ++i) sum_r += centre_.radius[static_cast<std::size_t>(i)];
  const double margin = kMarginFactor * (scale_ * (1.0 + sum_r) + target_.magnitude());
  if (!intervalEndAMeets(model_, cos_lo_, cos_hi_, sin_lo_, sin_hi_, target_.mid(), target_.half(),
                         target_.tolerance() + margin)) {
    return false;
  }
  // Exact support function (per link) along Frank-Wolfe directions towards the target: the
  // maximum of ax cos phi + ay sin phi over [a, b] is |(ax, ay)| when its direction lies in the
  // arc (a conservative cross-product test), else the larger end value.
  {
    Vec2 wpt = centre_.endA;
    Vec2 dir = target_.mid() - centre_.endA;
    for (int it = 0; it < support_directions_; ++it) {
      const double nd = dir.norm();
      if (!(nd > 1e-12 * scale_)) break;
      const double ux = dir.x() / nd, uy = dir.y() / nd;
      double bound = ux * model_.l_star, sx = model_.l_star, sy = 0.0;
      for (int i = 0; i < N; ++i) {
        const std::size_t ii = static_cast<std::size_t>(i);
        const double ax = ux * model_.l(i), ay = uy * model_.Ml(i);
        const double A = norm2(ax, ay);
        const double W = 2.0 * centre_.radius[ii];
        bool inside = true;
        if (A > 0.0 && W < kTwoPi) {
          const double dx = ax / A, dy = ay / A, tol = 1e-12;
          const double c1 = cos_a_[ii] * dy - sin_a_[ii] * dx;  // cross(e(a), d)
          const double c2 = dx * sin_b_[ii] - dy * cos_b_[ii];  // cross(d, e(b))
          inside = W < kPi ? (c1 >= -tol && c2 >= -tol) : !(c1 < -tol && c2 < -tol);
        }
        const double va = ax * cos_a_[ii] + ay * sin_a_[ii], vb = ax * cos_b_[ii] + ay * sin_b_[ii];
        bound += (inside ? A : std::max(va, vb)) + A * 1e-13;
        if (inside && A > 0.0) {
          sx += model_.l(i) * (ax / A);
          sy += model_.Ml(i) * (ay / A);
        } else if (va >= vb) {
          sx += model_.l(i) * cos_a_[ii];
          sy += model_.Ml(i) * sin_a_[ii];
        } else {
          sx += model_.l(i) * cos_b_[ii];
          sy += model_.Ml(i) * sin_b_[ii];
        }
      }
      const double tmin = ux * target_.mid().x() + uy * target_.mid().y() -
                          std::abs(ux * target_.half().x() + uy * target_.half().y()) -
                          target_.tolerance() * (std::abs(ux) + std::abs(uy)) - margin;
      if (bound < tmin) return false;
      const Vec2 sp(sx, sy);
      if (it == 0) {
        wpt = sp;
      } else {
        const Vec2 dsw = sp - wpt;
        const double den = dsw.squaredNorm();
        if (den > 0.0) wpt += std::clamp((target_.mid() - wpt).dot(dsw) / den, 0.0, 1.0) * dsw;
      }
      dir = target_.mid() - wpt;
    }
  }
  // Centred linear form: endA(c) + sum_i Gi dphi_i + e, Gi = (-l_i sin c_i, Ml_i cos c_i).
  double ex = 0.0, ey = 0.0;
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double h2 = 0.5 * centre_.radius[ii] * centre_.radius[ii];
    // Taylor remainder, or |cos phi - cos c| + |sin c| r (both values in the interval)
    ex += model_.l(i) * std::min(h2 * std::max(std::abs(cos_lo_[ii]), std::abs(cos_hi_[ii])),
                                 (cos_hi_[ii] - cos_lo_[ii]) + centre_.radius[ii]);
    ey += std::abs(model_.Ml(i)) * std::min(h2 * std::max(std::abs(sin_lo_[ii]), std::abs(sin_hi_[ii])),
                                            (sin_hi_[ii] - sin_lo_[ii]) + centre_.radius[ii]);
  }
  const Vec2 e0 = centre_.endA - target_.mid();
  dirs_.clear();
  dirs_.push_back({1.0, 0.0, 0.0});
  dirs_.push_back({0.0, 1.0, 0.0});
  const double sn = target_.half().norm();
  if (sn > 0.0) dirs_.push_back({-target_.half().y() / sn, target_.half().x() / sn, 0.0});
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double gx = -model_.l(i) * centre_.sin_c[ii], gy = model_.Ml(i) * centre_.cos_c[ii];
    const double nrm = norm2(gx, gy);
    if (nrm > 1e-12 * scale_) dirs_.push_back({-gy / nrm, gx / nrm, 0.0});
  }
  for (int i = 0; i < N; ++i) {
    ylo_[static_cast<std::size_t>(i)] = -centre_.radius[static_cast<std::size_t>(i)];
    yhi_[static_cast<std::size_t>(i)] = centre_.radius[static_cast<std::size_t>(i)];
  }
  // Per direction: the terms a_i y_i, y_i in [ylo_i, yhi_i], and their sums; then each term is
  // contracted against the others (once per direction, after the sums: its own range is still the
  // one summed, and no term's contraction reads another's range, so the terms are independent).
  // A term can only move an end of y_i when its width t2 - t1 reaches the slack of the sum,
  // min(Shi - Tlo, Thi - Slo) + margin: with z_lo = Tlo - (Shi - t2) - margin, the lower end stays
  // when z_lo <= min(a ylo, a yhi), i.e. t2 - t1 <= Shi - Tlo + margin, and the upper one likewise
  // (contractTermFrom). Those within `round` of it (32 eps x the magnitudes, far beyond the few
  // roundings of z, the products and the slack, and 1e-290 for products near the underflow) go to
  // contractTermFrom(); every other term would leave [ylo, yhi] as it is. The loops run over plain
  // arrays.
  const double* l = model_.l.data();
  const double* Ml = model_.Ml.data();
  const double* sc = centre_.sin_c.data();
  const double* cc = centre_.cos_c.data();
  double* ta = term_a_.data();
  double* tl = term_lo_.data();
  double* th = term_hi_.data();
  double* yl = ylo_.data();
  double* yh = yhi_.data();
  const double small = 1e-12 * scale_;
  // |a_i y_i| <= (l_i + |M_i l_i|) r_i (unit directions, |y_i| <= r_i: the ranges only narrow).
  double rmax = 0.0;
  for (int i = 0; i < N; ++i) rmax = std::max(rmax, centre_.radius[static_cast<std::size_t>(i)]);
  const double term_bound = 1.01 * scale_ * rmax;
  for (const auto& u : dirs_) {
    const double ue = u[0] * e0.x() + u[1] * e0.y();
    const double h = std::abs(u[0]) * (ex + target_.tolerance() + margin) + std::abs(u[1]) * (ey + target_.tolerance() + margin) +
                     std::abs(u[0] * target_.half().x() + u[1] * target_.half().y());
    const double Tlo = -ue - h, Thi = -ue + h;
    directionTerms(N, -u[0], u[1], l, Ml, sc, cc, yl, yh, ta, tl, th);
    double Slo = 0.0, Shi = 0.0;
    for (int i = 0; i < N; ++i) {
      Slo += tl[i];
      Shi += th[i];
    }
    if (Slo > Thi || Shi < Tlo) return false;
    const double slack = std::min(Shi - Tlo, Thi - Slo) + margin;
    const double round =
        32.0 * kEps * (std::abs(Tlo) + std::abs(Thi) + std::abs(Slo) + std::abs(Shi) + margin + 2.0 * term_bound) + 1e-290;
    const double reach = slack - round;  // a term at least this wide may move an end
    for (int i = 0; i < N; ++i) {
      if (!(th[i] - tl[i] < reach) && std::abs(ta[i]) > small &&
          !contractTermFrom(ta[i], tl[i], th[i], Slo, Shi, Tlo, Thi, margin, yl[i], yh[i])) {
        return false;
      }
    }
  }
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double ulp = 4.0 * kEps * (std::abs(centre_.phi[ii]) + centre_.radius[ii]);
    flo_[ii] = std::max(flo_[ii], centre_.phi[ii] + ylo_[ii] - ulp);
    fhi_[ii] = std::min(fhi_[ii], centre_.phi[ii] + yhi_[ii] + ulp);
    if (!(flo_[ii] <= fhi_[ii])) return false;
  }
  return true;
}

}  // namespace symdock::lb
