// Resolved-rate docking controllers (docs/physics.md §8, paper Eq. 43) on the true free-floating chain (docs/physics.md §7).
#include "chains.hpp"

#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/multibody.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <thread>
#include <tuple>

using namespace symdock;

// Allocation counter for the no-allocation contract of the controller step: glibc's malloc is
// wrapped (operator new and Eigen's aligned_malloc both end in malloc). Not under AddressSanitizer,
// which owns malloc itself.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define SYMDOCK_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_count_mallocs{false};
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_count_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace {


const DockingProblem& table1Problem() {
  static const DockingProblem p = loadProblem(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
  return p;
}


SimulatorOptions driveOptions(Drive drive) {
  SimulatorOptions so;
  so.drive = drive;
  return so;
}

ControllerOptions controllerOf(ControllerKind kind) {
  ControllerOptions c;
  c.kind = kind;
  return c;
}

/// max over the samples of | |achieved| / |wanted| - 1 | (instantaneous speed of the true chain).
double instantaneousSpeedError(const DockingResult& r) {
  double e = 0.0;
  for (const DockingSample& s : r.sample_log) {
    if (s.speed <= 0.0) continue;
    e = std::max(e, std::abs(s.achieved_velocity.norm() / s.wanted_velocity.norm() - 1.0));
  }
  return e;
}

void expectMomentumFree(const DockingResult& r, double tol) {
  EXPECT_LT(r.max_angular_momentum, tol);
  EXPECT_LT(r.max_linear_momentum, tol);
  for (std::size_t i = 0; i < r.trace.size(); ++i) {
    ASSERT_LT(std::abs(r.trace.L[i]), tol) << "t = " << r.trace.t[i];
    ASSERT_LT(r.trace.p[i].norm(), tol) << "t = " << r.trace.t[i];
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Building blocks

TEST(Controllers, NamesRoundTrip) {
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    ASSERT_TRUE(parseControllerKind(toString(k)).has_value());
    EXPECT_EQ(*parseControllerKind(toString(k)), k);
  }
  EXPECT_FALSE(parseControllerKind("open-loop").has_value());
  EXPECT_FALSE(parseControllerKind("Symmetric").has_value());
  EXPECT_STREQ(toString(DockingStatus::Captured), "captured");
  EXPECT_STREQ(toString(DockingStatus::Singular), "singular");
  EXPECT_STREQ(toString(DockingStatus::Timeout), "timeout");
  EXPECT_STREQ(toString(DockingStatus::Completed), "completed");
}

TEST(Controllers, PlanarSolveMatchesSvdPseudoInverse) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int m : {1, 2, 3, 7}) {
    for (int trial = 0; trial < 20; ++trial) {
      PlanarJacobian J(2, m);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < m; ++j) J(i, j) = U(rng);
      const Vec2 v(U(rng), U(rng));
      VecX x(m);
      const RateSolveInfo info = solvePlanarRate(J, v, x, RateSolveOptions{RateSolveMethod::Auto, 1e-12, 1e-12});
      const Eigen::JacobiSVD<MatX> svd(MatX(J), Eigen::ComputeThinU | Eigen::ComputeThinV);
      const VecX ref = svd.solve(VecX(v));
      EXPECT_LT((x - ref).norm(), 1e-10 * (1.0 + ref.norm())) << "m = " << m;
      const double smin = m == 1 ? svd.singularValues()(0) : svd.singularValues()(1);
      EXPECT_NEAR(info.sigma_min, smin, 1e-12);
      EXPECT_NEAR(planarSigmaMin(J), smin, 1e-12);
      EXPECT_EQ(info.lambda, 0.0);
    }
  }
  // Damped below the threshold: x = J^T (J J^T + lambda^2 I)^{-1} v with lambda^2 = (1 - (s/t)^2) d^2.
  PlanarJacobian J(2, 3);
  J << 1.0, 0.5, 0.0, 1.0, 0.5, 1e-9;
  const Vec2 v(0.3, -0.2);
  VecX x(3);
  const RateSolveOptions opt{RateSolveMethod::Auto, 0.1, 0.05};
  const RateSolveInfo info = solvePlanarRate(J, v, x, opt);
  ASSERT_GT(info.lambda, 0.0);
  const double l2 = (1.0 - std::pow(info.sigma_min / 0.1, 2)) * 0.05 * 0.05;
  const Eigen::Matrix2d A = J * J.transpose() + l2 * Eigen::Matrix2d::Identity();
  EXPECT_LT((x - J.transpose() * A.inverse() * v).norm(), 1e-12);
  EXPECT_THROW(solvePlanarRate(J, v, x, RateSolveOptions{RateSolveMethod::Exact, 0.0, 0.0}), std::invalid_argument);
  VecX wrong(2);
  EXPECT_THROW(solvePlanarRate(J, v, wrong, opt), std::invalid_argument);
}

TEST(Controllers, StepSigmaMatchesEventSigmaAndJacobians) {
  const ChainModel chain = symdock::testing::table1Chain();
  const FloatingChain fc(chain);
  FloatingData fd(fc);
  VecX theta(3);
  theta << -100.0 * kDegToRad, 130.0 * kDegToRad, -95.0 * kDegToRad;
  VecX psi(4);
  absoluteAngles(0.3, theta, psi);
  Points2 P;
  jointPositions(chain, psi, P);
  const Vec2 u(0.02, -0.01);
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    DockingController ctl(chain, controllerOf(k));
    EXPECT_NEAR(ctl.singularThreshold(), 1e-3 * 1.2, 1e-15);
    VecX thetadot(3);
    const ControlStepInfo info = ctl.step(P, theta, u, thetadot);
    EXPECT_NEAR(info.sigma_min, ctl.sigmaMin(psi), 1e-12) << toString(k);
    EXPECT_EQ(info.lambda, 0.0);
    PlanarJacobian J;
    generalizedJacobian(fc, fd, psi, J);
    const Vec2 achieved = J * thetadot;
    if (k == ControllerKind::Conventional) {
      EXPECT_LT((achieved - u).norm(), 1e-13);  // J* J*^+ = I
    } else if (k == ControllerKind::Semisymmetric) {
      EXPECT_LT((achieved - u).norm(), 1e-13);  // (J* E)(J* E)^{-1} = I for N = 2
      EXPECT_DOUBLE_EQ(thetadot(0), thetadot(2));
    } else {
      // The symmetric model of an asymmetric chain: close, not exact.
      EXPECT_DOUBLE_EQ(thetadot(0), thetadot(2));
      EXPECT_LT((achieved - u).norm(), 0.1 * u.norm());
      EXPECT_GT((achieved - u).norm(), 1e-6 * u.norm());
    }
  }
  DockingController ctl(chain);
  VecX bad(2);
  EXPECT_THROW(ctl.step(P, theta, u, bad), std::invalid_argument);
}

TEST(Controllers, StepAndGuardDoNotAllocate) {
#ifndef SYMDOCK_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting needs glibc without AddressSanitizer";
#else
  {  // positive control: the counter sees Eigen's heap allocations
    g_mallocs = 0;
    g_count_mallocs = true;
    VecX probe = VecX::LinSpaced(64, 0.0, 1.0);
    g_count_mallocs = false;
    ASSERT_GT(g_mallocs.load(), 0);
    ASSERT_GT(probe.sum(), 0.0);
  }
  const ChainModel chain = symdock::testing::homogeneousChain(12);
  VecX theta = VecX::Constant(11, 0.4);
  VecX psi(12), thetadot(11);
  absoluteAngles(0.1, theta, psi);
  Points2 P;
  jointPositions(chain, psi, P);
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    DockingController ctl(chain, controllerOf(k));
    ctl.step(P, theta, Vec2(0.01, 0.02), thetadot);  // warm-up
    g_mallocs = 0;
    g_count_mallocs = true;
    double acc = 0.0;
    for (int i = 0; i < 10; ++i) {
      acc += ctl.step(P, theta, Vec2(0.01, 0.02 + 1e-3 * i), thetadot).sigma_min;
      acc += ctl.sigmaMin(psi);
    }
    g_count_mallocs = false;
    EXPECT_EQ(g_mallocs.load(), 0) << toString(k);
    EXPECT_GT(acc, 0.0);
  }
#endif
}

// A hold of the true dynamics allocates nothing: the restart at a new command (CVodeReInit), the
// right-hand side, the singularity guard's posture event and the trace-free advance. The kinematic
// drive (what the campaigns fly by default): the torque drive's BDF steps evaluate CVODES'
// difference-quotient Jacobian, which clones a vector header (three small allocations) each time.
TEST(Controllers, SimulatorHoldsDoNotAllocate) {
#ifndef SYMDOCK_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting needs glibc without AddressSanitizer";
#else
  const DockingProblem& p = table1Problem();
  DockingController ctl(p.chain, {});
  for (Drive drive : {Drive::Kinematic}) {
    SimulatorOptions so = driveOptions(drive);
    so.posture_events.push_back([&ctl](double, const RefVecConst& psi) { return ctl.sigmaMin(psi) - 1e-6; });
    Simulator sim(p.chain, so);
    sim.resetFromJoints(0.0, p.initial.joints, VecX::Zero(3));
    VecX cmd = VecX::Constant(3, 0.01);
    sim.advance(0.4, cmd);  // warm-up
    g_mallocs = 0;
    g_count_mallocs = true;
    for (int k = 0; k < 5; ++k) {
      cmd(k % 3) += 0.002;  // a new command: the integrator restarts
      for (int sub = 0; sub < 4; ++sub) sim.advance(0.1, cmd);
    }
    g_count_mallocs = false;
    EXPECT_EQ(g_mallocs.load(), 0) << toString(drive);
    EXPECT_NEAR(sim.t(), 2.4, 1e-12);
  }
#endif
}

namespace {

/// `b` is the flight `a` (captured) to the bit: its outcome, final state and summary figures.
void expectSameFlight(const DockingResult& a, const DockingResult& b) {
  ASSERT_EQ(a.status, DockingStatus::Captured) << a.message;
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.time, a.time);
  EXPECT_EQ(b.final_error, a.final_error);
  EXPECT_EQ(b.frame_rotation, a.frame_rotation);
  EXPECT_EQ(b.final_joints, a.final_joints);
  EXPECT_EQ(b.peak_rate_change, a.peak_rate_change);
  EXPECT_EQ(b.final_end_a_velocity, a.final_end_a_velocity);
}

}  // namespace

// The simulators of a thread share their integrators (CvodesIntegrator::rebind,
// ErkIntegrator::rebind): a flight after
// other flights on this thread (other chains, drives, guards) equals the same flight on a new
// thread, whose integrators are new, to the bit.
TEST(Controllers, FlightWithAPooledIntegratorEqualsANewOne) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.noise.std = 0.0005;
  for (Drive drive : {Drive::Kinematic, Drive::Torque}) {
    DockingResult fresh;
    std::thread([&] { fresh = simulateDocking(p.chain, {}, task, driveOptions(drive)); }).join();
    // Dirty this thread's pool: another chain of the same size, the other drive, the conventional law.
    ChainModel other = p.chain;
    other.links[1].mass *= 1.3;
    simulateDocking(other, controllerOf(ControllerKind::Conventional), task, driveOptions(Drive::Kinematic));
    simulateDocking(other, {}, task, driveOptions(Drive::Torque));
    const DockingResult pooled = simulateDocking(p.chain, {}, task, driveOptions(drive));
    ASSERT_NO_FATAL_FAILURE(expectSameFlight(fresh, pooled));
    ASSERT_EQ(pooled.trace.size(), fresh.trace.size());
    for (std::size_t i = 0; i < fresh.trace.size(); ++i) ASSERT_EQ(pooled.trace.psi[i], fresh.trace.psi[i]) << i;
    EXPECT_EQ(pooled.trace.W, fresh.trace.W);
  }
}

TEST(Controllers, InitialFrameIsTheInertialFrame) {
  const ChainModel chain = symdock::testing::table1Chain();
  VecX theta(3);
  theta << -110.0 * kDegToRad, 125.0 * kDegToRad, -130.0 * kDegToRad;
  for (double angle : {0.0, 0.7}) {
    VecX psi(4);
    absoluteAngles(initialBaseAngle(chain, theta, angle), theta, psi);
    Points2 P;
    jointPositions(chain, psi, P);
    EXPECT_NEAR(measuredFrame(chain, P).angle, angle, 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------
// The paper's Table 1 problem (Fig. 6)

class Table1Docking : public ::testing::TestWithParam<std::tuple<ControllerKind, Drive>> {};

TEST_P(Table1Docking, CapturesTheTargetInsideTheEllipse) {
  const auto [kind, drive] = GetParam();
  const DockingProblem& p = table1Problem();
  const SymmetricModel model = makeSymmetricModel(p.chain);
  ASSERT_TRUE(insideEllipse(model, p.target.position));
  const DockingTask task = dockingTask(p);
  const DockingResult r = simulateDocking(p.chain, controllerOf(kind), task, driveOptions(drive));
  ASSERT_EQ(r.status, DockingStatus::Captured) << r.message;
  EXPECT_LT(r.final_error, p.control.capture_tolerance);
  EXPECT_LT(r.sample_log.back().error, p.control.capture_tolerance);
  EXPECT_NEAR(r.time, (r.samples - 1) * p.control.sampling_time, 1e-9);  // captured at a sample
  EXPECT_GT(r.time, 0.25 / 0.03);  // at least the straight-line distance at V_e
  EXPECT_LT(r.time, 15.0);
  EXPECT_EQ(r.rate_limited_samples, 0);
  EXPECT_GT(r.min_sigma, r.singular_threshold);
  EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(8 * (r.samples - 1) + 1));
  EXPECT_LT((r.trace.end_a.back() - r.final_end_a).norm(), 1e-15);
  // Speed ratio over the full-speed steps: all but the last shortened ones.
  EXPECT_GE(r.speed_ratio.count, r.samples - 3);
  EXPECT_GT(r.speed_ratio.min, 0.9);
  EXPECT_LT(r.speed_ratio.max, 1.01);
  if (drive == Drive::Kinematic) {
    expectMomentumFree(r, 1e-9);
    EXPECT_FALSE(r.energy_error.has_value());
  } else {
    expectMomentumFree(r, 1e-8);  // stiff servo integrated at rtol 1e-10
    ASSERT_TRUE(r.energy_error.has_value());
    EXPECT_LT(*r.energy_error, 1e-8);  // T - T(0) = W
  }
  if (kind == ControllerKind::Conventional) {
    // The generalized Jacobian is exact: the commanded instantaneous speed is V_e; the sampled chord
    // speed is a little lower (zero-order hold along a curved path).
    if (drive == Drive::Kinematic) {
      EXPECT_LT(instantaneousSpeedError(r), 1e-9);
    }
    EXPECT_NEAR(r.speed_ratio.mean, 1.0, 0.03);
    EXPECT_GT(r.frame_rotation, 1.0 * kDegToRad);  // asymmetric joint motion turns the structure
  } else {
    EXPECT_LT(r.frame_rotation, 2.0 * kDegToRad);  // (nearly) symmetric motion hardly turns it
    const double mirror_tol = drive == Drive::Kinematic ? 1e-7 : 1e-3;  // servo lags differ per joint
    for (const VecX& th : r.trace.theta) ASSERT_NEAR(th(0), th(2), mirror_tol);  // mirrored joints
  }
  if (kind == ControllerKind::Symmetric) {
    // Near 1, not exactly: the symmetric model of the asymmetric chain misses the true Jacobian.
    if (drive == Drive::Kinematic) {
      EXPECT_GT(instantaneousSpeedError(r), 1e-3);
      EXPECT_LT(instantaneousSpeedError(r), 0.05);
    }
    EXPECT_NEAR(r.speed_ratio.mean, 1.0, 0.05);
    EXPECT_GT(std::abs(r.speed_ratio.mean - 1.0), 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllControllers, Table1Docking,
    ::testing::Combine(::testing::Values(ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional),
                       ::testing::Values(Drive::Kinematic, Drive::Torque)),
    [](const auto& info) {
      return std::string(toString(std::get<0>(info.param))) +
             (std::get<1>(info.param) == Drive::Torque ? "_torque" : "_kinematic");
    });

TEST(Controllers, TorqueAndKinematicDrivesAgree) {
  const DockingProblem& p = table1Problem();
  const DockingResult k = simulateDocking(p.chain, {}, dockingTask(p), driveOptions(Drive::Kinematic));
  const DockingResult t = simulateDocking(p.chain, {}, dockingTask(p), driveOptions(Drive::Torque));
  ASSERT_EQ(k.status, DockingStatus::Captured);
  ASSERT_EQ(t.status, DockingStatus::Captured);
  EXPECT_EQ(k.samples, t.samples);
  EXPECT_LT((k.final_end_a - t.final_end_a).norm(), 1e-4);  // the stiff default servo lags ~1e-3 s
  EXPECT_NEAR(k.speed_ratio.mean, t.speed_ratio.mean, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Symmetric chain: Eq. 43 with exact kinematics

TEST(Controllers, SymmetricChainDoesNotRotateAndAimsExactly) {
  const ChainModel chain = makeSymmetricModel(symdock::testing::table1Chain()).symmetricChain();
  const SymmetricModel model = makeSymmetricModel(chain);
  ASSERT_EQ(model.asymmetry.mass, 0.0);
  DockingTask task = dockingTask(table1Problem());
  double deviation_04 = 0.0;
  for (double dT : {0.4, 0.1}) {
    task.sampling_time = dT;
    const DockingResult r = simulateDocking(chain, {}, task);
    ASSERT_EQ(r.status, DockingStatus::Captured) << r.message;
    EXPECT_LT(r.frame_rotation, 1e-9 * kDegToRad);
    expectMomentumFree(r, 1e-9);
    // Every held command points exactly at the target at speed v (exact kinematics).
    for (const DockingSample& s : r.sample_log) {
      if (s.speed <= 0.0) continue;
      ASSERT_LT((s.achieved_velocity - s.wanted_velocity).norm(), 1e-9 * task.speed) << "t = " << s.t;
      ASSERT_LT(std::abs(s.wanted_velocity.norm() - s.speed), 1e-15);
    }
    // Holonomy (docs/physics.md §2): end A in the inertial frame is the model's end A of q(t) at every trace point.
    VecX q(model.N);
    for (std::size_t i = 0; i < r.trace.size(); ++i) {
      symmetricJoints(model.n_links, r.trace.theta[i], q);
      ASSERT_LT((r.trace.end_a[i] - endA(model, q)).norm(), 1e-9) << "t = " << r.trace.t[i];
    }
    // The path: straight up to the zero-order-hold curvature, a drift of first order in dT.
    const Vec2 a = r.trace.end_a.front();
    const Vec2 d = (task.target_position - a).normalized();
    double deviation = 0.0;
    for (const Vec2& p : r.trace.end_a) deviation = std::max(deviation, std::abs(perp(d).dot(p - a)));
    if (dT == 0.4) {
      deviation_04 = deviation;
      EXPECT_LT(deviation, 2e-3);
    } else {
      EXPECT_LT(deviation, 0.3 * deviation_04);  // ~ dT: 0.25 for dT 0.4 -> 0.1
      EXPECT_GT(deviation, 0.2 * deviation_04);
    }
  }
}

TEST(Controllers, SymmetricSpeedRatioShowsTheAsymmetry) {
  // Same task on the real chain and on its symmetric model: only the asymmetry differs.
  const DockingProblem& p = table1Problem();
  const ChainModel sym = makeSymmetricModel(p.chain).symmetricChain();
  const DockingResult real = simulateDocking(p.chain, {}, dockingTask(p));
  const DockingResult ideal = simulateDocking(sym, {}, dockingTask(p));
  ASSERT_EQ(real.status, DockingStatus::Captured);
  ASSERT_EQ(ideal.status, DockingStatus::Captured);
  EXPECT_LT(instantaneousSpeedError(ideal), 1e-9);
  EXPECT_GT(std::abs(real.speed_ratio.mean - ideal.speed_ratio.mean), 1e-3);
  EXPECT_GT(real.frame_rotation, 100.0 * ideal.frame_rotation);
}

// ---------------------------------------------------------------------------------------------
// Hard cases

TEST(Controllers, TargetOutsideTheWorkspaceEndsCleanly) {
  const DockingProblem& p = table1Problem();
  const SymmetricModel model = makeSymmetricModel(p.chain);
  for (const Vec2& target : {Vec2(0.7, 0.1), Vec2(0.0, 0.3), Vec2(-0.1, 0.5)}) {
    ASSERT_FALSE(insideWorkspace(model, target));
    for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric}) {
      DockingTask task = dockingTask(p);
      task.target_position = target;
      task.time_limit = 40.0;
      DockingResult r;
      ASSERT_NO_THROW(r = simulateDocking(p.chain, controllerOf(k), task));
      EXPECT_TRUE(r.status == DockingStatus::Timeout || r.status == DockingStatus::Singular)
          << toString(k) << " " << target.transpose() << ": " << toString(r.status);
      EXPECT_GT(r.final_error, p.control.capture_tolerance);
      EXPECT_LE(r.time, task.time_limit + 1e-9);
      expectMomentumFree(r, 1e-9);
    }
  }
}

TEST(Controllers, SingularityGuardFiresNearTheBoundary) {
  // Just beyond the tip of the major axis (a = 0.6 m): the chain stretches towards J_X = 0.
  const DockingProblem& p = table1Problem();
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const Vec2 target(0.605, 0.0);
  ASSERT_FALSE(insideWorkspace(model, target));
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    DockingTask task = dockingTask(p);
    task.target_position = target;
    const DockingResult r = simulateDocking(p.chain, controllerOf(k), task);
    ASSERT_EQ(r.status, DockingStatus::Singular) << toString(k) << ": " << r.message;
    EXPECT_NE(r.message.find("root event"), std::string::npos) << r.message;  // between samples
    EXPECT_LT(r.time, 20.0);
    // Stopped where sigma_min reached the threshold (root event) or just below it (at a sample).
    DockingController ctl(p.chain, controllerOf(k));
    const double sigma_end = ctl.sigmaMin(r.trace.psi.back());
    EXPECT_LT(sigma_end, r.singular_threshold * (1.0 + 1e-6)) << toString(k);
    EXPECT_GT(sigma_end, 0.0);
    EXPECT_GT(r.rate_limited_samples, 0);  // the joint rates grew on the way: the limit scaled them
    for (const VecX& cmd : r.trace.command) ASSERT_LE(cmd.cwiseAbs().maxCoeff(), p.joints.max_rate * (1.0 + 1e-12));
  }
  // Without the guard the same run does not stop as singular.
  DockingTask task = dockingTask(p);
  task.target_position = target;
  task.time_limit = 20.0;
  ControllerOptions off;
  off.singular_threshold = 0.0;
  const DockingResult r = simulateDocking(p.chain, off, task);
  EXPECT_EQ(r.status, DockingStatus::Timeout);
}

TEST(Controllers, MovingTargetIsCaptured) {
  // Eq. 43 has no feed-forward: the end lags the target by |v_T| dT = 2 mm < 5 mm tolerance.
  const DockingProblem& p = table1Problem();
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Conventional}) {
    DockingTask task = dockingTask(p);
    task.target_position = Vec2(0.45, 0.12);
    task.target_velocity = Vec2(0.003, -0.004);
    const DockingResult r = simulateDocking(p.chain, controllerOf(k), task);
    ASSERT_EQ(r.status, DockingStatus::Captured) << toString(k) << ": " << r.message;
    const Vec2 target_end = task.target_position + task.target_velocity * r.time;
    EXPECT_LT((r.final_end_a - target_end).norm(), task.capture_tolerance);
    EXPECT_GT((target_end - task.target_position).norm(), 0.02);  // it really moved
    EXPECT_LT((r.trace.target.back() - target_end).norm(), 1e-12);
  }
}

TEST(Controllers, AsymmetricInitialPostureDocks) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.initial_joints << -100.0 * kDegToRad, 135.0 * kDegToRad, -130.0 * kDegToRad;
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    const DockingResult r = simulateDocking(p.chain, controllerOf(k), task);
    ASSERT_EQ(r.status, DockingStatus::Captured) << toString(k) << ": " << r.message;
    EXPECT_LT(r.final_error, task.capture_tolerance);
    expectMomentumFree(r, 1e-9);
    if (k != ControllerKind::Conventional) {
      // Mirrored joints move at the same rate: their difference is kept.
      const double diff0 = task.initial_joints(0) - task.initial_joints(2);
      EXPECT_NEAR(r.final_joints(0) - r.final_joints(2), diff0, 1e-7);
    }
  }
}

TEST(Controllers, OddChainDocks) {
  const DockingProblem p = loadProblem(SYMDOCK_PROBLEMS_DIR "/five_link_odd.yaml");
  for (ControllerKind k : {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional}) {
    const DockingResult r = simulateDocking(p.chain, controllerOf(k), dockingTask(p));
    ASSERT_EQ(r.status, DockingStatus::Captured) << toString(k) << ": " << r.message;
    expectMomentumFree(r, 1e-9);
  }
}

TEST(Controllers, NoiseIsSeededAndStillDocks) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.noise.std = 0.001;
  task.noise.seed = 42;
  const DockingResult a = simulateDocking(p.chain, {}, task);
  const DockingResult b = simulateDocking(p.chain, {}, task);
  ASSERT_EQ(a.status, DockingStatus::Captured) << a.message;
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.final_end_a, b.final_end_a);
  EXPECT_EQ(a.final_joints, b.final_joints);
  ASSERT_EQ(a.sample_log.size(), b.sample_log.size());
  for (std::size_t k = 0; k < a.sample_log.size(); ++k) {
    ASSERT_EQ(a.sample_log[k].end_a_sensed, b.sample_log[k].end_a_sensed);
    ASSERT_EQ(a.sample_log[k].target_sensed, b.sample_log[k].target_sensed);
  }
  // The noise is really there: sensed != true, and another seed gives another run.
  EXPECT_GT((a.sample_log.front().end_a_sensed - a.sample_log.front().end_a).norm(), 0.0);
  task.noise.seed = 43;
  const DockingResult c = simulateDocking(p.chain, {}, task);
  ASSERT_EQ(c.status, DockingStatus::Captured) << c.message;
  EXPECT_NE(a.final_end_a, c.final_end_a);
  EXPECT_LT(a.final_error, task.capture_tolerance + 4.0 * 0.001 * std::sqrt(2.0));
}

// TraceContent::Geometry (what the campaigns record): the same flight as a full trace, its
// geometry columns equal to the bit, the others empty.
TEST(Controllers, GeometryTraceIsTheFullTracesGeometry) {
  for (Drive drive : {Drive::Kinematic, Drive::Torque}) {
    const DockingProblem& p = table1Problem();
    DockingTask task = dockingTask(p);
    task.noise.std = 0.0005;
    const DockingResult full = simulateDocking(p.chain, {}, task, driveOptions(drive));
    task.trace = TraceContent::Geometry;
    const DockingResult geo = simulateDocking(p.chain, {}, task, driveOptions(drive));
    ASSERT_NO_FATAL_FAILURE(expectSameFlight(full, geo));
    EXPECT_EQ(full.final_end_a_velocity, full.trace.v_a.back());
    EXPECT_GT(full.final_end_a_velocity.norm(), 0.0);
    ASSERT_EQ(geo.trace.size(), full.trace.size());
    EXPECT_EQ(geo.trace.t, full.trace.t);
    for (std::size_t i = 0; i < full.trace.size(); ++i) {
      ASSERT_EQ(geo.trace.psi[i], full.trace.psi[i]);
      ASSERT_EQ(geo.trace.theta[i], full.trace.theta[i]);
      ASSERT_EQ(geo.trace.points[i], full.trace.points[i]);
      ASSERT_EQ(geo.trace.end_a[i], full.trace.end_a[i]);
      ASSERT_EQ(geo.trace.end_b[i], full.trace.end_b[i]);
    }
    EXPECT_EQ(geo.trace.frame_angle, full.trace.frame_angle);
    EXPECT_TRUE(geo.trace.v_a.empty() && geo.trace.command.empty() && geo.trace.L.empty() && geo.trace.p.empty() &&
                geo.trace.T.empty() && geo.trace.W.empty() && geo.trace.target.empty());
    EXPECT_EQ(geo.max_angular_momentum, 0.0);
    EXPECT_FALSE(geo.energy_error.has_value());
    EXPECT_EQ(full.energy_error.has_value(), drive == Drive::Torque);
  }
}

TEST(Controllers, RateLimitScalesTheWholeCommand) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.max_rate = 0.05;  // rad/s: well below the ~0.15 rad/s the task needs
  const DockingResult r = simulateDocking(p.chain, {}, task);
  ASSERT_EQ(r.status, DockingStatus::Captured) << r.message;
  EXPECT_GT(r.rate_limited_samples, 0);
  for (const DockingSample& s : r.sample_log) {
    if (!s.rate_limited) continue;
    // Uniform scaling keeps the direction of end A (the symmetric model's, close to the true one).
    const double cosang = s.achieved_velocity.dot(s.wanted_velocity) / (s.achieved_velocity.norm() * s.wanted_velocity.norm());
    EXPECT_GT(cosang, 0.99);
    EXPECT_LT(s.achieved_velocity.norm(), s.wanted_velocity.norm());
  }
  for (const VecX& cmd : r.trace.command) ASSERT_LE(cmd.cwiseAbs().maxCoeff(), 0.05 * (1.0 + 1e-12));
  EXPECT_LT(r.speed_ratio.mean, 0.9);
}

TEST(Controllers, TimeLimitGivesTimeout) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.time_limit = 3.0;
  const DockingResult r = simulateDocking(p.chain, {}, task);
  EXPECT_EQ(r.status, DockingStatus::Timeout);
  EXPECT_NEAR(r.time, 3.0, 1e-9);
  EXPECT_GT(r.final_error, 0.1);
}

TEST(Controllers, OpenLoopReplay) {
  const DockingProblem& p = table1Problem();
  OpenLoopTask task;
  task.initial_joints = p.initial.joints;
  task.rates = Eigen::Vector3d(0.1, -0.05, 0.02);
  task.duration = 2.0;
  task.output_interval = 0.05;
  for (Drive drive : {Drive::Kinematic, Drive::Torque}) {
    const DockingResult r = simulateOpenLoop(p.chain, task, driveOptions(drive));
    ASSERT_EQ(r.status, DockingStatus::Completed) << r.message;
    EXPECT_NEAR(r.time, 2.0, 1e-12);
    EXPECT_EQ(r.trace.size(), 41u);
    EXPECT_EQ(r.samples, 0);
    const VecX expected = p.initial.joints + 2.0 * task.rates;
    EXPECT_LT((r.final_joints - expected).cwiseAbs().maxCoeff(), drive == Drive::Kinematic ? 1e-9 : 1e-3);
    expectMomentumFree(r, drive == Drive::Kinematic ? 1e-9 : 1e-8);
    EXPECT_GT(r.frame_rotation, 0.0);  // asymmetric rates turn the structure
  }
  task.rates = Eigen::Vector2d(0.1, 0.1);
  EXPECT_THROW(simulateOpenLoop(p.chain, task), std::invalid_argument);
}

TEST(Controllers, InvalidInputsThrow) {
  const DockingProblem& p = table1Problem();
  DockingTask task = dockingTask(p);
  task.sampling_time = 0.0;
  EXPECT_THROW(simulateDocking(p.chain, {}, task), std::invalid_argument);
  task = dockingTask(p);
  task.initial_joints = VecX::Zero(2);
  EXPECT_THROW(simulateDocking(p.chain, {}, task), std::invalid_argument);
  task = dockingTask(p);
  task.noise.std = -1.0;
  EXPECT_THROW(simulateDocking(p.chain, {}, task), std::invalid_argument);
}
