#include "planner/link_box.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace

LinkBox::LinkBox(const SymmetricModel& model, const VecX& q0, const Vec2& p_mid, const Vec2& half_segment, double tolerance,
                 const std::optional<double>& axis, double axis_tolerance)
    : model_(model), N_(model.N), q0_(q0), p_mid_(p_mid), s_(half_segment), tol_p_(tolerance) {
  has_axis_ = axis.has_value() && axis_tolerance < kPi;
  alpha_ = axis.value_or(0.0);
  atol_ = axis_tolerance;
  scale_ = std::abs(model.l_star);
  for (int i = 0; i < N_; ++i) scale_ += model.l(i) + std::abs(model.Ml(i));
  updateTarget();
  const std::size_t n = static_cast<std::size_t>(N_);
  for (auto* v : {&w_old_, &ylo_, &yhi_, &Jmx_, &Jmy_, &Jrx_, &Jry_, &smid_, &srad_, &cmid_, &crad_, &par_lo_, &par_hi_,
                  &scos_, &ssin_, &Jcx_, &Jcy_, &flo_, &fhi_, &jlo_, &jhi_, &jDlo_, &jDhi_, &fc_, &fr_, &fslo_, &fshi_,
                  &fclo_, &fchi_, &Dc_, &Dr_, &eca_, &esa_, &ecb_, &esb_}) {
    v->assign(n, 0.0);
  }
  dirs_.reserve(n + 3);
}

void LinkBox::updateTarget() {
  target_mag_ = std::abs(p_mid_.x()) + std::abs(p_mid_.y()) + std::abs(s_.x()) + std::abs(s_.y()) + tol_p_;
}

void LinkBox::rootBox() {
  double lo = 0.0, hi = 0.0;
  for (int i = N_ - 1; i >= 0; --i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    lo += model_.c(i) * jlo_[ii];
    hi += model_.c(i) * jhi_[ii];
    const double pad = 1e-12 * (1.0 + std::abs(lo) + std::abs(hi));
    par_lo_[ii] = lo - pad;
    par_hi_[ii] = hi + pad;
  }
}

bool LinkBox::loadAndTest(const double* lo, const double* hi) {
  std::copy(lo, lo + N_, flo_.begin());
  std::copy(hi, hi + N_, fhi_.begin());
  return testBox();
}
bool LinkBox::testBox() {
  for (int pass = 0; pass < position_passes_; ++pass) {
    for (std::size_t i = 0; i < flo_.size(); ++i) w_old_[i] = fhi_[i] - flo_[i];
    if (!phiContract()) return false;
    phiSetup();
    if (!phiPosition()) return false;
    double shrink = 0.0;
    for (std::size_t i = 0; i < flo_.size(); ++i) {
      if (w_old_[i] > 0.0) shrink = std::max(shrink, 1.0 - (fhi_[i] - flo_[i]) / w_old_[i]);
    }
    if (shrink < 0.2) break;
  }
  if (!phiContract()) return false;
  phiSetup();
  return true;
}
void LinkBox::storeBox(double* lo, double* hi) const {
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

bool LinkBox::phiContract() {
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
  if (has_axis_) {
    const double m = kPhiInflation * (1.0 + std::abs(flo_[0]) + std::abs(fhi_[0]) + std::abs(alpha_));
    double kmin, kmax;
    if (!axisSlabs(flo_[0] - m, fhi_[0] + m, alpha_, atol_, kmin, kmax)) return false;
    if (kmin == kmax) {  // one slab: contract phi_1 to it
      flo_[0] = std::max(flo_[0], alpha_ - atol_ + kTwoPi * kmin - m);
      fhi_[0] = std::min(fhi_[0], alpha_ + atol_ + kTwoPi * kmin + m);
      if (!(flo_[0] <= fhi_[0])) return false;
    }
  }
  return true;
}

void LinkBox::phiSetup() {
  const int N = N_;
  double sx = 0.0, sy = 0.0, X = model_.l_star, Y = 0.0;
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    fc_[ii] = flo_[ii] + 0.5 * (fhi_[ii] - flo_[ii]);
    fr_[ii] = 0.5 * (fhi_[ii] - flo_[ii]) * (1.0 + 1e-12) + kPhiInflation * (1.0 + std::abs(flo_[ii]) + std::abs(fhi_[ii]));
    scos_[ii] = std::cos(fc_[ii]);
    ssin_[ii] = std::sin(fc_[ii]);
    const double a = fc_[ii] - fr_[ii], b = fc_[ii] + fr_[ii];
    eca_[ii] = std::cos(a);
    esa_[ii] = std::sin(a);
    ecb_[ii] = std::cos(b);
    esb_[ii] = std::sin(b);
    trigRanges(a, b, eca_[ii], esa_[ii], ecb_[ii], esb_[ii], fclo_[ii], fchi_[ii], fslo_[ii], fshi_[ii]);
    const double lk = model_.l(i), Mk = model_.Ml(i), ck = model_.c(i);
    X += lk * scos_[ii];
    Y += Mk * ssin_[ii];
    sx += lk * ssin_[ii];
    sy += Mk * scos_[ii];
    Jcx_[ii] = -ck * sx;
    Jcy_[ii] = ck * sy;
    // Enclosure of J_v over the box (exact per-link intervals).
    smid_[ii] = 0.5 * (fslo_[ii] + fshi_[ii]);
    srad_[ii] = 0.5 * (fshi_[ii] - fslo_[ii]) + kTrigInflation;
    cmid_[ii] = 0.5 * (fclo_[ii] + fchi_[ii]);
    crad_[ii] = 0.5 * (fchi_[ii] - fclo_[ii]) + kTrigInflation;
  }
  spA_ = Vec2(X, Y);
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
    Jmx_[kk] = -ck * mx;
    Jrx_[kk] = ck * (rx + round);
    Jmy_[kk] = ck * my;
    Jry_[kk] = ck * (ry + round);
  }
  for (int j = 0; j < N; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const double nc = j + 1 < N ? fc_[jj + 1] : 0.0, nr = j + 1 < N ? fr_[jj + 1] : 0.0;
    const double cj = model_.c(j);
    Dc_[jj] = (fc_[jj] - nc) / cj - q0_(j);
    Dr_[jj] = (fr_[jj] + nr) / cj * (1.0 + 1e-12) + 8.0 * kEps * (std::abs(fc_[jj]) + std::abs(nc) + std::abs(q0_(j)) + 1.0) / cj;
  }
}

bool LinkBox::phiPosition() {
  const int N = N_;
  double sum_r = 0.0;
  for (int i = 0; i < N; ++i) sum_r += fr_[static_cast<std::size_t>(i)];
  const double margin = kMarginFactor * (scale_ * (1.0 + sum_r) + target_mag_);
  if (!intervalEndAMeets(model_, fclo_, fchi_, fslo_, fshi_, p_mid_, s_, tol_p_ + margin)) return false;
  // Exact support function (per link) along Frank-Wolfe directions towards the target: the
  // maximum of ax cos phi + ay sin phi over [a, b] is |(ax, ay)| when its direction lies in the
  // arc (a conservative cross-product test), else the larger end value.
  {
    Vec2 wpt = spA_;
    Vec2 dir = p_mid_ - spA_;
    for (int it = 0; it < phi_fw_rounds_; ++it) {
      const double nd = dir.norm();
      if (!(nd > 1e-12 * scale_)) break;
      const double ux = dir.x() / nd, uy = dir.y() / nd;
      double bound = ux * model_.l_star, sx = model_.l_star, sy = 0.0;
      for (int i = 0; i < N; ++i) {
        const std::size_t ii = static_cast<std::size_t>(i);
        const double ax = ux * model_.l(i), ay = uy * model_.Ml(i);
        const double A = norm2(ax, ay);
        const double W = 2.0 * fr_[ii];
        bool inside = true;
        if (A > 0.0 && W < kTwoPi) {
          const double dx = ax / A, dy = ay / A, tol = 1e-12;
          const double c1 = eca_[ii] * dy - esa_[ii] * dx;  // cross(e(a), d)
          const double c2 = dx * esb_[ii] - dy * ecb_[ii];  // cross(d, e(b))
          inside = W < kPi ? (c1 >= -tol && c2 >= -tol) : !(c1 < -tol && c2 < -tol);
        }
        const double va = ax * eca_[ii] + ay * esa_[ii], vb = ax * ecb_[ii] + ay * esb_[ii];
        bound += (inside ? A : std::max(va, vb)) + A * 1e-13;
        if (inside && A > 0.0) {
          sx += model_.l(i) * (ax / A);
          sy += model_.Ml(i) * (ay / A);
        } else if (va >= vb) {
          sx += model_.l(i) * eca_[ii];
          sy += model_.Ml(i) * esa_[ii];
        } else {
          sx += model_.l(i) * ecb_[ii];
          sy += model_.Ml(i) * esb_[ii];
        }
      }
      const double tmin = ux * p_mid_.x() + uy * p_mid_.y() - std::abs(ux * s_.x() + uy * s_.y()) -
                          tol_p_ * (std::abs(ux) + std::abs(uy)) - margin;
      if (bound < tmin) return false;
      const Vec2 sp(sx, sy);
      if (it == 0) {
        wpt = sp;
      } else {
        const Vec2 dsw = sp - wpt;
        const double den = dsw.squaredNorm();
        if (den > 0.0) wpt += std::clamp((p_mid_ - wpt).dot(dsw) / den, 0.0, 1.0) * dsw;
      }
      dir = p_mid_ - wpt;
    }
  }
  // Centred linear form: endA(c) + sum_i Gi dphi_i + e, Gi = (-l_i sin c_i, Ml_i cos c_i).
  double ex = 0.0, ey = 0.0;
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double h2 = 0.5 * fr_[ii] * fr_[ii];
    // Taylor remainder, or |cos phi - cos c| + |sin c| r (both values in the interval)
    ex += model_.l(i) * std::min(h2 * std::max(std::abs(fclo_[ii]), std::abs(fchi_[ii])), (fchi_[ii] - fclo_[ii]) + fr_[ii]);
    ey += std::abs(model_.Ml(i)) * std::min(h2 * std::max(std::abs(fslo_[ii]), std::abs(fshi_[ii])), (fshi_[ii] - fslo_[ii]) + fr_[ii]);
  }
  const Vec2 e0 = spA_ - p_mid_;
  dirs_.clear();
  dirs_.push_back({1.0, 0.0, 0.0});
  dirs_.push_back({0.0, 1.0, 0.0});
  const double sn = s_.norm();
  if (sn > 0.0) dirs_.push_back({-s_.y() / sn, s_.x() / sn, 0.0});
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double gx = -model_.l(i) * ssin_[ii], gy = model_.Ml(i) * scos_[ii];
    const double nrm = norm2(gx, gy);
    if (nrm > 1e-12 * scale_) dirs_.push_back({-gy / nrm, gx / nrm, 0.0});
  }
  for (int i = 0; i < N; ++i) {
    ylo_[static_cast<std::size_t>(i)] = -fr_[static_cast<std::size_t>(i)];
    yhi_[static_cast<std::size_t>(i)] = fr_[static_cast<std::size_t>(i)];
  }
  for (const auto& u : dirs_) {
    const double ue = u[0] * e0.x() + u[1] * e0.y();
    const double h = std::abs(u[0]) * (ex + tol_p_ + margin) + std::abs(u[1]) * (ey + tol_p_ + margin) +
                     std::abs(u[0] * s_.x() + u[1] * s_.y());
    const double Tlo = -ue - h, Thi = -ue + h;
    double Slo = 0.0, Shi = 0.0;
    for (int i = 0; i < N; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double a = -u[0] * model_.l(i) * ssin_[ii] + u[1] * model_.Ml(i) * scos_[ii];
      Slo += std::min(a * ylo_[ii], a * yhi_[ii]);
      Shi += std::max(a * ylo_[ii], a * yhi_[ii]);
    }
    if (Slo > Thi || Shi < Tlo) return false;
    for (int i = 0; i < N; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double a = -u[0] * model_.l(i) * ssin_[ii] + u[1] * model_.Ml(i) * scos_[ii];
      if (!(std::abs(a) > 1e-12 * scale_)) continue;
      if (!contractTerm(a, Slo, Shi, Tlo, Thi, margin, ylo_[ii], yhi_[ii])) return false;
    }
  }
  for (int i = 0; i < N; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const double ulp = 4.0 * kEps * (std::abs(fc_[ii]) + fr_[ii]);
    flo_[ii] = std::max(flo_[ii], fc_[ii] + ylo_[ii] - ulp);
    fhi_[ii] = std::min(fhi_[ii], fc_[ii] + yhi_[ii] + ulp);
    if (!(flo_[ii] <= fhi_[ii])) return false;
  }
  return true;
}

}  // namespace symdock::lb
