#include "planner/bound/goal_projection.hpp"

#include "kinematics/chain.hpp"

#include <algorithm>
#include <cmath>

namespace symdock::lb {

namespace {

/// Solves the symmetric positive (semi)definite m x m system (m = 2 or 3) A y = r by a Cholesky
/// factorisation with a relative diagonal shift; false when it breaks down.
bool solveSmall(int m, double A[3][3], const double r[3], double y[3]) {
  const double shift = 1e-14 * (A[0][0] + A[1][1] + (m == 3 ? A[2][2] : 0.0)) + 1e-300;
  double L[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = A[i][j] + (i == j ? shift : 0.0);
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (!(s > 0.0)) return false;
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  }
  double z[3];
  for (int i = 0; i < m; ++i) {
    double s = r[i];
    for (int k = 0; k < i; ++k) s -= L[i][k] * z[k];
    z[i] = s / L[i][i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = z[i];
    for (int k = i + 1; k < m; ++k) s -= L[k][i] * y[k];
    y[i] = s / L[i][i];
  }
  return true;
}

}  // namespace

int cappedJointBox(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, VecX& lo, VecX& hi) {
  lo = goal.lower;
  hi = goal.upper;
  for (int k = 0; k < model.N; ++k) {
    const double P = kTwoPi / model.c(k);
    const bool inf_lo = std::isinf(lo(k)) && lo(k) < 0.0, inf_hi = std::isinf(hi(k)) && hi(k) > 0.0;
    if (inf_lo && inf_hi) {
      lo(k) = q_start(k) - 0.5 * P;
      hi(k) = q_start(k) + 0.5 * P;
    } else if (inf_hi) {
      hi(k) = std::max(q_start(k), lo(k)) + P;
    } else if (inf_lo) {
      lo(k) = std::min(q_start(k), hi(k)) - P;
    }
    if (!(lo(k) <= hi(k)) || !std::isfinite(lo(k)) || !std::isfinite(hi(k))) return k;
  }
  return -1;
}

GoalProjector::GoalProjector(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi)
    : model_(model), q0_(q0), box_lo_(box_lo), box_hi_(box_hi), data_(model) {
  scale_ = std::abs(model.l_star);
  for (int i = 0; i < model.N; ++i) scale_ += model.l(i) + std::abs(model.Ml(i));
  feas_tol_ = 1e-12 * std::max(1.0, model.total_length);
  x_ = VecX::Zero(model.N);
  step_ = VecX::Zero(model.N);
  pb_lo_ = VecX::Zero(model.N);
  pb_hi_ = VecX::Zero(model.N);
  frozen_.assign(static_cast<std::size_t>(model.N), 0);
}

void GoalProjector::restrictToCube(double d) {
  for (int k = 0; k < model_.N; ++k) {
    pb_lo_(k) = std::max(box_lo_(k), q0_(k) - d);
    pb_hi_(k) = std::min(box_hi_(k), q0_(k) + d);
  }
}

bool GoalProjector::isGoal(const VecX& q, const GoalTarget& goal) {
  const int N = model_.N;
  for (int k = 0; k < N; ++k) {
    if (!(q(k) >= box_lo_(k) && q(k) <= box_hi_(k))) return false;
  }
  forwardKinematics(model_, data_, q);
  if (goal.positionError(data_.p_A) > feas_tol_) return false;
  return !goal.hasAxis() || std::abs(wrapAngle(data_.phi(0) - goal.axis())) <= goal.axisTolerance();
}

bool GoalProjector::project(VecX& x, int max_iterations, const GoalTarget& goal) {
  const int N = model_.N;
  ++projections_;
  for (int k = 0; k < N; ++k) x(k) = std::clamp(x(k), pb_lo_(k), pb_hi_(k));
  const double ss = goal.half().squaredNorm();
  const bool seg = ss > 0.0;
  double tau = 0.0;
  {
    forwardKinematics(model_, data_, x);
    if (seg) tau = std::clamp((data_.p_A - goal.mid()).dot(goal.half()) / ss, -1.0, 1.0);
  }
  double best = kInf;
  int stall = 0;
  for (int it = 0; it <= max_iterations; ++it) {
    computeJacobian(model_, data_, x);
    const Vec2 target = goal.mid() + tau * goal.half();
    Vec2 r = target - data_.p_A;
    if (goal.tolerance() > 0.0) {  // aim just inside the square target + [-e, e]^2
      const double e = (1.0 - 1e-3) * goal.tolerance();
      for (int i = 0; i < 2; ++i) r(i) -= std::clamp(r(i), -e, e);
    }
    double ra = 0.0;
    bool axis_row = false;
    if (goal.hasAxis()) {
      const double w = wrapAngle(data_.phi(0) - goal.axis());
      if (std::abs(w) > goal.axisTolerance()) {
        axis_row = true;
        ra = (w > 0.0 ? 1.0 : -1.0) * (1.0 - 1e-3) * goal.axisTolerance() - w;  // just inside the slab
      }
    }
    const double err = goal.positionError(data_.p_A);
    if (err <= feas_tol_ && !axis_row) return true;
    if (it == max_iterations) break;
    const double merit = std::max(std::abs(r.x()), std::abs(r.y())) + scale_ * std::abs(ra);
    if (merit < 0.5 * best) {
      best = merit;
      stall = 0;
    } else if (++stall > 6) {
      break;
    }
    const int m = axis_row ? 3 : 2;
    const double rhs[3] = {r.x(), r.y(), scale_ * ra};
    std::fill(frozen_.begin(), frozen_.end(), 0);
    bool tau_frozen = !seg;
    double dtau = 0.0;
    bool ok = false;
    for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
      double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      auto add = [&](const double col[3]) {
        for (int i = 0; i < m; ++i) {
          for (int j = 0; j <= i; ++j) A[i][j] += col[i] * col[j];
        }
      };
      for (int k = 0; k < N; ++k) {
        if (frozen_[static_cast<std::size_t>(k)]) continue;
        const double col[3] = {data_.J_v(0, k), data_.J_v(1, k), scale_ * model_.c(k)};
        add(col);
      }
      const double tcol[3] = {-goal.half().x(), -goal.half().y(), 0.0};  // d(endA - target)/d tau
      if (!tau_frozen) add(tcol);
      for (int i = 0; i < m; ++i) {
        for (int j = i + 1; j < m; ++j) A[i][j] = A[j][i];
      }
      double y[3] = {0, 0, 0};
      if (!solveSmall(m, A, rhs, y)) break;
      bool changed = false;
      for (int k = 0; k < N; ++k) {
        if (frozen_[static_cast<std::size_t>(k)]) {
          step_(k) = 0.0;
          continue;
        }
        step_(k) = data_.J_v(0, k) * y[0] + data_.J_v(1, k) * y[1] + (m == 3 ? scale_ * model_.c(k) * y[2] : 0.0);
        if ((x(k) <= pb_lo_(k) && step_(k) < 0.0) || (x(k) >= pb_hi_(k) && step_(k) > 0.0)) {
          frozen_[static_cast<std::size_t>(k)] = 1;
          changed = true;
        }
      }
      dtau = tau_frozen ? 0.0 : tcol[0] * y[0] + tcol[1] * y[1];
      if (!tau_frozen && ((tau <= -1.0 && dtau < 0.0) || (tau >= 1.0 && dtau > 0.0))) {
        tau_frozen = true;
        dtau = 0.0;
        changed = true;
      }
      ok = !changed;
    }
    if (!ok) {  // keep the last step, clamped (all joints may be frozen: give up)
      bool any = false;
      for (int k = 0; k < N; ++k) any = any || !frozen_[static_cast<std::size_t>(k)];
      if (!any) break;
    }
    double big = step_.cwiseAbs().maxCoeff();
    if (!std::isfinite(big) || !std::isfinite(dtau)) break;
    if (!(big > 0.0) && dtau == 0.0) break;
    const double f = big > 0.5 ? 0.5 / big : 1.0;
    for (int k = 0; k < N; ++k) x(k) = std::clamp(x(k) + f * step_(k), pb_lo_(k), pb_hi_(k));
    tau = std::clamp(tau + f * dtau, -1.0, 1.0);
  }
  return false;
}

void GoalProjector::descend(VecX& g, double& f, double relative_gap, const GoalTarget& goal) {
  double kappa = 0.25;
  for (int it = 0; it < 80 && kappa > 0.25 * relative_gap && f > 0.0; ++it) {
    restrictToCube(f * (1.0 - kappa));
    x_ = g;
    if (project(x_, 40, goal) && distance(x_) < f) {
      g = x_;
      f = distance(x_);
      kappa = std::min(0.5, 1.5 * kappa);
    } else {
      kappa *= 0.5;
    }
  }
}

}  // namespace symdock::lb
