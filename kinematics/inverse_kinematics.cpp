#include "kinematics/inverse_kinematics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>

namespace symdock {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDedupTol = 1e-6;        // posture distance of distinct solutions [rad]
constexpr double kClosedFormTol = 1e-10;  // residual of an accepted closed-form root [m], x max(1, l_1 + l_2)
constexpr double kGoodMargin = 0.05;      // margin to the limits (fraction of the range) that ends the search
constexpr double kMaxStep = 1.0;          // largest joint change per trial step [rad]
constexpr double kNullGain = 0.2;         // null-space pull per step (fraction of q_pref - q)
constexpr double kDefaultBend = 0.5;      // default start: every joint bent by this [rad]
constexpr double kEigDrop = 1e-14;        // eigenvalues of J J^T below this x largest are zero
constexpr double kNullEigDrop = 1e-12;    // same, for the null-space projector

/// Difference of two joint values reduced modulo the posture period 2 pi / c_i.
double reducedDifference(double d, double c) { return wrapAngle(c * d) / c; }

/// Newton polish of (phi_1, phi_2) on the original N = 2 equations (Eq. 2); returns the residual.
double polishN2(const SymmetricModel& m, const Vec2& target, double& p1, double& p2) {
  const double l1 = m.l(0), l2 = m.l(1), A1 = m.Ml(0), A2 = m.Ml(1);
  auto residual = [&](double a, double b) {
    return Vec2(m.l_star + l1 * std::cos(a) + l2 * std::cos(b) - target.x(),
                A1 * std::sin(a) + A2 * std::sin(b) - target.y());
  };
  Vec2 r = residual(p1, p2);
  double err = r.norm();
  for (int it = 0; it < 6 && err > 0.0; ++it) {
    const double c1 = std::cos(p1), s1 = std::sin(p1), c2 = std::cos(p2), s2 = std::sin(p2);
    // d(X, Y)/d(phi_1, phi_2) = [-l1 s1, -l2 s2; A1 c1, A2 c2]
    const double j11 = -l1 * s1, j12 = -l2 * s2, j21 = A1 * c1, j22 = A2 * c2;
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 0.0)) break;
    const double d1 = -(j22 * r.x() - j12 * r.y()) / det;
    const double d2 = -(-j21 * r.x() + j11 * r.y()) / det;
    if (!std::isfinite(d1) || !std::isfinite(d2)) break;
    const Vec2 r_new = residual(p1 + d1, p2 + d2);
    const double err_new = r_new.norm();
    if (!(err_new < err)) break;
    p1 += d1;
    p2 += d2;
    r = r_new;
    err = err_new;
  }
  return err;
}

/// Closed-form N = 2 solutions; std::nullopt when the model is degenerate (M_1 = M_2 = 0).
std::optional<std::vector<VecX>> closedFormN2(const SymmetricModel& m, const Vec2& target) {
  const double Mmax = std::max(m.M(0), m.M(1));
  if (!(Mmax > 1e-12)) return std::nullopt;
  // Eliminate the angle e with the larger M_e (so that M_e l_e > 0), solve for phi_k.
  const int e = (m.M(0) >= m.M(1)) ? 0 : 1;
  const int k = 1 - e;
  const double u = target.x() - m.l_star, Y = target.y();
  const double le = m.l(e), Ae = m.Ml(e), lk = m.l(k), Ak = m.Ml(k);
  // cos phi_e = (u - l_k cos phi_k)/l_e, sin phi_e = (Y - A_k sin phi_k)/A_e, squared and added:
  // F(phi_k) = a c^2 + b s^2 + d c + g s + f = 0 with c = cos phi_k, s = sin phi_k.
  const double a = (lk / le) * (lk / le);
  const double b = (Ak / Ae) * (Ak / Ae);
  const double d = -2.0 * u * lk / (le * le);
  const double g = -2.0 * Y * Ak / (Ae * Ae);
  const double f = (u / le) * (u / le) + (Y / Ae) * (Y / Ae) - 1.0;
  // Weierstrass t = tan(phi_k/2): c = (1-t^2)/(1+t^2), s = 2t/(1+t^2); times (1+t^2)^2:
  double p[5];
  p[4] = a - d + f;  // = F(pi): the t = inf root is checked separately below
  p[3] = 2.0 * g;
  p[2] = -2.0 * a + 4.0 * b + 2.0 * f;
  p[1] = 2.0 * g;
  p[0] = a + d + f;
  double scale = 0.0;
  for (double v : p) scale = std::max(scale, std::abs(v));

  std::vector<double> candidates{kPi};  // phi_k = pi, i.e. t = inf
  if (scale > 0.0 && std::isfinite(scale)) {
    int deg = 4;
    while (deg > 0 && std::abs(p[deg]) <= 1e-13 * scale) --deg;
    if (deg >= 1) {
      // Companion matrix of the monic polynomial t^deg + sum_j (p_j / p_deg) t^j.
      MatX C = MatX::Zero(deg, deg);
      for (int i = 1; i < deg; ++i) C(i, i - 1) = 1.0;
      for (int j = 0; j < deg; ++j) C(j, deg - 1) = -p[j] / p[deg];
      Eigen::EigenSolver<MatX> es(C, false);
      if (es.info() == Eigen::Success) {
        for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
          const std::complex<double> t = es.eigenvalues()(i);
          // Liberal: near-double roots come out as complex pairs; the residual check decides.
          if (std::abs(t.imag()) <= 1e-6 * (1.0 + std::abs(t.real()))) {
            candidates.push_back(2.0 * std::atan(t.real()));
          }
        }
      }
    }
  }

  const double accept = kClosedFormTol * std::max(1.0, m.l(0) + m.l(1));
  struct Sol {
    VecX q;
    double err;
  };
  std::vector<Sol> sols;
  VecX phi(2), q(2);
  for (double pk : candidates) {
    const double ck = std::cos(pk), sk = std::sin(pk);
    // atan2 of (sin phi_e, cos phi_e) up to the positive factors 1/A_e, 1/l_e.
    const double pe = std::atan2((Y - Ak * sk) / Ae, (u - lk * ck) / le);
    double p1 = (e == 0) ? pe : pk;
    double p2 = (e == 0) ? pk : pe;
    const double err = polishN2(m, target, p1, p2);
    if (!(err <= accept)) continue;  // spurious root (or NaN)
    phi << p1, p2;
    jointsFromPhi(m, phi, q);
    bool dup = false;
    for (Sol& s : sols) {
      if (jointDistance(m, s.q, q) <= kDedupTol) {
        dup = true;
        if (err < s.err) s = Sol{q, err};
        break;
      }
    }
    if (!dup) sols.push_back(Sol{q, err});
  }
  std::vector<VecX> out;
  out.reserve(sols.size());
  for (Sol& s : sols) out.push_back(std::move(s.q));
  std::sort(out.begin(), out.end(), [](const VecX& x, const VecX& y) {
    return std::lexicographical_compare(x.begin(), x.end(), y.begin(), y.end());
  });
  return out;
}

void validateInputs(const SymmetricModel& model, const Vec2& target, const IkOptions& o) {
  const int N = model.N;
  if (N < 1) throw std::invalid_argument("inverseKinematics: model has N = " + std::to_string(N));
  if (!target.allFinite()) throw std::invalid_argument("inverseKinematics: target must be finite");
  if (o.lower.size() != 0 || o.upper.size() != 0) {
    checkSize("IkOptions::lower", o.lower.size(), N);
    checkSize("IkOptions::upper", o.upper.size(), N);
    for (int i = 0; i < N; ++i) {
      if (std::isnan(o.lower(i)) || std::isnan(o.upper(i)) || o.lower(i) > o.upper(i)) {
        throw std::invalid_argument("IkOptions: joint " + std::to_string(i) + " needs lower <= upper, got [" +
                                    std::to_string(o.lower(i)) + ", " + std::to_string(o.upper(i)) + "]");
      }
    }
  }
  if (o.seed.size() != 0) {
    checkSize("IkOptions::seed", o.seed.size(), N);
    if (!o.seed.allFinite()) throw std::invalid_argument("IkOptions::seed must be finite");
  }
  if (o.max_iterations < 1) {
    throw std::invalid_argument("IkOptions::max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
  }
  if (!(o.tolerance > 0.0) || !std::isfinite(o.tolerance)) {
    throw std::invalid_argument("IkOptions::tolerance must be finite and > 0, got " + std::to_string(o.tolerance));
  }
  if (o.restarts < 0) throw std::invalid_argument("IkOptions::restarts must be >= 0, got " + std::to_string(o.restarts));
  if (o.end_angle && !std::isfinite(*o.end_angle)) throw std::invalid_argument("IkOptions::end_angle must be finite");
}

/// The numerical solver's workspace: allocated once per call, reused by every attempt.
class Solver {
 public:
  Solver(const SymmetricModel& model, const Vec2& target, const IkOptions& options)
      : model_(model),
        target_(target),
        options_(options),
        N_(model.N),
        has_limits_(options.lower.size() != 0),
        has_angle_(options.end_angle.has_value()),
        end_angle_(options.end_angle.value_or(0.0)),
        L_(model.l.sum()),
        lo_(has_limits_ ? options.lower : VecX(VecX::Constant(model.N, -kInf))),
        hi_(has_limits_ ? options.upper : VecX(VecX::Constant(model.N, kInf))),
        centre_(model.N),
        sample_lo_(model.N),
        sample_hi_(model.N),
        pref_(model.N),
        data_a_(model),
        data_b_(model),
        q_(model.N),
        q_trial_(model.N),
        dq_(model.N),
        z_(model.N),
        locked_(model.N),
        J_(3, model.N),
        Jm_(3, model.N),
        rng_(options.rng_seed) {
    for (int i = 0; i < N_; ++i) {
      const double lo = lo_(i), hi = hi_(i);
      const bool flo = std::isfinite(lo), fhi = std::isfinite(hi);
      centre_(i) = (flo && fhi) ? 0.5 * (lo + hi) : flo ? std::max(lo, 0.0) : fhi ? std::min(hi, 0.0) : 0.0;
      // Sampling box: one posture period [-P/2, P/2] (P = 2 pi / c_i) intersected with the limits.
      const double half = kPi / model.c(i);
      double a = std::max(lo, -half), b = std::min(hi, half);
      if (a > b) {  // the limits lie outside [-P/2, P/2]: sample one period next to them
        a = flo ? lo : hi - 2.0 * half;
        b = fhi ? std::min(hi, a + 2.0 * half) : a + 2.0 * half;
      }
      sample_lo_(i) = a;
      sample_hi_(i) = b;
    }
    has_pref_ = options.seed.size() != 0 || has_limits_;
    if (options.seed.size() != 0) {
      pref_ = options.seed;
    } else {
      pref_ = centre_;
    }
  }

  int N() const { return N_; }
  bool hasLimits() const { return has_limits_; }
  const VecX& q() const { return q_; }

  /// Start of attempt 0: the seed, or the bent default posture moved into the limits.
  void defaultStart(RefVec q0) const {
    if (options_.seed.size() != 0) {
      q0 = options_.seed;
      return;
    }
    for (int i = 0; i < N_; ++i) {
      const double range = hi_(i) - lo_(i);
      q0(i) = centre_(i) + std::min(kDefaultBend, 0.25 * range);
    }
  }

  /// Uniform random start inside the sampling box (portable: 53 random bits per draw).
  void randomStart(RefVec q0) {
    for (int i = 0; i < N_; ++i) {
      const double u01 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
      q0(i) = sample_lo_(i) + u01 * (sample_hi_(i) - sample_lo_(i));
    }
  }

  struct Attempt {
    bool success;
    double error;
    int iterations;
  };

  /// One Levenberg-Marquardt run from q_start; the result stays in q(). No allocation.
  Attempt run(const RefVecConst& q_start) {
    q_ = q_start.cwiseMax(lo_).cwiseMin(hi_);
    SymmetricData* cur = &data_a_;
    SymmetricData* trial = &data_b_;
    computeJacobian(model_, *cur, q_);
    Eigen::Vector3d r = residual(*cur);
    double cost = 0.5 * r.squaredNorm();
    double mu = -1.0, nu = 2.0;
    bool null_ok = true;
    int stall = 0;
    int it = 0;
    for (;;) {
      const double err = std::sqrt(2.0 * cost);
      if (err <= options_.tolerance) return {true, err, it};
      if (it >= options_.max_iterations || stall >= 20) return {false, err, it};

      // Task Jacobian: [J_v; L c^T] (Eqs. 11, 14, 17), third row zero without end_angle.
      J_.topRows<2>() = cur->J_v;
      if (has_angle_) {
        J_.row(2) = L_ * model_.c.transpose();
      } else {
        J_.row(2).setZero();
      }
      // Active set: joints at a limit whose step points outwards are locked (column zeroed).
      locked_.setZero();
      Eigen::Matrix3d G;
      double smax = 0.0;
      for (int pass = 0; pass <= N_; ++pass) {
        Jm_ = J_;
        for (int i = 0; i < N_; ++i) {
          if (locked_(i) != 0.0) Jm_.col(i).setZero();
        }
        G.noalias() = Jm_.lazyProduct(Jm_.transpose());  // coefficient-based: no heap
        eig_.compute(G);
        smax = std::max(0.0, eig_.eigenvalues()(2));
        if (mu < 0.0) mu = 1e-3 * std::max(G.diagonal().maxCoeff(), 1e-12 * L_ * L_);
        lmStep(r, mu, smax);
        bool changed = false;
        if (has_limits_) {
          for (int i = 0; i < N_; ++i) {
            if (locked_(i) != 0.0) continue;
            const bool at_lo = q_(i) <= lo_(i) && dq_(i) < 0.0;
            const bool at_hi = q_(i) >= hi_(i) && dq_(i) > 0.0;
            if (at_lo || at_hi) {
              locked_(i) = 1.0;
              changed = true;
            }
          }
        }
        if (!changed) break;
      }
      const bool use_null = null_ok && has_pref_ && smax > 0.0;
      if (use_null) addNullStep(smax);
      const double step = dq_.lpNorm<Eigen::Infinity>();
      if (step > kMaxStep) dq_ *= kMaxStep / step;
      q_trial_ = (q_ + dq_).cwiseMax(lo_).cwiseMin(hi_);
      dq_ = q_trial_ - q_;
      if (dq_.lpNorm<Eigen::Infinity>() <= 1e-15 * (1.0 + q_.lpNorm<Eigen::Infinity>())) {
        if (use_null) {
          null_ok = false;
          continue;
        }
        return {false, err, it};  // no step possible: a (constrained) local minimum
      }
      const Eigen::Vector3d Jdq = J_.lazyProduct(dq_);
      const double pred = -r.dot(Jdq) - 0.5 * Jdq.squaredNorm();

      computeJacobian(model_, *trial, q_trial_);
      const Eigen::Vector3d r_trial = residual(*trial);
      const double cost_trial = 0.5 * r_trial.squaredNorm();
      ++it;
      if (cost_trial < cost) {
        stall = (cost - cost_trial <= 1e-14 * cost) ? stall + 1 : 0;
        if (pred > 0.0) {  // Nielsen's update of the damping
          const double rho = (cost - cost_trial) / pred;
          const double t = 2.0 * rho - 1.0;
          mu *= std::max(1.0 / 3.0, 1.0 - t * t * t);
        }
        mu = std::max(mu, 1e-15 * L_ * L_);
        nu = 2.0;
        q_.swap(q_trial_);
        std::swap(cur, trial);
        r = r_trial;
        cost = cost_trial;
        null_ok = true;
      } else if (use_null) {
        null_ok = false;  // retry the same point without the null-space term
      } else {
        mu *= nu;
        nu *= 2.0;
        if (!(mu < 1e30 * (L_ * L_ + 1.0))) return {false, err, it};
      }
    }
  }

  /// Error of q() recomputed (e.g. after canonicalisation).
  double error(const RefVecConst& q) {
    forwardKinematics(model_, data_a_, q);
    return residual(data_a_).norm();
  }

  /// Margin of q to the limits: min over joints with a finite, non-empty range of the distance to
  /// the nearer limit as a fraction of the range (0.5 = centre); 0.5 when no joint is limited.
  double margin(const RefVecConst& q) const {
    double mg = 0.5;
    for (int i = 0; i < N_; ++i) {
      const double range = hi_(i) - lo_(i);
      if (!std::isfinite(range) || !(range > 0.0)) continue;
      mg = std::min(mg, std::min(q(i) - lo_(i), hi_(i) - q(i)) / range);
    }
    return mg;
  }

  /// Shifts each joint by a multiple of its posture period into the limits, nearest the centre.
  bool fitIntoLimits(RefVec q) const {
    if (!has_limits_) return true;
    for (int i = 0; i < N_; ++i) {
      const double P = kTwoPi / model_.c(i);
      const double kmin = std::isfinite(lo_(i)) ? std::ceil((lo_(i) - q(i)) / P) : -1e15;
      const double kmax = std::isfinite(hi_(i)) ? std::floor((hi_(i) - q(i)) / P) : 1e15;
      if (kmin > kmax) return false;
      const double kk = std::clamp(std::round((centre_(i) - q(i)) / P), kmin, kmax);
      const double v = q(i) + kk * P;
      if (v < lo_(i) || v > hi_(i)) return false;  // round-off at a limit
      q(i) = v;
    }
    return true;
  }

 private:
  Eigen::Vector3d residual(const SymmetricData& d) const {
    Eigen::Vector3d r;
    r.head<2>() = d.p_A - target_;
    r(2) = has_angle_ ? L_ * wrapAngle(d.phi(0) - end_angle_) : 0.0;
    return r;
  }

  /// Minimum-norm damped step dq = -Jm^T (Jm Jm^T + mu I)^+ r (eigenvalues ~0 dropped).
  void lmStep(const Eigen::Vector3d& r, double mu, double smax) {
    const Eigen::Vector3d& s = eig_.eigenvalues();
    const Eigen::Matrix3d& V = eig_.eigenvectors();
    Eigen::Vector3d w = V.transpose() * (-r);
    for (int k = 0; k < 3; ++k) w(k) = (s(k) > kEigDrop * smax && smax > 0.0) ? w(k) / (s(k) + mu) : 0.0;
    const Eigen::Vector3d v = V * w;
    dq_.noalias() = Jm_.transpose().lazyProduct(v);
  }

  /// dq += (I - Jm^+ Jm) k (q_pref - q), free joints only (Jm^+ = Jm^T (Jm Jm^T)^+).
  void addNullStep(double smax) {
    for (int i = 0; i < N_; ++i) z_(i) = (locked_(i) != 0.0) ? 0.0 : kNullGain * (pref_(i) - q_(i));
    const Eigen::Vector3d& s = eig_.eigenvalues();
    const Eigen::Matrix3d& V = eig_.eigenvectors();
    const Eigen::Vector3d Jz = Jm_.lazyProduct(z_);
    Eigen::Vector3d w = V.transpose() * Jz;
    for (int k = 0; k < 3; ++k) w(k) = (s(k) > kNullEigDrop * smax) ? w(k) / s(k) : 0.0;
    const Eigen::Vector3d v = V * w;
    dq_ += z_;
    dq_.noalias() -= Jm_.transpose().lazyProduct(v);
  }

  const SymmetricModel& model_;
  const Vec2 target_;
  const IkOptions& options_;
  const int N_;
  const bool has_limits_, has_angle_;
  const double end_angle_;
  const double L_;  // sum_i l_i: weight of the phi_1 residual [m]
  const VecX lo_, hi_;
  VecX centre_, sample_lo_, sample_hi_, pref_;
  bool has_pref_ = false;
  SymmetricData data_a_, data_b_;
  VecX q_, q_trial_, dq_, z_;
  VecX locked_;  // 1 = locked at a limit in this iteration
  PoseJacobian J_, Jm_;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig_;
  std::mt19937_64 rng_;
};

}  // namespace

void jointsFromPhi(const SymmetricModel& model, const RefVecConst& phi, RefVec q) {
  const int N = model.N;
  checkSize("jointsFromPhi: phi", phi.size(), N);
  checkSize("jointsFromPhi: q", q.size(), N);
  // phi_i = phi_{i+1} + q_i (c_i = 1 for i < N): q_i = phi_i - phi_{i+1}, period 2 pi.
  for (int i = 0; i + 1 < N; ++i) q(i) = wrapAngle(phi(i) - phi(i + 1));
  // phi_N = c_N q_N: q_N = wrap(phi_N) / c_N; for even chains in (-2 pi, 2 pi] (header comment).
  q(N - 1) = wrapAngle(phi(N - 1)) / model.c(N - 1);
}

void phiFromJoints(const SymmetricModel& model, const RefVecConst& q, RefVec phi) {
  const int N = model.N;
  checkSize("phiFromJoints: q", q.size(), N);
  checkSize("phiFromJoints: phi", phi.size(), N);
  double acc = 0.0;  // phi_i = sum_{j>=i} c_j q_j (docs/physics.md §3, Eq. 7 corrected)
  for (int i = N - 1; i >= 0; --i) {
    acc += model.c(i) * q(i);
    phi(i) = wrapAngle(acc);
  }
}

double jointDistance(const SymmetricModel& model, const RefVecConst& q, const RefVecConst& r) {
  checkSize("jointDistance: q", q.size(), model.N);
  checkSize("jointDistance: r", r.size(), model.N);
  double d = 0.0;
  for (int i = 0; i < model.N; ++i) d = std::max(d, std::abs(reducedDifference(q(i) - r(i), model.c(i))));
  return d;
}

std::vector<VecX> inverseKinematicsAll(const SymmetricModel& model, const Vec2& target) {
  if (model.N != 2) {
    throw std::invalid_argument("inverseKinematicsAll: closed form needs N = 2, got N = " + std::to_string(model.N));
  }
  if (!target.allFinite()) throw std::invalid_argument("inverseKinematicsAll: target must be finite");
  auto sols = closedFormN2(model, target);
  if (sols) return std::move(*sols);
  // Degenerate (M_1 = M_2 = 0): Y_0 = 0 for every q; documented fallback to the numerical solver.
  return inverseKinematicsBranches(model, target, IkOptions{});
}

IkResult inverseKinematics(const SymmetricModel& model, const Vec2& target, const IkOptions& options) {
  validateInputs(model, target, options);
  Solver solver(model, target, options);
  const int N = solver.N();
  VecX start(N), best_q(N), tmp(N);
  IkResult result;
  result.error = kInf;
  bool have_success = false;
  double best_margin = -1.0;
  int total = 0;
  for (int a = 0; a <= options.restarts; ++a) {
    if (a == 0) {
      solver.defaultStart(start);
    } else {
      solver.randomStart(start);
    }
    const Solver::Attempt at = solver.run(start);
    total += at.iterations;
    if (at.success) {
      const double mg = solver.margin(solver.q());
      if (!have_success || mg > best_margin) {
        have_success = true;
        best_margin = mg;
        best_q = solver.q();
        result.error = at.error;
      }
      if (!solver.hasLimits() || mg >= kGoodMargin) break;
    } else if (!have_success && at.error < result.error) {
      best_q = solver.q();
      result.error = at.error;
    }
  }
  if (!solver.hasLimits()) {  // canonical form (same posture, see jointsFromPhi)
    phiFromJoints(model, best_q, tmp);
    jointsFromPhi(model, tmp, best_q);
    result.error = solver.error(best_q);
  }
  result.success = have_success && result.error <= options.tolerance;
  result.q = std::move(best_q);
  result.iterations = total;
  return result;
}

std::vector<VecX> inverseKinematicsBranches(const SymmetricModel& model, const Vec2& target,
                                            const IkOptions& options, std::size_t max_solutions) {
  validateInputs(model, target, options);
  Solver solver(model, target, options);
  const int N = solver.N();
  std::vector<VecX> out;
  if (max_solutions == 0) return out;
  auto distinct = [&](const VecX& q) {
    for (const VecX& s : out) {
      if (jointDistance(model, s, q) <= kDedupTol) return false;
    }
    return true;
  };
  if (N == 2) {
    if (auto closed = closedFormN2(model, target)) {
      for (VecX& q : *closed) {
        if (out.size() >= max_solutions) break;
        if (!solver.fitIntoLimits(q)) continue;
        if (!(solver.error(q) <= options.tolerance)) continue;  // end_angle (or a loose root)
        if (distinct(q)) out.push_back(std::move(q));
      }
    }
  }
  VecX start(N), tmp(N), q(N);
  for (int a = 0; a <= options.restarts && out.size() < max_solutions; ++a) {
    if (a == 0) {
      solver.defaultStart(start);
    } else {
      solver.randomStart(start);
    }
    const Solver::Attempt at = solver.run(start);
    if (!at.success) continue;
    q = solver.q();
    if (!solver.hasLimits()) {
      phiFromJoints(model, q, tmp);
      jointsFromPhi(model, tmp, q);
      if (!(solver.error(q) <= options.tolerance)) continue;
    }
    if (distinct(q)) out.push_back(q);
  }
  return out;
}

}  // namespace symdock
