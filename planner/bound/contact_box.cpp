#include "planner/bound/contact_box.hpp"

#include "kinematics/chain.hpp"
#include "planner/bound/reachable_set.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace symdock::lb {

namespace {

/// Pseudo-angle of (x, y) in [0, 4), monotone in the polar angle (no trigonometry).
inline double pseudoAngle(double x, double y) {
  const double r = std::abs(x) + std::abs(y);
  if (!(r > 0.0)) return 0.0;
  if (y >= 0.0) return x >= 0.0 ? y / r : 1.0 - x / r;
  return x < 0.0 ? 2.0 - y / r : 3.0 + x / r;
}

}  // namespace

/// max over unit w of F(w) = w . y0 - sum_k |w . g_k| (2-D), i.e. the signed distance from the
/// origin to the zonotope y0 + sum_k [-1, 1] g_k (positive outside), and the maximiser w. Exact
/// up to rounding. The breakpoints w . g_k = 0 (w = +-perp(g_k)) cut the circle into arcs on which
/// every sign s_k = sign(w . g_k) is constant, so F(w) = w . y_arc with y_arc = y0 - sum_k s_k g_k:
/// its maximum over the arc is |y_arc| when y_arc's direction lies in the arc, else at an end (a
/// breakpoint, where both neighbouring arcs give F exactly). Walking the sorted breakpoints
/// counter-clockwise changes one sign per breakpoint, so y_arc is updated in O(1): O(G log G) in
/// all (the sort), not O(G^2) as with every candidate re-evaluated.
/// w . g_k turns positive when w passes -perp(g_k) and negative when it passes +perp(g_k)
/// (perp = rotation by +90 degrees). dirs is scratch (no trigonometry).
double zonotopeSeparation(const Vec2& y0, const Vec2* g, int G, Vec2& w_best, std::vector<BreakDir>& dirs) {
  double best = -kInf;
  {
    const double n0 = y0.norm();
    const double wx = n0 > 0.0 ? y0.x() / n0 : 1.0, wy = n0 > 0.0 ? y0.y() / n0 : 0.0;
    double f = wx * y0.x() + wy * y0.y();
    for (int k = 0; k < G; ++k) f -= std::abs(wx * g[k].x() + wy * g[k].y());
    best = f;
    w_best = Vec2(wx, wy);
  }
  dirs.clear();
  for (int k = 0; k < G; ++k) {
    const double nk = g[k].norm();
    if (!(nk > 0.0)) continue;
    const double dx = -g[k].y() / nk, dy = g[k].x() / nk;  // perp(g_k) / |g_k|
    dirs.push_back({pseudoAngle(dx, dy), dx, dy, k, -1});    // passing +perp: w . g_k turns negative
    dirs.push_back({pseudoAngle(-dx, -dy), -dx, -dy, k, 1}); // passing -perp: turns positive
  }
  const std::size_t na = dirs.size();
  if (na == 0) return best;
  std::sort(dirs.begin(), dirs.end(), [](const BreakDir& a, const BreakDir& b) { return a.key < b.key; });
  // The arc that wraps around to dirs[0] contains w = (1, -0) (pseudo-angle 4^-): there
  // sign(w . g_k) = sign(g_x), or sign(-g_y) when g_x = 0, exactly (the sign of perp(g_k)'s y is
  // that of g_x, so this agrees with the sorted breakpoints).
  Vec2 yv = y0;
  for (int k = 0; k < G; ++k) {
    if (!(g[k].squaredNorm() > 0.0)) continue;
    const bool pos = g[k].x() > 0.0 || (g[k].x() == 0.0 && g[k].y() < 0.0);
    yv -= pos ? g[k] : -g[k];
  }
  for (std::size_t i = 0; i < na; ++i) {
    const BreakDir& a = dirs[i];
    // At the breakpoint a: F(a) = a . y of either neighbouring arc.
    const double fa = a.x * yv.x() + a.y * yv.y();
    if (fa > best) {
      best = fa;
      w_best = Vec2(a.x, a.y);
    }
    yv -= (a.after > 0 ? 2.0 : -2.0) * g[a.k];  // s_k: -after -> after
    // The arc from a to b (counter-clockwise): its vertex direction, if inside.
    const BreakDir& b = dirs[i + 1 < na ? i + 1 : 0];
    const double nv = yv.norm();
    if (!(nv > best)) continue;
    const double wx = yv.x() / nv, wy = yv.y() / nv;
    // Arcs span at most pi (the breakpoints come in antipodal pairs): pi only when every generator
    // is parallel, 0 between repeated breakpoints (parallel generators; nothing inside).
    const double ca = a.x * wy - a.y * wx, cb = wx * b.y - wy * b.x;  // cross(a, w), cross(w, b)
    const double cab = a.x * b.y - a.y * b.x, dab = a.x * b.x + a.y * b.y;
    const bool inside = cab > 0.0 ? (ca >= 0.0 && cb >= 0.0) : (dab < 0.0 && ca >= 0.0);
    if (inside) {
      best = nv;
      w_best = Vec2(wx, wy);
    }
  }
  return best;
}

ContactBox::ContactBox(const SymmetricModel& model, const VecX& q0, const GoalSet& goal, const Vec2& mid, const Vec2& half,
                       const ContactSetup& setup, double relative_gap)
    : box_(model, q0, GoalTarget(mid, half, goal.position_tolerance, goal.axis, goal.axis_tolerance)),
      cs_(setup),
      goal_position_(goal.position),
      goal_lo_(goal.lower),
      goal_hi_(goal.upper),
      data_(model),
      relative_gap_(relative_gap) {
  const std::size_t n = static_cast<std::size_t>(model.N);
  for (auto* v : {&Dlo_, &Dhi_, &vlo_, &vhi_, &pvlo_, &pvhi_, &sP_, &sa_, &su_, &ss_, &sg_, &sb_, &sbeta_, &sE1_, &sE2_}) {
    v->assign(n, 0.0);
  }
  gens_.assign(n + 2, Vec2::Zero());
  ang_.reserve(2 * n + 8);
}

bool ContactBox::certificate(const Vec2& w) const {
  const int N = box_.dimension();
  const BoxCentre& bc = box_.centre();
  const double ax = std::abs(w.x()), ay = std::abs(w.y());
  double L = 0.0, mag = 0.0;
  for (int k = 0; k < N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double a = w.x() * bc.Jmid_x[kk] + w.y() * bc.Jmid_y[kk];
    const double b = ax * bc.Jrad_x[kk] + ay * bc.Jrad_y[kk] +
                     4.0 * kEps * (ax * std::abs(bc.Jmid_x[kk]) + ay * std::abs(bc.Jmid_y[kk]));
    const double p1 = (a - b) * vlo_[kk], p2 = (a - b) * vhi_[kk], p3 = (a + b) * vlo_[kk], p4 = (a + b) * vhi_[kk];
    L += std::min(std::min(p1, p2), std::min(p3, p4));
    mag += (std::abs(a) + b) * std::max(std::abs(vlo_[kk]), std::abs(vhi_[kk]));
  }
  const CaptureSet& cp = cs_.cap;
  const Vec2 c = cs_.vT + cp.center;
  const double sup = w.dot(c) + std::abs(w.dot(cp.g1)) + std::abs(w.dot(cp.g2)) + cp.radius * w.norm() * (1.0 + 8.0 * kEps);
  const double smag = std::abs(w.x() * c.x()) + std::abs(w.y() * c.y()) + cp.g1.norm() + cp.g2.norm() + cp.radius;
  const double err = 8.0 * (N + 8) * kEps * (mag + smag) + 1e-300;
  return L - err > sup;
}

bool ContactBox::pointFeasible(const VecX& q, double t) {
  const int N = box_.dimension();
  const VecX& q0 = box_.start();
  Vec2 y0 = -(cs_.vT + cs_.cap.center);
  int G = 0;
  for (int j = 0; j < N; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const double D = q(j) - q0(j);
    if (!doubleIntegratorTerminalRates(D, D, t, cs_.V, cs_.A, pvlo_[jj], pvhi_[jj])) return false;
    const Vec2 Jk(data_.J_v(0, j), data_.J_v(1, j));
    y0 += Jk * (0.5 * (pvlo_[jj] + pvhi_[jj]));
    const double h = 0.5 * (pvhi_[jj] - pvlo_[jj]);
    if (h > 0.0) gens_[static_cast<std::size_t>(G++)] = Jk * h;
  }
  if (cs_.cap.g1.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cs_.cap.g1;
  if (cs_.cap.g2.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cs_.cap.g2;
  Vec2 w;
  return zonotopeSeparation(y0, gens_.data(), G, w, ang_) <= cs_.cap.radius;
}

VecX ContactBox::pointRates(const VecX& q, double t) {
  const int N = box_.dimension();
  const SymmetricModel& model = box_.model();
  computeJacobian(model, data_, q);
  VecX qd = VecX::Zero(N);
  if (!pointFeasible(q, t)) return qd;
  for (int j = 0; j < N; ++j) qd(j) = 0.5 * (pvlo_[static_cast<std::size_t>(j)] + pvhi_[static_cast<std::size_t>(j)]);
  for (int it = 0; it < 200; ++it) {  // alternating projections: rate box <-> {J qd - v_T in disc around the centre}
    const Vec2 v = data_.J_v * qd - cs_.vT - cs_.cap.center;
    const double r = cs_.cap.radius + cs_.cap.g1.norm() + cs_.cap.g2.norm();
    if (v.norm() <= r) break;
    const Vec2 dv = v * (1.0 - r / v.norm());
    const Mat2 JJ = data_.J_v * data_.J_v.transpose() + 1e-12 * Mat2::Identity();
    const double det = JJ(0, 0) * JJ(1, 1) - JJ(0, 1) * JJ(1, 0);
    const Vec2 y((JJ(1, 1) * dv.x() - JJ(0, 1) * dv.y()) / det, (JJ(0, 0) * dv.y() - JJ(1, 0) * dv.x()) / det);
    qd -= data_.J_v.transpose() * y;
    for (int j = 0; j < N; ++j) {
      qd(j) = std::clamp(qd(j), pvlo_[static_cast<std::size_t>(j)], pvhi_[static_cast<std::size_t>(j)]);
    }
  }
  return qd;
}

double ContactBox::pointTime(const VecX& q, double t_cap, double t_improve) {
  const int N = box_.dimension();
  const VecX& q0 = box_.start();
  const SymmetricModel& model = box_.model();
  computeJacobian(model, data_, q);
  double lo = 0.0;
  for (int j = 0; j < N; ++j) lo = std::max(lo, minimumJointTime(std::abs(q(j) - q0(j)), cs_.V, cs_.A, cs_.V));
  // Feasibility is monotone in t (waiting at rest first: R(t') within R(t) for t' <= t), so a
  // posture infeasible at t_improve has its time above it: one test instead of the bisection.
  if (std::isfinite(t_improve) && (lo >= t_improve || !pointFeasible(q, t_improve))) return kInf;
  if (pointFeasible(q, lo)) return lo;
  double hi = std::max(1.25 * lo, lo + 0.05);
  while (!pointFeasible(q, hi)) {
    lo = hi;
    hi *= 2.0;
    if (!(hi <= t_cap)) return kInf;
  }
  for (int it = 0; it < 80 && hi - lo > 1e-10 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (pointFeasible(q, mid)) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

double ContactBox::witnessTime(const VecX& q, double t_cap, double t_improve) {
  const double tp = pointTime(q, t_cap, t_improve);
  if (!cs_.moving || !std::isfinite(tp)) return tp;
  forwardKinematics(box_.model(), data_, q);
  const double vv = cs_.vT.squaredNorm();
  const double tau = (data_.p_A - goal_position_).dot(cs_.vT) / vv;
  if (!(tau >= cs_.t_win_lo && tau <= cs_.t_win_hi)) return kInf;
  return tp <= tau ? tau : kInf;
}

// ---- Link-angle boxes of the contact search ----

void ContactBox::setReach(double Dmax) {
  const VecX& q0 = box_.start();
  for (int j = 0; j < box_.dimension(); ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const double pad = 1e-9 * (1.0 + Dmax) + 4.0 * kEps * std::abs(q0(j));
    const double lo = std::max(goal_lo_(j), q0(j) - Dmax - pad), hi = std::min(goal_hi_(j), q0(j) + Dmax + pad);
    box_.setJointBounds(j, lo, hi);
    const double round = 4.0 * kEps * (std::abs(lo) + std::abs(hi) + std::abs(q0(j)));
    Dlo_[jj] = lo - q0(j) - round;  // displacement bounds of every feasible posture
    Dhi_[jj] = hi - q0(j) + round;
  }
}

bool ContactBox::rateIntervals(double t) {
  const BoxCentre& bc = box_.centre();
  for (int j = 0; j < box_.dimension(); ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    if (!doubleIntegratorTerminalRates(std::max(bc.D_mid[jj] - bc.D_rad[jj], Dlo_[jj]),
                                       std::min(bc.D_mid[jj] + bc.D_rad[jj], Dhi_[jj]), t, cs_.V, cs_.A, vlo_[jj],
                                       vhi_[jj])) {
      return false;
    }
  }
  return true;
}

double ContactBox::smoothMargin(double t, const Vec2& w, int k0) {
  const int N = box_.dimension();
  const SymmetricModel& model = box_.model();
  const BoxCentre& bc = box_.centre();
  const GoalTarget& target = box_.target();
  const std::size_t n = static_cast<std::size_t>(N);
  const double V = cs_.V, A = cs_.A, At = A * t, m = std::min(V, At);
  const double scale = V * t + At * t + V * V / A;
  const double vm = rateRootError(t, V, A, scale + 10.0);
  const Vec2 wp(-w.y(), w.x());
  // Per link: s'_i(c), amplitudes; per joint: a_j(c), b_j(c) (prefix sums of per-link terms).
  double sa = 0.0, sb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    const double li = model.l(ii), Mi = model.Ml(ii), ci = model.c(ii);
    sP_[i] = -w.x() * li * bc.cos_c[i] - w.y() * Mi * bc.sin_c[i];  // s'_i(c_i)
    const double Ai = norm2(w.x() * li, w.y() * Mi) * (1.0 + 4.0 * kEps);
    const double Api = norm2(wp.x() * li, wp.y() * Mi) * (1.0 + 4.0 * kEps);
    sE2_[i] = 0.5 * Ai * bc.radius[i] * bc.radius[i];
    sE1_[i] = Api * bc.radius[i];
    sa += -w.x() * li * bc.sin_c[i] + w.y() * Mi * bc.cos_c[i];
    sb += -wp.x() * li * bc.sin_c[i] + wp.y() * Mi * bc.cos_c[i];
    sa_[i] = ci * sa;
    sb_[i] = ci * sb;
  }
  double taum = 0.0;
  const bool rot = k0 >= 0 && std::abs(sb_[static_cast<std::size_t>(k0)]) > 1e-9 * box_.scale();
  for (std::size_t i = 0; i < n; ++i) {
    sbeta_[i] = 0.0;
    if (rot && i <= static_cast<std::size_t>(k0)) {
      sbeta_[i] = -model.c(k0) * sP_[i] / sb_[static_cast<std::size_t>(k0)];
      taum += std::abs(sbeta_[i]) * bc.radius[i];
    }
  }
  // Without the rotation (every beta_i = 0) the sum over i of |G_ji| r_i below is c_j times the
  // prefix sum of |s'_i| r_i, i <= j, in the same rounding: c_j is 1 or 1/2 (Eq. 9), a power of two,
  // which commutes with every rounding in the normal range (checked), and the terms i > j add zeros.
  bool prefix = !rot;
  double lin_prefix = 0.0;
  for (std::size_t i = 0; prefix && i < n; ++i) {
    const double y = std::abs(sP_[i]) * bc.radius[i];
    prefix = std::isfinite(sb_[i]) && (sP_[i] == 0.0 || y >= 1e-290);
  }
  for (std::size_t j = 0; prefix && j < n; ++j) {
    const double cj = model.c(static_cast<int>(j));
    prefix = cj == 1.0 || cj == 0.5;
  }
  double K0 = 0.0, R = 0.0, mag = 0.0;
  double e2 = 0.0, e1 = 0.0;  // prefix sums over the links i <= j
  for (std::size_t j = 0; j < n; ++j) {
    const int jj = static_cast<int>(j);
    const double cj = model.c(jj);
    e2 += sE2_[j];
    e1 += sE1_[j];
    // Linear coefficients G_ji = [i <= j] c_j s'_i + beta_i b_j: zero for i > max(j, k0).
    double lin = 0.0;
    if (prefix) {
      lin_prefix += std::abs(sP_[j]) * bc.radius[j];
      lin = cj * lin_prefix;
    } else {
      const std::size_t last =
          !std::isfinite(sb_[j]) ? n - 1 : (rot ? std::max(j, static_cast<std::size_t>(k0)) : j);
      for (std::size_t i = 0; i <= last; ++i) {
        const double G = (i <= j ? cj * sP_[i] : 0.0) + sbeta_[i] * sb_[j];
        lin += std::abs(G) * bc.radius[i];
      }
    }
    const double e = cj * e2 + taum * cj * e1;
    const double a = sa_[j];
    const double Da = (lin + e) * (1.0 + 1e-12) + 1e-14 * std::abs(a);
    su_[j] = 0.0;
    ss_[j] = 0.0;
    const int sgn = a - Da > 0.0 ? 1 : a + Da < 0.0 ? -1 : 0;
    if (sgn == 0) {
      const double p1 = (a - Da) * vlo_[j], p2 = (a - Da) * vhi_[j], p3 = (a + Da) * vlo_[j], p4 = (a + Da) * vhi_[j];
      const double mn = std::min(std::min(p1, p2), std::min(p3, p4));
      K0 += mn;
      mag += (std::abs(a) + Da) * std::max(std::abs(vlo_[j]), std::abs(vhi_[j]));
      continue;
    }
    const double Dlo = bc.D_mid[j] - bc.D_rad[j], Dhi = bc.D_mid[j] + bc.D_rad[j], Dc = bc.D_mid[j];
    const double dmax = doubleIntegratorMaxDisplacement(m, t, V, A);
    double u = 0.0, sl = 0.0, urange = 0.0;
    bool tangent;
    if (sgn > 0) {
      tangent = rateLowerSlope(Dc, t, V, A, u, sl);
      if (tangent) {
        const double uhi = std::min(m, rateLowerRoot(std::min(Dhi, dmax), t, V, A)) + vm;
        u -= vm;
        urange = std::max(uhi - u, u - vlo_[j]) + vm;
      }
    } else {
      tangent = rateLowerSlope(-Dc, t, V, A, u, sl);
      if (tangent) {
        u = -u + vm;
        const double ulo = -std::min(m, rateLowerRoot(std::min(-Dlo, dmax), t, V, A)) - vm;
        urange = std::max(vhi_[j] - u, u - ulo) + vm;
      }
    }
    if (tangent && sl * bc.D_rad[j] > std::max(0.0, urange)) tangent = false;  // steeper than the range
    if (!tangent) {
      u = sgn > 0 ? vlo_[j] : vhi_[j];
      sl = 0.0;
      urange = 0.0;
    }
    urange = std::max(0.0, urange);
    K0 += a * u;
    su_[j] = u;
    ss_[j] = tangent ? a * sl / cj : 0.0;  // d d_j / d phi_j = 1 / c_j, d d_j / d phi_{j+1} = -1 / c_j
    const double r2 = std::abs(u) * e + Da * urange + (tangent ? std::abs(a) * 1e-6 * sl * bc.D_rad[j] : 0.0);
    R += r2;
    mag += std::abs(a * u) + std::abs(u) * Da;
  }
  const CaptureSet& cp = cs_.cap;
  const Vec2 c0 = cs_.vT + cp.center;
  const double wn = w.norm();
  double sig = w.dot(c0) + cp.radius * wn * (1.0 + 8.0 * kEps), ssig = wp.dot(c0), Rsig = 0.0;
  for (const Vec2* gi : {&cp.g1, &cp.g2}) {
    const double x = w.dot(*gi), yv = wp.dot(*gi);
    sig += std::abs(x);
    if (std::abs(x) > taum * std::abs(yv)) {
      ssig += (x > 0.0 ? yv : -yv);
    } else {
      Rsig += taum * std::abs(yv);
    }
  }
  Rsig += cp.radius * wn * 0.5 * taum * taum;
  // Gradient in phi: g_i = s'_i sum_{j>=i} su_j c_j + beta_i (sum_j su_j b_j - s_sigma) + ss_i - ss_{i-1}.
  double sub = 0.0;
  for (std::size_t j = 0; j < n; ++j) sub += su_[j] * sb_[j];
  double suffix = 0.0;
  for (int i = N - 1; i >= 0; --i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    suffix += su_[ii] * model.c(i);
    sg_[ii] = sP_[ii] * suffix + sbeta_[ii] * (sub - ssig) + ss_[ii] - (i > 0 ? ss_[ii - 1] : 0.0);
  }
  // Position constraint: lambda . (endA(phi) - p) = 0, linear part sum_i lambda . G_i dphi_i,
  // remainder sum_i hypot(lx l_i, ly Ml_i) r_i^2 / 2.
  const Vec2 dp = target.mid() - bc.endA;
  auto yBound = [&](const Vec2& lam) {
    double b = lam.dot(dp) - std::abs(lam.dot(target.half())) - target.tolerance() * (std::abs(lam.x()) + std::abs(lam.y()));
    for (std::size_t i = 0; i < n; ++i) {
      const int ii = static_cast<int>(i);
      const double gx = -model.l(ii) * bc.sin_c[i], gy = model.Ml(ii) * bc.cos_c[i];
      b -= std::abs(sg_[i] - lam.x() * gx - lam.y() * gy) * bc.radius[i];
      b -= 0.5 * norm2(lam.x() * model.l(ii), lam.y() * model.Ml(ii)) * bc.radius[i] * bc.radius[i] * (1.0 + 1e-12);
    }
    return b;
  };
  Vec2 best_lam = Vec2::Zero();
  double best = yBound(best_lam);
  {
    Vec2 lam = Vec2::Zero();
    for (int round = 0; round < 3; ++round) {
      double M00 = 0.0, M01 = 0.0, M11 = 0.0, b0 = 0.0, b1 = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int ii = static_cast<int>(i);
        const double gx = -model.l(ii) * bc.sin_c[i], gy = model.Ml(ii) * bc.cos_c[i];
        double wk = bc.radius[i];
        if (round > 0) {
          const double res = std::abs(sg_[i] - lam.x() * gx - lam.y() * gy);
          wk = bc.radius[i] / std::max(res, 1e-9 * (std::abs(sg_[i]) + 1e-12));
        }
        M00 += wk * gx * gx;
        M01 += wk * gx * gy;
        M11 += wk * gy * gy;
        b0 += wk * gx * sg_[i];
        b1 += wk * gy * sg_[i];
      }
      const double det = M00 * M11 - M01 * M01;
      if (!(det > 1e-18 * (M00 * M11 + 1e-300))) break;
      lam = Vec2((M11 * b0 - M01 * b1) / det, (M00 * b1 - M01 * b0) / det);
      const double b = yBound(lam);
      if (b > best) {
        best = b;
        best_lam = lam;
      }
    }
  }
  double gmag = 0.0;
  for (std::size_t i = 0; i < n; ++i) gmag += std::abs(sg_[i]) * bc.radius[i];
  const double err = 1e-11 * (1.0 + mag + R + gmag + best_lam.norm() * (box_.scale() + target.magnitude()) + std::abs(sig) +
                              (std::abs(ssig) + std::abs(sub)) * taum);
  const double margin = K0 + best - R - Rsig - sig - err;
  return margin;
}

bool ContactBox::velocityExcludes(double t) {
  if (!rateIntervals(t)) return true;
  setWindow(t);  // the position term of the centred test: arrivals by t
  const int N = box_.dimension();
  const BoxCentre& bc = box_.centre();
  const CaptureSet& cp = cs_.cap;
  Vec2 y0 = -(cs_.vT + cp.center);
  int G = 0;
  for (int k = 0; k < N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double ctr = 0.5 * (vlo_[kk] + vhi_[kk]), h = 0.5 * (vhi_[kk] - vlo_[kk]);
    y0 += Vec2(bc.Jmid_x[kk], bc.Jmid_y[kk]) * ctr;
    if (h > 0.0) gens_[static_cast<std::size_t>(G++)] = Vec2(bc.Jmid_x[kk], bc.Jmid_y[kk]) * h;
  }
  if (cp.g1.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cp.g1;
  if (cp.g2.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cp.g2;
  const double F = zonotopeSeparation(y0, gens_.data(), G, w_last_, ang_);
  if (F > cp.radius && certificate(w_last_)) return true;
  // Direction of the exact point problem at the centre.
  y0 = -(cs_.vT + cp.center);
  G = 0;
  Vec2 w = w_last_;
  bool ok = true;
  for (int j = 0; j < N; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    double a, b;
    if (!doubleIntegratorTerminalRates(bc.D_mid[jj], bc.D_mid[jj], t, cs_.V, cs_.A, a, b)) {
      ok = false;
      break;
    }
    const Vec2 Jk(bc.Jx[jj], bc.Jy[jj]);
    y0 += Jk * (0.5 * (a + b));
    if (b > a) gens_[static_cast<std::size_t>(G++)] = Jk * (0.5 * (b - a));
  }
  if (ok) {
    if (cp.g1.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cp.g1;
    if (cp.g2.squaredNorm() > 0.0) gens_[static_cast<std::size_t>(G++)] = cp.g2;
    const double Fc = zonotopeSeparation(y0, gens_.data(), G, w, ang_);
    if (!(Fc > cp.radius)) return false;  // the centre is feasible
  }
  // The centred test with the direction rotating with the edge joint k0 (if any), then without
  // rotation: either excludes. The rotating one first, because it is the one that usually excludes
  // (the decision is the same in either order).
  int k0 = -1;
  double best = 0.3;
  for (int k = 0; k < N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double nJ = norm2(bc.Jx[kk], bc.Jy[kk]);
    if (!(nJ > 0.0) || !(vhi_[kk] > vlo_[kk])) continue;
    const double ratio = std::abs(w.x() * bc.Jx[kk] + w.y() * bc.Jy[kk]) / nJ;
    if (ratio < best) {
      best = ratio;
      k0 = k;
    }
  }
  if (k0 >= 0 && smoothMargin(t, w, k0) > 0.0) return true;
  return smoothMargin(t, w, -1) > 0.0;
}

bool ContactBox::evaluate(double parent_lb, double& lb, int& split, BoundWork work, bool* coarse) {
  if (coarse != nullptr) *coarse = false;
  setWindow(thr_);  // arrivals after thr_ need no proof (the box is dropped there)
  if (!box_.test()) return false;
  const BoxCentre& bc = box_.centre();
  const double V = cs_.V, A = cs_.A;
  double tdist = 0.0;
  for (int j = 0; j < box_.dimension(); ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const double dmin = std::max(
        {0.0, std::max(bc.D_mid[jj] - bc.D_rad[jj], Dlo_[jj]), -std::min(bc.D_mid[jj] + bc.D_rad[jj], Dhi_[jj])});
    tdist = std::max(tdist, minimumJointTime(dmin, V, A, V));
  }
  tdist *= 1.0 - 1e-12;
  double t_lo = std::max(parent_lb, tdist);
  if (t_lo >= thr_) return false;
  split = box_.widestLink();
  // A box whose bound reaches the aim is never expanded (the search finishes first), so its bound
  // need not be refined beyond it: one velocity test at the aim instead of a bisection up to thr_.
  // A box below the aim will be expanded whatever its bound (the search cannot finish before), so
  // short of BoundWork::Bisect its bound stays coarse (the parent's, or one probe above it);
  // BoxSearch refines the open boxes' bounds when the budget ends the search (their minimum is
  // then the result). So most boxes cost one velocity test (at the aim), not a bisection.
  const double t_aim = aimTime();
  if (t_lo >= t_aim || velocityExcludes(t_aim)) {
    lb = std::max(t_lo, t_aim);
    return true;
  }
  const double tol = std::max(1e-12, 0.25 * relative_gap_ * thr_);
  double t_fail = t_aim;
  if (work == BoundWork::None) {
    if (coarse != nullptr) *coarse = t_fail - t_lo > tol;
    lb = t_lo;
    return true;
  }
  if (t_fail - t_lo > tol) {
    const double probe = t_lo + tol;
    if (velocityExcludes(probe)) {
      t_lo = probe;
      if (work == BoundWork::Probe) {
        if (coarse != nullptr) *coarse = t_fail - t_lo > tol;
        lb = t_lo;
        return true;
      }
      while (t_fail - t_lo > tol) {
        const double mid = 0.5 * (t_lo + t_fail);
        if (velocityExcludes(mid)) {
          t_lo = mid;
        } else {
          t_fail = mid;
        }
      }
    } else {
      t_fail = probe;
    }
  }
  lb = t_lo;
  return true;
}

void ContactBox::setWindow(double t) {
  if (!cs_.moving) return;
  const double a = cs_.t_win_lo, b = std::max(a, std::min(t, cs_.t_win_hi));
  box_.setTargetSegment(goal_position_ + 0.5 * (a + b) * cs_.vT, 0.5 * (b - a) * cs_.vT);
}

double ContactBox::boxBound(const VecX& lo, const VecX& hi, double thr) {
  thr_ = thr;
  setReach(doubleIntegratorMaxDisplacement(std::min(cs_.V, cs_.A * thr), thr, cs_.V, cs_.A));
  box_.load(lo.data(), hi.data());
  double lb = 0.0;
  int split = 0;
  return evaluate(cs_.t_floor, lb, split, BoundWork::Bisect) ? lb : kInf;
}

}  // namespace symdock::lb
