#include "planner/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace symdock {

const char* toString(Interpolation i) { return i == Interpolation::CubicHermite ? "cubic-hermite" : "quadratic"; }

Trajectory::Trajectory(VecX times, MatX q, MatX qdot, MatX qddot, Interpolation interpolation)
    : times_(std::move(times)), q_(std::move(q)), qdot_(std::move(qdot)), qddot_(std::move(qddot)),
      interpolation_(interpolation) {
  const Eigen::Index K = times_.size();
  if (K < 2) throw std::invalid_argument("Trajectory: needs at least 2 knots, got " + std::to_string(K));
  checkSize("Trajectory: q columns", q_.cols(), K);
  checkSize("Trajectory: qdot columns", qdot_.cols(), K);
  checkSize("Trajectory: qddot columns", qddot_.cols(), K);
  checkSize("Trajectory: qdot rows", qdot_.rows(), q_.rows());
  checkSize("Trajectory: qddot rows", qddot_.rows(), q_.rows());
  if (q_.rows() < 1) throw std::invalid_argument("Trajectory: dimension must be >= 1");
  if (times_(0) != 0.0) throw std::invalid_argument("Trajectory: times(0) must be 0");
  for (Eigen::Index k = 1; k < K; ++k) {
    if (!(times_(k) > times_(k - 1))) throw std::invalid_argument("Trajectory: times must be strictly increasing");
  }
}

void Trajectory::evaluate(double t, RefVec q, RefVec qdot, RefVec qddot) const {
  if (empty()) throw std::logic_error("Trajectory::evaluate: empty trajectory");
  const Eigen::Index N = q_.rows();
  checkSize("Trajectory::evaluate: q", q.size(), N);
  checkSize("Trajectory::evaluate: qdot", qdot.size(), N);
  checkSize("Trajectory::evaluate: qddot", qddot.size(), N);
  const Eigen::Index K = times_.size();
  t = std::clamp(t, 0.0, times_(K - 1));
  // Interval k with times(k) <= t <= times(k+1).
  const double* begin = times_.data();
  Eigen::Index k = static_cast<Eigen::Index>(std::upper_bound(begin, begin + K, t) - begin) - 1;
  k = std::clamp<Eigen::Index>(k, 0, K - 2);
  const double h = times_(k + 1) - times_(k);
  const double tau = t - times_(k);
  if (interpolation_ == Interpolation::CubicHermite) {
    const double s = tau / h, s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    const double d00 = (6 * s2 - 6 * s) / h, d10 = 3 * s2 - 4 * s + 1, d01 = (-6 * s2 + 6 * s) / h, d11 = 3 * s2 - 2 * s;
    const double e00 = (12 * s - 6) / (h * h), e10 = (6 * s - 4) / h, e01 = (-12 * s + 6) / (h * h), e11 = (6 * s - 2) / h;
    for (Eigen::Index j = 0; j < N; ++j) {
      const double q0 = q_(j, k), q1 = q_(j, k + 1), v0 = qdot_(j, k) * h, v1 = qdot_(j, k + 1) * h;
      q(j) = h00 * q0 + h10 * v0 + h01 * q1 + h11 * v1;
      qdot(j) = d00 * q0 + d10 * qdot_(j, k) + d01 * q1 + d11 * qdot_(j, k + 1);
      qddot(j) = e00 * q0 + e10 * qdot_(j, k) + e01 * q1 + e11 * qdot_(j, k + 1);
    }
  } else {
    for (Eigen::Index j = 0; j < N; ++j) {
      const double a = (qdot_(j, k + 1) - qdot_(j, k)) / h;
      q(j) = q_(j, k) + qdot_(j, k) * tau + 0.5 * a * tau * tau;
      qdot(j) = qdot_(j, k) + a * tau;
      qddot(j) = a;
    }
  }
}

VecX Trajectory::position(double t) const {
  VecX q(dimension()), v(dimension()), a(dimension());
  evaluate(t, q, v, a);
  return q;
}
VecX Trajectory::velocity(double t) const {
  VecX q(dimension()), v(dimension()), a(dimension());
  evaluate(t, q, v, a);
  return v;
}
VecX Trajectory::acceleration(double t) const {
  VecX q(dimension()), v(dimension()), a(dimension());
  evaluate(t, q, v, a);
  return a;
}

// --------------------------------------------------------------------------------------------
PathProfile::PathProfile(const std::vector<VecX>& waypoints, const VecX& max_rate, const VecX& max_accel) {
  if (waypoints.empty()) throw std::invalid_argument("PathProfile: empty waypoint path");
  const Eigen::Index N = waypoints.front().size();
  if (N < 1) throw std::invalid_argument("PathProfile: waypoints must have size >= 1");
  checkSize("PathProfile: max_rate", max_rate.size(), N);
  checkSize("PathProfile: max_accel", max_accel.size(), N);
  if (!((max_rate.array() > 0).all() && (max_accel.array() > 0).all() && max_rate.allFinite() &&
        max_accel.allFinite())) {
    throw std::invalid_argument("PathProfile: rate and acceleration limits must be finite and > 0");
  }
  for (const VecX& w : waypoints) {
    checkSize("PathProfile: waypoint", w.size(), N);
    if (!w.allFinite()) throw std::invalid_argument("PathProfile: non-finite waypoint");
    if (points_.empty() || (w - points_.back()).norm() > 0.0) points_.push_back(w);
  }
  cum_ = VecX::Zero(static_cast<Eigen::Index>(points_.size()));
  v_s_ = std::numeric_limits<double>::infinity();
  a_s_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const VecX d = points_[i] - points_[i - 1];
    const double len = d.norm();
    cum_(static_cast<Eigen::Index>(i)) = cum_(static_cast<Eigen::Index>(i - 1)) + len;
    for (Eigen::Index j = 0; j < N; ++j) {
      const double dj = std::abs(d(j)) / len;
      if (dj > 0.0) {
        v_s_ = std::min(v_s_, max_rate(j) / dj);
        a_s_ = std::min(a_s_, max_accel(j) / dj);
      }
    }
  }
  length_ = cum_(cum_.size() - 1);
  if (length_ == 0.0) {
    v_s_ = a_s_ = 0.0;
    return;
  }
  // Rest-to-rest trapezoid along s.
  if (v_s_ * v_s_ / a_s_ >= length_) {  // triangular
    v_peak_ = std::sqrt(a_s_ * length_);
    t_acc_ = v_peak_ / a_s_;
    t_cruise_ = 0.0;
  } else {
    v_peak_ = v_s_;
    t_acc_ = v_s_ / a_s_;
    t_cruise_ = (length_ - v_s_ * v_s_ / a_s_) / v_s_;
  }
  duration_ = 2.0 * t_acc_ + t_cruise_;
}

void PathProfile::pathAt(double s, double sdot, double sddot, RefVec q, RefVec qdot, RefVec qddot) const {
  const Eigen::Index m = cum_.size();
  if (m == 1) {
    q = points_.front();
    qdot.setZero();
    qddot.setZero();
    return;
  }
  const double* begin = cum_.data();
  Eigen::Index i = static_cast<Eigen::Index>(std::upper_bound(begin, begin + m, s) - begin) - 1;
  i = std::clamp<Eigen::Index>(i, 0, m - 2);
  const VecX& a = points_[static_cast<std::size_t>(i)];
  const VecX& b = points_[static_cast<std::size_t>(i + 1)];
  const double len = cum_(i + 1) - cum_(i);
  const double r = (s - cum_(i)) / len;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double dj = (b(j) - a(j)) / len;
    q(j) = a(j) + r * (b(j) - a(j));
    qdot(j) = dj * sdot;
    qddot(j) = dj * sddot;
  }
}

void PathProfile::evaluate(double t, RefVec q, RefVec qdot, RefVec qddot) const {
  const Eigen::Index N = points_.front().size();
  checkSize("PathProfile::evaluate: q", q.size(), N);
  checkSize("PathProfile::evaluate: qdot", qdot.size(), N);
  checkSize("PathProfile::evaluate: qddot", qddot.size(), N);
  if (length_ == 0.0) {
    pathAt(0.0, 0.0, 0.0, q, qdot, qddot);
    return;
  }
  t = std::clamp(t, 0.0, duration_);
  double s, sdot, sddot;
  if (t < t_acc_) {
    s = 0.5 * a_s_ * t * t;
    sdot = a_s_ * t;
    sddot = a_s_;
  } else if (t <= t_acc_ + t_cruise_) {
    s = 0.5 * a_s_ * t_acc_ * t_acc_ + v_peak_ * (t - t_acc_);
    sdot = v_peak_;
    sddot = 0.0;
  } else {
    const double tr = duration_ - t;  // time remaining
    s = length_ - 0.5 * a_s_ * tr * tr;
    sdot = a_s_ * tr;
    sddot = -a_s_;
  }
  pathAt(std::clamp(s, 0.0, length_), sdot, sddot, q, qdot, qddot);
}

Trajectory PathProfile::sample(int knots, double min_duration) const {
  if (knots < 2) throw std::invalid_argument("PathProfile::sample: knots must be >= 2");
  const Eigen::Index N = points_.front().size();
  const double T = duration_ > 0.0 ? duration_ : min_duration;
  VecX times(knots);
  MatX q(N, knots), qd(N, knots), qdd(N, knots);
  for (int k = 0; k < knots; ++k) {
    times(k) = (k == knots - 1) ? T : T * static_cast<double>(k) / (knots - 1);
    evaluate(times(k), q.col(k), qd.col(k), qdd.col(k));
  }
  return Trajectory(std::move(times), std::move(q), std::move(qd), std::move(qdd), Interpolation::CubicHermite);
}

double minimumJointTime(double D, double v, double a, double v_final) {
  if (!(D >= 0.0) || !(v > 0.0) || !(a > 0.0) || !(v_final >= 0.0) || !std::isfinite(D) || !std::isfinite(v) ||
      !std::isfinite(a)) {
    throw std::invalid_argument("minimumJointTime: need D >= 0, v > 0, a > 0, v_final >= 0 (finite)");
  }
  const double vf = std::min(v_final, v);
  if (D <= vf * vf / (2.0 * a)) return std::sqrt(2.0 * D / a);
  const double vp = std::sqrt(a * D + 0.5 * vf * vf);
  if (vp <= v) return (2.0 * vp - vf) / a;
  return (2.0 * v - vf) / a + (D - (2.0 * v * v - vf * vf) / (2.0 * a)) / v;
}

}  // namespace symdock
