// Sensor errors of the closed loops: the encoder bias b (the controllers read theta + b,
// the truth stays theta) and the per-sample sampling-time jitter (hold k = dT (1 + x_k)), in the
// problem file (control.encoder_bias_deg, control.sampling_jitter), the resolved-rate controller
// (simulateDocking, docs/physics.md §8) and the plan's tracker (validatePlan, docs/physics.md §12).
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/plan.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"
#include "problems/sampling_jitter.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

using namespace symdock;

namespace {


/// A bias of the Table 1 structure's three joints [rad] from degrees.
VecX degrees(double a, double b, double c) {
  VecX v(3);
  v << a, b, c;
  return v * kDegToRad;
}

/// The Table 1 problem file's text; its `control:` section is the last one, so appending
/// "  key: value\n" lines adds control fields.
std::string table1Text() {
  std::ifstream in(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

DockingProblem table1(const std::string& control_lines = "") {
  return parseProblem(table1Text() + control_lines, "inline.yaml");
}

/// Asserts a one-line ProblemError "inline.yaml: <field>: ..." for the Table 1 file plus `control_lines`.
void expectError(const std::string& control_lines, const std::string& field) {
  try {
    table1(control_lines);
    ADD_FAILURE() << "accepted: " << control_lines;
  } catch (const ProblemError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("inline.yaml: " + field + ": ", 0), 0u) << what;
  }
}

/// The Table 1 plan (time objective), planned once.
const Trajectory& table1Plan() {
  static const Trajectory traj = [] {
    PlanOptions po;
    po.compare_resolved_rate = false;
    const PlanResult r = plan(table1(), po);
    if (r.status != PlanStatus::Planned) throw std::runtime_error("the Table 1 plan failed: " + r.message);
    return r.optimization->trajectory;
  }();
  return traj;
}

DockingResult fly(const DockingProblem& p, ControllerKind kind = ControllerKind::Symmetric) {
  DockingTask task = dockingTask(p);
  ControllerOptions c;
  c.kind = kind;
  return simulateDocking(p.chain, c, task);
}

/// The command of the first hold (trace entry 1 holds the command of the interval ending there).
const VecX& firstCommand(const DockingResult& r) { return r.trace.command.at(1); }

void expectSameFlight(const DockingResult& a, const DockingResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.final_error, b.final_error);
  ASSERT_EQ(a.sample_log.size(), b.sample_log.size());
  for (std::size_t k = 0; k < a.sample_log.size(); ++k) {
    EXPECT_EQ(a.sample_log[k].t, b.sample_log[k].t) << k;
    EXPECT_EQ(a.sample_log[k].hold, b.sample_log[k].hold) << k;
    EXPECT_EQ(a.sample_log[k].end_a, b.sample_log[k].end_a) << k;
    EXPECT_EQ(a.sample_log[k].achieved_velocity, b.sample_log[k].achieved_velocity) << k;
  }
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace.psi[i], b.trace.psi[i]) << i;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The jitter sequence

TEST(SamplingJitter, FactorsAreBoundedSeededAndExactlyOneWithoutJitter) {
  JitterSequence none(JitterOptions{0.0, 7});
  for (int k = 0; k < 100; ++k) EXPECT_EQ(none.next(), 1.0);
  const JitterOptions o{0.2, 7};
  JitterSequence a(o), b(o), c(JitterOptions{0.2, 8});
  double lo = 2.0, hi = 0.0, sum = 0.0;
  bool differs = false;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());  // same seed, same sequence
    differs = differs || x != c.next();
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  EXPECT_TRUE(differs);
  EXPECT_GE(lo, 0.8);
  EXPECT_LE(hi, 1.2);
  EXPECT_LT(lo, 0.81);  // U(-0.2, 0.2) fills its interval
  EXPECT_GT(hi, 1.19);
  EXPECT_NEAR(sum / n, 1.0, 4.0 * 0.2 / std::sqrt(3.0 * n));  // mean 1, std w / sqrt(3)
  EXPECT_TRUE((JitterOptions{0.5, 1}.valid()));
  EXPECT_FALSE((JitterOptions{0.51, 1}.valid()));
  EXPECT_FALSE((JitterOptions{-0.1, 1}.valid()));
  EXPECT_FALSE((JitterOptions{std::nan(""), 1}.valid()));
}

// ---------------------------------------------------------------------------------------------
// Problem files

TEST(SensorErrorFields, DefaultsAndSpellings) {
  const DockingProblem p = table1();
  EXPECT_EQ(p.control.encoder_bias.size(), 0);
  EXPECT_EQ(p.control.sampling_jitter.half_width, 0.0);
  EXPECT_EQ(p.control.sampling_jitter.seed, 1u);
  const DockingTask none = dockingTask(p);
  EXPECT_EQ(none.encoder_bias.size(), 0);
  EXPECT_FALSE(none.sampling_jitter.active());

  const DockingProblem scalar = table1("  encoder_bias_deg: 0.5\n  sampling_jitter: {half_width: 0.1, seed: 42}\n");
  ASSERT_EQ(scalar.control.encoder_bias.size(), 3);
  for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(scalar.control.encoder_bias(j), 0.5 * kDegToRad);
  EXPECT_EQ(scalar.control.sampling_jitter.half_width, 0.1);
  EXPECT_EQ(scalar.control.sampling_jitter.seed, 42u);
  const DockingTask task = dockingTask(scalar);
  EXPECT_EQ(task.encoder_bias, scalar.control.encoder_bias);
  EXPECT_EQ(task.sampling_jitter.half_width, 0.1);
  EXPECT_EQ(task.sampling_jitter.seed, 42u);

  const DockingProblem list = table1("  encoder_bias_deg: [0.1, -0.2, 10]\n  sampling_jitter: {half_width: 0.5}\n");
  ASSERT_EQ(list.control.encoder_bias.size(), 3);
  EXPECT_DOUBLE_EQ(list.control.encoder_bias(1), -0.2 * kDegToRad);
  EXPECT_DOUBLE_EQ(list.control.encoder_bias(2), 10.0 * kDegToRad);
  EXPECT_EQ(list.control.sampling_jitter.seed, 1u);
}

TEST(SensorErrorFields, BadValuesNameTheField) {
  expectError("  encoder_bias_deg: [0.1, 0.2]\n", "control.encoder_bias_deg");                   // n - 1 = 3 values
  expectError("  encoder_bias_deg: [0.1, 0.2, 0.3, 0.4]\n", "control.encoder_bias_deg");
  expectError("  encoder_bias_deg: []\n", "control.encoder_bias_deg");
  expectError("  encoder_bias_deg: [0.1, .nan, 0.2]\n", "control.encoder_bias_deg[1]");
  expectError("  encoder_bias_deg: [0.1, 0.2, -10.5]\n", "control.encoder_bias_deg[2]");      // beyond +-10 deg
  expectError("  encoder_bias_deg: .inf\n", "control.encoder_bias_deg[0]");
  expectError("  encoder_bias_deg: \"small\"\n", "control.encoder_bias_deg");
  expectError("  encoder_bias_deg: {a: 1}\n", "control.encoder_bias_deg");
  expectError("  sampling_jitter: {half_width: 0.6}\n", "control.sampling_jitter.half_width");
  expectError("  sampling_jitter: {half_width: -0.01}\n", "control.sampling_jitter.half_width");
  expectError("  sampling_jitter: {half_width: .nan}\n", "control.sampling_jitter.half_width");
  expectError("  sampling_jitter: {seed: -1}\n", "control.sampling_jitter.seed");
  expectError("  sampling_jitter: {width: 0.1}\n", "control.sampling_jitter.width");
  expectError("  sampling_jitter: 0.1\n", "control.sampling_jitter");
  expectError("  encoder_bias: 0.1\n", "control.encoder_bias");  // the file field is in degrees
  // The time limit's sample cap counts the shortest hold dT (1 - w): 1e6 samples of 1 ms are 1000 s.
  const std::string fast = "  time_limit: 1000\n";
  std::string text = table1Text();
  text.replace(text.find("sampling_time: 0.4"), 18, "sampling_time: 0.001");
  EXPECT_NO_THROW(parseProblem(text + fast, "inline.yaml"));
  try {
    parseProblem(text + fast + "  sampling_jitter: {half_width: 0.5}\n", "inline.yaml");
    ADD_FAILURE() << "a time limit of 2e6 shortest holds was accepted";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "control.time_limit") << e.what();
    EXPECT_NE(std::string(e.what()).find("shortest hold"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The resolved-rate controller (simulateDocking)

TEST(SensorErrorsControl, ZeroBiasAndZeroJitterAreTheFlightWithoutThem) {
  const DockingProblem base = table1();
  const DockingProblem zero = table1("  encoder_bias_deg: 0\n  sampling_jitter: {half_width: 0, seed: 9}\n");
  for (ControllerKind kind : {ControllerKind::Symmetric, ControllerKind::Conventional}) {
    const DockingResult a = fly(base, kind), b = fly(zero, kind);
    EXPECT_EQ(a.status, DockingStatus::Captured);
    expectSameFlight(a, b);
    for (const DockingSample& s : a.sample_log) EXPECT_EQ(s.hold_factor, 1.0);
  }
}

TEST(SensorErrorsControl, TheControllerStepsOnTheBiasedEncoderAngles) {
  DockingProblem p = table1();
  p.control.encoder_bias = degrees(0.3, -0.2, 0.5);
  for (ControllerKind kind : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    SCOPED_TRACE(toString(kind));
    const DockingResult r = fly(p, kind);
    EXPECT_EQ(r.status, DockingStatus::Captured) << r.message;  // a small bias: still docks
    EXPECT_LT(r.final_error, p.control.capture_tolerance);
    // The first command is the controller's step on theta(0) + b and the true (noise-free) points.
    ControllerOptions c;
    c.kind = kind;
    DockingController ctl(p.chain, c);
    const VecX theta0 = r.trace.theta.front();
    const Vec2 u = r.sample_log.front().wanted_velocity;
    VecX biased(3), unbiased(3);
    ctl.step(r.trace.points.front(), theta0 + p.control.encoder_bias, u, biased);
    ctl.step(r.trace.points.front(), theta0, u, unbiased);
    EXPECT_LT((firstCommand(r) - biased).norm(), 1e-12 * biased.norm());
    EXPECT_GT((firstCommand(r) - unbiased).norm(), 1e-2 * p.control.encoder_bias.norm() * unbiased.norm());
    // The truth is unbiased: the trace starts at the problem's initial joints.
    EXPECT_LT((theta0 - p.initial.joints).norm(), 1e-12);
  }
}

// The symmetric controller reads the encoders only through q = symmetricJoints(theta + b), the
// average of mirrored joints: its estimate is off by the mean of the mirrored biases, exactly. A bias
// with the same mirrored means flies the same (up to rounding in the average), an antisymmetric
// bias is invisible to it, while the conventional controller (psi from every encoder) sees it.
TEST(SensorErrorsControl, TheSymmetricEstimateIsOffByTheMeanOfTheMirroredBiases) {
  DockingProblem p = table1(), same_mean = table1(), anti = table1(), none = table1();
  p.control.encoder_bias = degrees(3.0, 2.0, -1.0);          // mirrored mean (3 - 1) / 2 = 1 deg
  same_mean.control.encoder_bias = degrees(1.0, 2.0, 1.0);   // the same means
  anti.control.encoder_bias = degrees(2.0, 0.0, -2.0);       // mean 0: q exactly the truth
  const DockingResult a = fly(p), b = fly(same_mean), c = fly(anti), d = fly(none);
  for (const DockingResult* r : {&a, &b, &c, &d}) EXPECT_EQ(r->status, DockingStatus::Captured) << r->message;
  auto close = [](const DockingResult& x, const DockingResult& y, double tol) {
    if (x.sample_log.size() != y.sample_log.size()) return false;
    for (std::size_t k = 0; k < x.sample_log.size(); ++k) {
      if ((x.sample_log[k].end_a - y.sample_log[k].end_a).norm() > tol) return false;
    }
    return (firstCommand(x) - firstCommand(y)).norm() <= tol;
  };
  EXPECT_TRUE(close(a, b, 1e-10));
  EXPECT_TRUE(close(c, d, 1e-10));
  EXPECT_FALSE(close(a, d, 1e-6));  // a mirrored mean of 1 deg does reach the controller
  // The conventional controller takes psi_2..psi_n from every encoder: the antisymmetric bias moves it.
  EXPECT_GT((firstCommand(fly(anti, ControllerKind::Conventional)) - firstCommand(fly(none, ControllerKind::Conventional))).norm(),
            1e-3 * firstCommand(d).norm());
}

// A large bias makes the controller invert J_v at the wrong posture q + db (db the mirrored means):
// the end A velocity it achieves is J_v(q) J_v(q + db)^-1 v_F instead of v_F. The symmetric model
// predicts the speed change of the first hold (the true chain's asymmetry cancels in the ratio to
// the unbiased flight), and its sign predicts whether the flight runs faster (shorter docking time,
// speed ratio up) or slower. Table 1 from its initial posture: +10 deg on every joint speeds it up,
// -10 deg slows it down.
TEST(SensorErrorsControl, ALargeBiasChangesTheSpeedAsTheModelPredicts) {
  const DockingProblem none = table1();
  const DockingResult d = fly(none);
  const SymmetricModel model = makeSymmetricModel(none.chain);
  SymmetricData data(model);
  const DockingSample& s0 = d.sample_log.front();
  VecX q(2), qb(2);
  symmetricJoints(4, none.initial.joints, q);
  const Vec2 v_F = rotation(modelFrameAngle(none.chain, d.trace.points.front(), q)).transpose() * s0.wanted_velocity;
  computeJacobian(model, data, q);
  const Eigen::Matrix2d J = data.J_v;
  int faster = 0, slower = 0;
  for (double b : {10.0, -10.0}) {
    SCOPED_TRACE(b);
    DockingProblem p = table1();
    p.control.encoder_bias = degrees(b, b, b);
    const DockingResult r = fly(p);
    ASSERT_EQ(r.status, DockingStatus::Captured) << r.message;
    symmetricJoints(4, none.initial.joints + p.control.encoder_bias, qb);
    computeJacobian(model, data, qb);
    const double predicted = (J * Eigen::Matrix2d(data.J_v).inverse() * v_F).norm() / v_F.norm();
    const double measured = r.sample_log.front().achieved_velocity.norm() / s0.achieved_velocity.norm();
    // Measured 1.0869 for +10 deg (predicted 1.0798), 0.9758 for -10 deg (predicted 0.9819).
    EXPECT_NEAR(measured, predicted, 0.01);
    EXPECT_GT(std::abs(predicted - 1.0), 0.015);  // beyond the prediction's tolerance: the sign is certain
    if (predicted > 1.0) {
      ++faster;
      EXPECT_GT(r.speed_ratio.mean, d.speed_ratio.mean + 0.02);
      EXPECT_LT(r.time, d.time);
    } else {
      ++slower;
      EXPECT_LT(r.speed_ratio.mean, d.speed_ratio.mean - 0.02);
      EXPECT_GT(r.time, d.time);
    }
  }
  EXPECT_EQ(faster, 1);
  EXPECT_EQ(slower, 1);
}

TEST(SensorErrorsControl, JitteredHoldsAreBoundedSeededAndEndAtTheTimeLimit) {
  DockingProblem p = table1();
  const double dT = p.control.sampling_time, w = 0.2;
  p.control.sampling_jitter = JitterOptions{w, 3};
  const DockingResult a = fly(p), b = fly(p);
  EXPECT_EQ(a.status, DockingStatus::Captured) << a.message;
  expectSameFlight(a, b);  // same seed, same flight
  double lo = 1e9, hi = 0.0;
  for (std::size_t k = 0; k + 1 < a.sample_log.size(); ++k) {
    const DockingSample& s = a.sample_log[k];
    EXPECT_EQ(s.hold, dT * s.hold_factor) << k;
    EXPECT_GE(s.hold, dT * (1.0 - w)) << k;
    EXPECT_LE(s.hold, dT * (1.0 + w)) << k;
    EXPECT_NEAR(a.sample_log[k + 1].t, s.t + s.hold, 1e-12) << k;  // the next sample ends the hold
    lo = std::min(lo, s.hold);
    hi = std::max(hi, s.hold);
  }
  EXPECT_GT(hi - lo, 0.1 * dT);  // not all equal
  EXPECT_GT(a.speed_ratio.count, 5);  // the jittered full steps still count
  EXPECT_NEAR(a.speed_ratio.mean, 0.97, 0.03);
  p.control.sampling_jitter.seed = 4;
  const DockingResult c = fly(p);
  bool differs = false;
  for (std::size_t k = 0; k + 1 < std::min(a.sample_log.size(), c.sample_log.size()); ++k) {
    differs = differs || a.sample_log[k].hold != c.sample_log[k].hold;
  }
  EXPECT_TRUE(differs);

  // A time limit before capture: the last hold is cut so that the last sample is at the limit.
  p.control.time_limit = 3.0;
  const DockingResult t = fly(p);
  ASSERT_EQ(t.status, DockingStatus::Timeout) << t.message;
  ASSERT_GE(t.sample_log.size(), 3u);
  EXPECT_NEAR(t.sample_log.back().t, 3.0, 1e-9);
  EXPECT_NEAR(t.time, 3.0, 1e-9);
  double total = 0.0;
  for (const DockingSample& s : t.sample_log) {
    EXPECT_LE(s.hold, dT * s.hold_factor + 1e-15);
    total += s.hold;
  }
  EXPECT_NEAR(total, 3.0, 1e-9);
  const DockingSample& cut = t.sample_log[t.sample_log.size() - 2];
  EXPECT_LE(cut.hold, dT * cut.hold_factor);
  EXPECT_THROW(
      {
        DockingTask task = dockingTask(p);
        task.sampling_jitter.half_width = 0.7;
        simulateDocking(p.chain, ControllerOptions{}, task);
      },
      std::invalid_argument);
  EXPECT_THROW(
      {
        DockingTask task = dockingTask(p);
        task.encoder_bias = VecX::Zero(2);
        simulateDocking(p.chain, ControllerOptions{}, task);
      },
      std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The plan's tracker (validatePlan)

TEST(SensorErrorsTracker, ZeroFieldsAreTheFlightWithoutThem) {
  const Trajectory& traj = table1Plan();
  const ValidationResult a = validatePlan(table1(), traj);
  const ValidationResult b = validatePlan(table1("  encoder_bias_deg: [0, 0, 0]\n  sampling_jitter: {seed: 5}\n"), traj);
  EXPECT_EQ(a.status, DockingStatus::Captured) << a.message;
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.final_error, b.final_error);
  EXPECT_EQ(a.normal_speed, b.normal_speed);
  EXPECT_EQ(a.impulse, b.impulse);
  EXPECT_EQ(a.min_clearance, b.min_clearance);
  EXPECT_EQ(a.max_tracking_error, b.max_tracking_error);
  EXPECT_EQ(a.sample_t, b.sample_t);
  EXPECT_EQ(a.end_a, b.end_a);
  // Without jitter the samples are dT apart, the last at T.
  const double dT = table1().control.sampling_time, T = traj.duration();
  ASSERT_GE(a.sample_t.size(), 3u);
  for (std::size_t k = 0; k + 2 < a.sample_t.size(); ++k) EXPECT_NEAR(a.sample_t[k + 1] - a.sample_t[k], dT, 1e-12) << k;
  EXPECT_NEAR(a.sample_t.back(), T, 1e-9);
  EXPECT_EQ(static_cast<int>(a.sample_t.size()), a.samples);
}

TEST(SensorErrorsTracker, JitterKeepsTheSampleAtT) {
  const Trajectory& traj = table1Plan();
  const double T = traj.duration();
  DockingProblem p = table1();
  const double dT = p.control.sampling_time, w = 0.3;
  const ValidationResult nominal = validatePlan(p, traj);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(seed);
    p.control.sampling_jitter = JitterOptions{w, seed};
    const ValidationResult v = validatePlan(p, traj), again = validatePlan(p, traj);
    EXPECT_EQ(v.sample_t, again.sample_t);
    EXPECT_EQ(v.end_a, again.end_a);
    EXPECT_EQ(v.status, DockingStatus::Captured) << v.message;
    EXPECT_NEAR(v.time, T, 1e-9);  // captured at the sample at T, as without jitter
    ASSERT_GE(v.sample_t.size(), 3u);
    EXPECT_NEAR(v.sample_t.back(), T, 1e-9);
    EXPECT_NE(v.sample_t, nominal.sample_t);
    double lo = 1e9, hi = 0.0;
    for (std::size_t k = 0; k + 1 < v.sample_t.size(); ++k) {
      const double h = v.sample_t[k + 1] - v.sample_t[k];
      EXPECT_LE(h, dT * (1.0 + w) + 1e-3 * dT + 1e-12) << k;  // a remainder below 1e-3 dT joins the last hold
      if (k + 2 < v.sample_t.size()) {
        EXPECT_GE(h, dT * (1.0 - w) - 1e-12) << k;  // not the last, cut at T
      }
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    EXPECT_GT(hi - lo, 0.05 * dT);
    // The docking itself barely changes: the contact is the plan's, the feedback corrects the rest.
    EXPECT_LT(v.final_error, p.control.capture_tolerance);
    EXPECT_NEAR(v.normal_speed, nominal.normal_speed, 2e-3);
  }
  p.control.sampling_jitter = JitterOptions{w, 1};
  const ValidationResult s1 = validatePlan(p, traj);
  p.control.sampling_jitter = JitterOptions{w, 2};
  EXPECT_NE(s1.sample_t, validatePlan(p, traj).sample_t);
}

TEST(SensorErrorsTracker, TheTrackerReadsTheBiasedEncoders) {
  const Trajectory& traj = table1Plan();
  DockingProblem none = table1(), p = table1(), same_mean = table1();
  p.control.encoder_bias = degrees(3.0, 2.0, -1.0);
  same_mean.control.encoder_bias = degrees(1.0, 2.0, 1.0);
  const ValidationResult a = validatePlan(none, traj), b = validatePlan(p, traj), c = validatePlan(same_mean, traj);
  for (const ValidationResult* v : {&a, &b, &c}) EXPECT_EQ(v->status, DockingStatus::Captured) << v->message;
  // The bias reaches the feedback (q = symmetricJoints(theta + b)): the flight differs ...
  ASSERT_EQ(a.end_a.size(), b.end_a.size());
  double diff = 0.0, diff_same = 0.0;
  for (std::size_t i = 0; i < a.end_a.size(); ++i) diff = std::max(diff, (a.end_a[i] - b.end_a[i]).norm());
  EXPECT_GT(diff, 1e-6);
  // ... by exactly what the mirrored means of the biases make of it.
  ASSERT_EQ(b.end_a.size(), c.end_a.size());
  for (std::size_t i = 0; i < b.end_a.size(); ++i) diff_same = std::max(diff_same, (b.end_a[i] - c.end_a[i]).norm());
  EXPECT_LT(diff_same, 1e-10);
  // The metrics are the truth's: the initial end A is where the unbiased flight starts.
  EXPECT_EQ(a.end_a.front(), b.end_a.front());
}

