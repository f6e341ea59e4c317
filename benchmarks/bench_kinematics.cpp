// Symmetric kinematics cost per call (docs/physics.md §3-§4: O(N), a few flops per link).
// Each benchmark reports the time per call and Google Benchmark's fitted O(N) coefficient.
#include "kinematics/symmetric_model.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace symdock;

namespace {

SymmetricModel homogeneousModel(int N) {
  ChainModel chain;
  chain.links.assign(static_cast<std::size_t>(2 * N), Link{0.1, 1.0, 1.0 / 1200.0, 0.5, 0.01});
  return makeSymmetricModel(chain);
}

VecX randomPosture(int N) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  VecX q(N);
  for (int i = 0; i < N; ++i) q(i) = U(rng);
  return q;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const SymmetricModel model = homogeneousModel(N);
  SymmetricData data(model);
  const VecX q = randomPosture(N);
  for (auto _ : state) {
    forwardKinematics(model, data, q);
    benchmark::DoNotOptimize(data.p_A);
  }
  state.SetComplexityN(N);
}

void BM_Jacobian(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const SymmetricModel model = homogeneousModel(N);
  SymmetricData data(model);
  const VecX q = randomPosture(N);
  for (auto _ : state) {
    computeJacobian(model, data, q);
    benchmark::DoNotOptimize(data.J_v.data());
  }
  state.SetComplexityN(N);
}

// One resolved-rate step of Eq. 43: forward kinematics + J_v + rate solve.
void BM_JacobianAndRateSolve(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const SymmetricModel model = homogeneousModel(N);
  SymmetricData data(model);
  const VecX q = randomPosture(N);
  VecX qdot(N);
  const Vec2 v(0.03, -0.01);
  for (auto _ : state) {
    computeJacobian(model, data, q);
    solveRate(data, v, qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
  state.SetComplexityN(N);
}

}  // namespace

BENCHMARK(BM_ForwardKinematics)->RangeMultiplier(2)->Range(2, 1024)->Complexity(benchmark::oN);
BENCHMARK(BM_Jacobian)->RangeMultiplier(2)->Range(2, 1024)->Complexity(benchmark::oN);
BENCHMARK(BM_JacobianAndRateSolve)->RangeMultiplier(2)->Range(2, 1024)->Complexity(benchmark::oN);
