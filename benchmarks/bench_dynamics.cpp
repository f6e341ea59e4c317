// Symmetric control vs conventional control cost, and the true dynamics (docs/physics.md §7-§8).
//   BM_SymmetricRate           J_v,sym + rate solve (Eq. 43): O(N), N = n/2 joints
//   BM_GeneralizedJacobian     J* of the true chain, O(n) form, + damped pseudo-inverse solve
//   BM_GeneralizedJacobianTextbook  J* via H and G (O(n^2)), + the same solve
//   BM_ControllerStep/<kind>    one sampled controller step from sensed joint points (frame, q, J, solve)
//   BM_KinematicRhs / BM_TorqueRhs  the right-hand sides CVODES integrates
//   BM_Simulate60s             a whole 60 s kinematic-drive simulation of a sinusoidal joint motion
#include "dynamics/controllers.hpp"
#include "dynamics/multibody.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/symmetric_model.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

using namespace symdock;

namespace {

ChainModel chainOf(int n) {
  ChainModel chain;
  std::mt19937_64 rng(static_cast<std::uint64_t>(n));
  std::uniform_real_distribution<double> U(-0.03, 0.03);
  for (int i = 0; i < n; ++i) {
    const double m = 1.0 + U(rng);
    chain.links.push_back(Link{0.1, m, m * 0.01 / 12.0, 0.5 + U(rng), 0.005});
  }
  return chain;
}

VecX posture(int n) {  // a gentle zig-zag away from singularities
  VecX theta(n - 1);
  for (int j = 0; j < n - 1; ++j) theta(j) = 0.4 * std::sin(0.7 * j + 0.3) + 0.2;
  VecX psi(n);
  absoluteAngles(0.3, theta, psi);
  return psi;
}

/// Right pseudo-inverse solve J^T (J J^T + l^2 I)^{-1} u for a 2 x k Jacobian: O(k).
void solve2(const PlanarJacobian& J, const Vec2& u, VecX& out) {
  const Mat2 G = J * J.transpose() + 1e-8 * Mat2::Identity();
  out.noalias() = J.transpose() * G.inverse() * u;
}

void BM_SymmetricRate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ChainModel chain = chainOf(n);
  const SymmetricModel model = makeSymmetricModel(chain);
  SymmetricData data(model);
  VecX theta(n - 1), q(model.N), qdot(model.N);
  jointAngles(posture(n), theta);
  symmetricJoints(n, theta, q);
  for (auto _ : state) {
    computeJacobian(model, data, q);
    solveRate(data, Vec2(0.03, -0.01), qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
  state.SetComplexityN(n);
}

using JacobianFn = void (*)(const FloatingChain&, FloatingData&, const RefVecConst&, PlanarJacobian&);

/// J* of the true chain by `jacobian` (the O(n) form or the textbook O(n^2) one), then the solve.
void generalizedRate(benchmark::State& state, JacobianFn jacobian) {
  const int n = static_cast<int>(state.range(0));
  const FloatingChain model(chainOf(n));
  FloatingData data(model);
  const VecX psi = posture(n);
  PlanarJacobian J(2, n - 1);
  VecX thetadot(n - 1);
  for (auto _ : state) {
    jacobian(model, data, psi, J);
    solve2(J, Vec2(0.03, -0.01), thetadot);
    benchmark::DoNotOptimize(thetadot.data());
  }
  state.SetComplexityN(n);
}

void BM_GeneralizedJacobian(benchmark::State& state) { generalizedRate(state, &generalizedJacobian); }
void BM_GeneralizedJacobianTextbook(benchmark::State& state) { generalizedRate(state, &generalizedJacobianTextbook); }

/// One sample of a docking controller (docs/physics.md §8): measured frame, Jacobian, rate solve, mirroring.
void controllerStep(benchmark::State& state, ControllerKind kind) {
  const int n = static_cast<int>(state.range(0));
  const ChainModel chain = chainOf(n);
  ControllerOptions options;
  options.kind = kind;
  DockingController controller(chain, options);
  const VecX psi = posture(n);
  VecX theta(n - 1), thetadot(n - 1);
  jointAngles(psi, theta);
  Points2 points;
  jointPositions(chain, psi, points);
  for (auto _ : state) {
    controller.step(points, theta, Vec2(0.03, -0.01), thetadot);
    benchmark::DoNotOptimize(thetadot.data());
  }
  state.SetComplexityN(n);
}
void BM_ControllerStepSymmetric(benchmark::State& s) { controllerStep(s, ControllerKind::Symmetric); }
void BM_ControllerStepSemisymmetric(benchmark::State& s) { controllerStep(s, ControllerKind::Semisymmetric); }
void BM_ControllerStepConventional(benchmark::State& s) { controllerStep(s, ControllerKind::Conventional); }

void BM_KinematicRhs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const FloatingChain model(chainOf(n));
  FloatingData data(model);
  const VecX psi = posture(n);
  const VecX thetadot = VecX::Constant(n - 1, 0.01);
  VecX psidot(n);
  for (auto _ : state) {
    attitudeRates(model, data, psi, thetadot, psidot);
    benchmark::DoNotOptimize(psidot.data());
  }
  state.SetComplexityN(n);
}

void BM_TorqueRhs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const FloatingChain model(chainOf(n));
  FloatingData data(model);
  const VecX psi = posture(n);
  const VecX psidot = VecX::Constant(n, 0.01);
  const VecX tau = VecX::Constant(n - 1, 0.1);
  VecX psiddot(n);
  for (auto _ : state) {
    forwardDynamics(model, data, psi, psidot, tau, psiddot);
    benchmark::DoNotOptimize(psiddot.data());
  }
  state.SetComplexityN(n);
}

void BM_Simulate60s(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ChainModel chain = chainOf(n);
  VecX theta0(n - 1);
  jointAngles(posture(n), theta0);
  const RateSchedule rates = [n](double t, RefVec thetadot) {
    for (int j = 0; j < n - 1; ++j) thetadot(j) = 0.02 * std::sin(0.2 * t + 0.5 * j);
  };
  long steps = 0;
  for (auto _ : state) {
    Simulator sim(chain);
    sim.resetFromJoints(0.0, theta0, VecX::Zero(n - 1));
    const Trace trace = sim.replay(rates, 60.0, 1.0);
    benchmark::DoNotOptimize(trace.t.back());
    steps = sim.stats().steps;
  }
  state.counters["steps"] = static_cast<double>(steps);
}

}  // namespace

BENCHMARK(BM_SymmetricRate)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_GeneralizedJacobian)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_GeneralizedJacobianTextbook)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oNSquared);
BENCHMARK(BM_ControllerStepSymmetric)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_ControllerStepSemisymmetric)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_ControllerStepConventional)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_KinematicRhs)->RangeMultiplier(2)->Range(4, 256)->Complexity(benchmark::oN);
BENCHMARK(BM_TorqueRhs)->RangeMultiplier(2)->Range(4, 256)->Complexity();
BENCHMARK(BM_Simulate60s)->Arg(4)->Arg(12)->Arg(41)->Unit(benchmark::kMillisecond);
