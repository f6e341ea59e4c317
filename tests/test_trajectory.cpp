// Exact peaks and time scaling of planner/trajectory.hpp (Trajectory::peaks, timeScaled, peakTorque):
// closed forms of a known cubic, the scaling identities, and peaks between knots against dense sampling.
#include "planner/trajectory.hpp"

#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

using namespace symdock;

namespace {

/// q(t) = c0 + c1 t + c2 t^2 + c3 t^3 sampled (q, qdot, qddot) at `times`: the cubic Hermite spline
/// through these knots is the cubic itself.
Trajectory cubic(const VecX& times, double c0, double c1, double c2, double c3) {
  const Eigen::Index K = times.size();
  MatX q(1, K), qd(1, K), qdd(1, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const double t = times(k);
    q(0, k) = c0 + t * (c1 + t * (c2 + t * c3));
    qd(0, k) = c1 + t * (2 * c2 + 3 * c3 * t);
    qdd(0, k) = 2 * c2 + 6 * c3 * t;
  }
  return Trajectory(times, q, qd, qdd, Interpolation::CubicHermite);
}

/// A seeded N-joint trajectory with uneven knots (values of the size of a plan's).
Trajectory randomTrajectory(Interpolation interp, int N, int K, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX t(K);
  t(0) = 0.0;
  for (int k = 1; k < K; ++k) t(k) = t(k - 1) + 0.1 + 0.05 * (u(gen) + 1.0);
  MatX q(N, K), qd(N, K), qdd(N, K);
  for (int k = 0; k < K; ++k) {
    for (int j = 0; j < N; ++j) {
      q(j, k) = u(gen);
      qd(j, k) = 0.5 * u(gen);
      qdd(j, k) = 0.2 * u(gen);
      // Quadratic: free of trapezoidal defects (q continuous), as a converged trapezoidal solution.
      if (interp == Interpolation::Quadratic && k > 0) q(j, k) = q(j, k - 1) + 0.5 * (t(k) - t(k - 1)) * (qd(j, k - 1) + qd(j, k));
    }
  }
  return Trajectory(t, q, qd, qdd, interp);
}

struct Dense {
  VecX rate, accel, qmin, qmax;
};
/// Dense sampling, `per` points per interval, with the one-sided accelerations at the knots.
Dense denseSample(const Trajectory& tr, int per) {
  const int N = tr.dimension();
  Dense d{VecX::Zero(N), VecX::Zero(N), VecX::Constant(N, 1e300), VecX::Constant(N, -1e300)};
  VecX q(N), v(N), a(N);
  const VecX& t = tr.times();
  for (int k = 0; k + 1 < tr.numKnots(); ++k) {
    for (int i = 0; i <= per; ++i) {
      const double ti = i == per ? std::nextafter(t(k + 1), t(k)) : t(k) + (t(k + 1) - t(k)) * i / per;
      tr.evaluate(ti, q, v, a);
      d.rate = d.rate.cwiseMax(v.cwiseAbs());
      d.accel = d.accel.cwiseMax(a.cwiseAbs());
      d.qmin = d.qmin.cwiseMin(q);
      d.qmax = d.qmax.cwiseMax(q);
    }
  }
  return d;
}

}  // namespace

// q = 0.1 + 0.2 t + 0.6 t^2 - 0.5 t^3 on [0, 1]: qdot = 0.2 + 1.2 t - 1.5 t^2 peaks at t = 0.4
// (qddot = 1.2 - 3 t vanishes) with 0.2 + 0.6^2 / 1.5 = 0.44, above both knot rates (0.2, -0.1);
// |qddot| peaks at t = 1 (1.8); q peaks where qdot = 0, t = (1.2 + sqrt(1.44 + 1.2)) / 3.
TEST(TrajectoryPeaks, KnownCubicOneAndThreeIntervals) {
  for (const VecX& times : {VecX((VecX(2) << 0.0, 1.0).finished()), VecX((VecX(4) << 0.0, 0.25, 0.7, 1.0).finished())}) {
    const Trajectory tr = cubic(times, 0.1, 0.2, 0.6, -0.5);
    const TrajectoryPeaks p = tr.peaks();
    EXPECT_NEAR(p.rate(0), 0.44, 1e-14);
    EXPECT_NEAR(p.rate_time(0), 0.4, 1e-14);
    EXPECT_NEAR(p.accel(0), 1.8, 1e-13);
    EXPECT_DOUBLE_EQ(p.accel_time(0), 1.0);
    const double ts = (1.2 + std::sqrt(1.44 + 1.2)) / 3.0;
    EXPECT_NEAR(p.position_max(0), 0.1 + ts * (0.2 + ts * (0.6 - 0.5 * ts)), 1e-14);
    EXPECT_DOUBLE_EQ(p.position_min(0), 0.1);  // q(0); q(1) = 0.4
    EXPECT_DOUBLE_EQ(p.maxRate(), p.rate(0));
    EXPECT_DOUBLE_EQ(p.maxAccel(), p.accel(0));
  }
}

// One interval with q0 = q1 = 0, qdot0 = qdot1 = v: qddot(0+) = -6 v / h, qddot(h-) = +6 v / h and
// the rate's extremum at the midpoint is v - 6 v / 4 = -v / 2 (|.| below v: the knot is the peak);
// the position extremes are v h / (6 sqrt 3) at s = (3 -+ sqrt 3) / 6.
TEST(TrajectoryPeaks, SymmetricHermiteIntervalClosedForm) {
  const double h = 0.5, v = 0.3;
  const Trajectory tr(VecX((VecX(2) << 0.0, h).finished()), MatX::Zero(1, 2), MatX::Constant(1, 2, v), MatX::Zero(1, 2),
                      Interpolation::CubicHermite);
  const TrajectoryPeaks p = tr.peaks();
  EXPECT_NEAR(p.rate(0), v, 1e-15);
  EXPECT_NEAR(p.accel(0), 6 * v / h, 1e-13);
  EXPECT_NEAR(p.position_max(0), v * h / (6 * std::sqrt(3.0)), 1e-15);
  EXPECT_NEAR(p.position_min(0), -v * h / (6 * std::sqrt(3.0)), 1e-15);
}

// Quadratic interpolation: qdot piecewise linear (peaks at the knots), qddot constant per interval,
// q extreme where qdot crosses 0: q0 + 0.5 qd0 tau, tau = -qd0 / a. Knots (0, 0), (1, 0.1), (3, -0.2)
// with rates 0.4, -0.2, -0.1 (defect-free): the maximum 0.4 * 2/3 / 2 lies inside the first interval.
TEST(TrajectoryPeaks, QuadraticClosedForm) {
  const VecX t = (VecX(3) << 0.0, 1.0, 3.0).finished();
  const MatX q = (MatX(1, 3) << 0.0, 0.1, -0.2).finished();
  const MatX qd = (MatX(1, 3) << 0.4, -0.2, -0.1).finished();
  const Trajectory tr(t, q, qd, MatX::Zero(1, 3), Interpolation::Quadratic);
  const TrajectoryPeaks p = tr.peaks();
  EXPECT_DOUBLE_EQ(p.rate(0), 0.4);
  EXPECT_NEAR(p.accel(0), 0.6, 1e-15);  // (-0.2 - 0.4) / 1 versus (-0.1 + 0.2) / 2
  EXPECT_NEAR(p.position_max(0), 0.5 * 0.4 * (0.4 / 0.6), 1e-15);
  EXPECT_DOUBLE_EQ(p.position_min(0), -0.2);
  const Dense d = denseSample(tr, 20000);
  EXPECT_NEAR(p.position_max(0), d.qmax(0), 1e-8);
  // A remaining trapezoidal defect makes q jump at a knot: the left limit counts too.
  const MatX q_jump = (MatX(1, 3) << 0.0, 0.1, 1.0).finished();
  EXPECT_NEAR(Trajectory(t, q_jump, qd, MatX::Zero(1, 3), Interpolation::Quadratic).peaks().position_min(0), -0.2, 1e-15);
}

// Against dense sampling: the exact peaks bound every sample and are reached (to the sampling
// resolution), and the rate peak lies strictly between knots for some joint.
TEST(TrajectoryPeaks, BetweenKnotsAgainstDenseSampling) {
  for (const Interpolation interp : {Interpolation::CubicHermite, Interpolation::Quadratic}) {
    const Trajectory tr = randomTrajectory(interp, 3, 9, 7);
    const TrajectoryPeaks p = tr.peaks();
    const Dense d = denseSample(tr, 4000);
    for (int j = 0; j < 3; ++j) {
      SCOPED_TRACE(std::string(toString(interp)) + " joint " + std::to_string(j));
      EXPECT_GE(p.rate(j), d.rate(j) - 1e-12);
      EXPECT_LE(p.rate(j), d.rate(j) + 1e-5);
      EXPECT_GE(p.accel(j), d.accel(j) - 1e-12);
      EXPECT_LE(p.accel(j), d.accel(j) + 1e-9);  // the one-sided knot values are sampled
      EXPECT_LE(p.position_min(j), d.qmin(j) + 1e-12);
      EXPECT_GE(p.position_max(j), d.qmax(j) - 1e-12);
      EXPECT_NEAR(p.position_min(j), d.qmin(j), 1e-5);
      EXPECT_NEAR(p.position_max(j), d.qmax(j), 1e-5);
      VecX q(3), v(3), a(3);
      tr.evaluate(p.rate_time(j), q, v, a);
      EXPECT_NEAR(std::abs(v(j)), p.rate(j), 1e-12);
    }
    if (interp == Interpolation::CubicHermite) {
      const double knot_rate = tr.knotVelocities().cwiseAbs().maxCoeff();
      EXPECT_GT(p.maxRate(), knot_rate + 1e-3) << "the seed should put a rate peak between knots";
    }
  }
}

// t -> s t: q_s(s t) = q(t), qdot_s(s t) = qdot(t) / s, qddot_s(s t) = qddot(t) / s^2, and the peaks
// scale alike (positions do not move).
TEST(TrajectoryTimeScaling, Identities) {
  for (const Interpolation interp : {Interpolation::CubicHermite, Interpolation::Quadratic}) {
    const Trajectory tr = randomTrajectory(interp, 2, 6, 3);
    const double s = 1.37;
    const Trajectory sc = tr.timeScaled(s);
    EXPECT_EQ(sc.interpolation(), interp);
    EXPECT_EQ(sc.numKnots(), tr.numKnots());
    EXPECT_NEAR(sc.duration(), s * tr.duration(), 1e-15);
    VecX q(2), v(2), a(2), qs(2), vs(2), as(2);
    for (int i = 0; i <= 200; ++i) {
      const double t = tr.duration() * i / 200.0;
      tr.evaluate(t, q, v, a);
      sc.evaluate(s * t, qs, vs, as);
      EXPECT_LT((qs - q).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((vs - v / s).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((as - a / (s * s)).cwiseAbs().maxCoeff(), 1e-11);
    }
    const TrajectoryPeaks p = tr.peaks(), ps = sc.peaks();
    EXPECT_LT((ps.rate - p.rate / s).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((ps.accel - p.accel / (s * s)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ps.rate_time - s * p.rate_time).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ps.position_max - p.position_max).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((ps.position_min - p.position_min).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_TRUE(sc.knotAccelerations().isApprox(tr.knotAccelerations() / (s * s), 1e-15));
    EXPECT_EQ(tr.timeScaled(1.0).times(), tr.times());  // s = 1 is the identity, exactly
  }
}

TEST(TrajectoryTimeScaling, RejectsSpeedUpAndBadFactors) {
  const Trajectory tr = randomTrajectory(Interpolation::CubicHermite, 1, 3, 1);
  EXPECT_THROW(tr.timeScaled(0.999), std::invalid_argument);
  EXPECT_THROW(tr.timeScaled(std::nan("")), std::invalid_argument);
  EXPECT_THROW(tr.timeScaled(INFINITY), std::invalid_argument);
  EXPECT_THROW(Trajectory().timeScaled(2.0), std::logic_error);
  EXPECT_THROW(Trajectory().peaks(), std::logic_error);
}

// The free-floating torques have no gravity: tau(q, qdot / s, qddot / s^2) = tau / s^2, so the peak
// torque of the retimed trajectory is the peak / s^2 at the same (scaled) sample points.
TEST(TrajectoryTimeScaling, PeakTorqueScalesByInverseSquare) {
  const DockingProblem p = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml");
  const SymmetricDynamics dyn(makeSymmetricModel(p.chain));
  const Trajectory tr = randomTrajectory(Interpolation::CubicHermite, dyn.N, 8, 11);
  const double peak = peakTorque(dyn, tr, 20);
  ASSERT_GT(peak, 0.0);
  for (const double s : {1.0, 1.000573889, 2.5}) {
    EXPECT_NEAR(peakTorque(dyn, tr.timeScaled(s), 20), peak / (s * s), 1e-12 * peak) << s;
  }
  EXPECT_GE(peakTorque(dyn, tr, 200), peak);  // finer sampling finds at least as much
  EXPECT_THROW(peakTorque(dyn, tr, 0), std::invalid_argument);
  EXPECT_EQ(peakTorque(dyn, Trajectory(), 20), 0.0);
}
