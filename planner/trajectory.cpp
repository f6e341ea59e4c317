#include "planner/trajectory.hpp"

#include "dynamics/symmetric_dynamics.hpp"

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

TrajectoryPeaks Trajectory::peaks() const {
  if (empty()) throw std::logic_error("Trajectory::peaks: empty trajectory");
  const Eigen::Index N = q_.rows(), K = times_.size();
  TrajectoryPeaks p;
  p.rate = VecX::Zero(N);
  p.rate_time = VecX::Zero(N);
  p.accel = VecX::Zero(N);
  p.accel_time = VecX::Zero(N);
  p.position_min = q_.rowwise().minCoeff();
  p.position_max = q_.rowwise().maxCoeff();
  auto rate = [&p](Eigen::Index j, double v, double t) {
    if (std::abs(v) > p.rate(j)) p.rate(j) = std::abs(v), p.rate_time(j) = t;
  };
  auto accel = [&p](Eigen::Index j, double a, double t) {
    if (std::abs(a) > p.accel(j)) p.accel(j) = std::abs(a), p.accel_time(j) = t;
  };
  auto position = [&p](Eigen::Index j, double x) {
    p.position_min(j) = std::min(p.position_min(j), x);
    p.position_max(j) = std::max(p.position_max(j), x);
  };
  for (Eigen::Index k = 0; k + 1 < K; ++k) {
    const double t0 = times_(k), h = times_(k + 1) - t0;
    for (Eigen::Index j = 0; j < N; ++j) {
      const double q0 = q_(j, k), q1 = q_(j, k + 1), v0 = qdot_(j, k), v1 = qdot_(j, k + 1);
      rate(j, v0, t0);
      rate(j, v1, times_(k + 1));
      if (interpolation_ == Interpolation::CubicHermite) {
        const double d = q1 - q0;
        const double a0 = 6.0 * d / (h * h) - (4.0 * v0 + 2.0 * v1) / h;   // qddot(t_k+)
        const double a1 = -6.0 * d / (h * h) + (2.0 * v0 + 4.0 * v1) / h;  // qddot(t_k+1-)
        accel(j, a0, t0);
        accel(j, a1, times_(k + 1));
        // qdot(s) = v0 + a0 h s + (a1 - a0) h s^2 / 2: its extremum where qddot vanishes.
        if ((a0 > 0.0 && a1 < 0.0) || (a0 < 0.0 && a1 > 0.0)) {
          const double s = a0 / (a0 - a1);
          rate(j, v0 + h * s * (a0 + 0.5 * (a1 - a0) * s), t0 + s * h);
        }
        // q(s) = q0 + v0 h s + a0 h^2 s^2 / 2 + (a1 - a0) h^2 s^3 / 6: extremes where qdot(s) = 0,
        // A s^2 + B s + C = 0 with A = (a1 - a0) h / 2, B = a0 h, C = v0.
        const double A = 0.5 * (a1 - a0) * h, B = a0 * h, C = v0;
        auto at = [&](double s) {
          if (s > 0.0 && s < 1.0) position(j, q0 + h * s * (v0 + h * s * (0.5 * a0 + (a1 - a0) * s / 6.0)));
        };
        if (A == 0.0) {
          if (B != 0.0) at(-C / B);
        } else {
          const double disc = B * B - 4.0 * A * C;
          if (disc >= 0.0) {
            const double r = -0.5 * (B + std::copysign(std::sqrt(disc), B));  // no cancellation
            if (r != 0.0) {
              at(r / A);
              at(C / r);
            } else {
              at(0.0);
            }
          }
        }
      } else {
        const double a = (v1 - v0) / h;
        accel(j, a, t0);
        position(j, q0 + 0.5 * h * (v0 + v1));  // the left limit at t_k+1 (q_k+1 unless a defect remains)
        if (a != 0.0) {
          const double tau = -v0 / a;
          if (tau > 0.0 && tau < h) position(j, q0 + 0.5 * v0 * tau);
        }
      }
    }
  }
  return p;
}

Trajectory Trajectory::timeScaled(double s) const {
  if (empty()) throw std::logic_error("Trajectory::timeScaled: empty trajectory");
  if (!(s >= 1.0) || !std::isfinite(s)) {
    throw std::invalid_argument("Trajectory::timeScaled: the factor must be finite and >= 1, got " + std::to_string(s));
  }
  return Trajectory(times_ * s, q_, qdot_ / s, qddot_ / (s * s), interpolation_);
}

double peakTorque(const SymmetricDynamics& dynamics, const Trajectory& trajectory, int samples_per_interval) {
  if (trajectory.empty()) return 0.0;
  if (samples_per_interval < 1) throw std::invalid_argument("peakTorque: samples_per_interval must be >= 1");
  const int N = trajectory.dimension();
  checkSize("peakTorque: trajectory dimension", N, dynamics.N);
  SymmetricDynamicsData data(dynamics);
  VecX q(N), qd(N), qdd(N), tau(N);
  double peak = 0.0;
  const VecX& t = trajectory.times();
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k) {
    for (int i = 0; i <= samples_per_interval; ++i) {
      trajectory.evaluate(t(k) + (t(k + 1) - t(k)) * i / samples_per_interval, q, qd, qdd);
      symmetricTorques(dynamics, data, q, qd, qdd, tau);
      peak = std::max(peak, data.tau_full.cwiseAbs().maxCoeff());
    }
  }
  return peak;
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
