// Scenario benchmarks of the three-stage planner (docs/physics.md §9): wall time end to end, and the
// process's CPU time, which includes the bound's thread (PlanOptions::concurrent_bound; the resolved-rate
// comparison is not timed), with the plan's quality as counters: planned (1/0), T [s],
// the certified lower bound and the gap to it (time objective), Ipopt iterations, the validated
// final error [m], contact impulse [N s] and peak joint torque [N m]; and the scenario comparison
// against resolved-rate control (Eq. 43) flown on the same true dynamics: rr_captured (1/0),
// rr_time_s (its capture or stop time) and rr_clearance_m (its certified minimum clearance; < 0:
// it collides). Also the validated contact speed vn_flown_mps (inside the user's window when planned)
// and the window re-plans; soft-docking rows narrow target.capture_speed to [v_min, v_max].
#include "kinematics/symmetric_model.hpp"
#include "planner/bound/time_bound.hpp"
#include "planner/collision.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

using namespace symdock;

namespace {

struct Window {
  double v_min = -1.0, v_max = -1.0;  ///< negative: the problem's own capture window
};

void runPlan(benchmark::State& state, const std::string& file, PlanningSpec::Objective objective,
             double torque_fraction = 0.0, Window window = {}) {
  DockingProblem problem = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + file);
  if (window.v_max > 0.0) {
    problem.target.capture_speed_min = window.v_min;
    problem.target.capture_speed_max = window.v_max;
  }
  IpoptSolver solver(IpoptOptions{});  // one application for every iteration, as a service would
  PlanOptions options;
  options.objective = objective;
  options.solver = &solver;
  options.compare_resolved_rate = false;
  if (torque_fraction > 0.0) {  // a torque limit at this fraction of the unlimited plan's peak torque
    const PlanResult free = plan(problem, options);
    if (free.optimization) problem.joints.max_torque = torque_fraction * free.optimization->peak_torque;
  }
  PlanResult result;
  for (auto _ : state) {
    result = plan(problem, options);
    benchmark::DoNotOptimize(result.total_time);
  }
  state.counters["planned"] = result.status == PlanStatus::Planned ? 1.0 : 0.0;
  if (result.optimization) {
    state.counters["T_s"] = result.optimization->duration;
    state.counters["ipopt_iter"] = result.optimization->iterations;
    state.counters["impulse_Ns"] = result.optimization->contact.impulse;
  }
  if (result.lowerBound() && result.optimization) {
    state.counters["lower_bound_s"] = *result.lowerBound();
    state.counters["gap_pct"] = 100.0 * (result.optimization->duration / *result.lowerBound() - 1.0);
  }
  if (result.validation) {
    state.counters["final_error_m"] = result.validation->final_error;
    state.counters["vn_flown_mps"] = result.validation->normal_speed;
  }
  state.counters["window_replans"] = result.window_replans;
  if (result.optimization) state.counters["peak_torque_Nm"] = result.optimization->peak_torque;
  const ResolvedRateComparison rr = compareResolvedRate(problem, options.validation.simulator);
  state.counters["rr_captured"] = rr.status == DockingStatus::Captured ? 1.0 : 0.0;
  state.counters["rr_time_s"] = rr.time;
  state.counters["rr_clearance_m"] = rr.min_clearance;
}

void BM_PlanTable1Time(benchmark::State& s) { runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanTable1Impact(benchmark::State& s) { runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanFiveLinkTime(benchmark::State& s) { runPlan(s, "five_link_odd.yaml", PlanningSpec::Objective::Time); }
void BM_PlanObstacles12Time(benchmark::State& s) { runPlan(s, "obstacles_12_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanObstacles12Impact(benchmark::State& s) { runPlan(s, "obstacles_12_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanHomogeneous12Time(benchmark::State& s) { runPlan(s, "homogeneous_12_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanHomogeneous12Impact(benchmark::State& s) { runPlan(s, "homogeneous_12_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanBlockedTime(benchmark::State& s) { runPlan(s, "blocked_four_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanTable1HalfTorque(benchmark::State& s) {
  runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Time, 0.5);
}
// A target whose only IK branch lies across the fold of J_v, and soft docking at 1 mm/s.
void BM_PlanFoldCrossingTime(benchmark::State& s) { runPlan(s, "fold_four_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanTable1Soft1mmTime(benchmark::State& s) {
  runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Time, 0.0, Window{0.0, 1e-3});
}
void BM_PlanTable1Soft1mmImpact(benchmark::State& s) {
  runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Impact, 0.0, Window{0.0, 1e-3});
}
// The long chains (N = 20; N = 50 with two obstacles).
void BM_PlanChain41Time(benchmark::State& s) { runPlan(s, "chain_41_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanChain41Impact(benchmark::State& s) { runPlan(s, "chain_41_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanChain101Time(benchmark::State& s) { runPlan(s, "chain_101_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanFoldSoftNarrowTime(benchmark::State& s) {
  runPlan(s, "fold_four_link.yaml", PlanningSpec::Objective::Time, 0.0, Window{0.5e-3, 1e-3});
}

/// A homogeneous, exactly symmetric 2N-link chain scaled from homogeneous_12_link: total length 3 m,
/// uniform rods of 1 kg, the same total curvature of the start arch (-220 deg over the 2N - 1
/// joints) and the same target; obstacle-free.
DockingProblem homogeneousChain(int N) {
  DockingProblem p = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/homogeneous_12_link.yaml");
  const int n = 2 * N;
  const double l = 3.0 / n;
  p.name = "homogeneous_" + std::to_string(n) + "_link";
  p.chain.links.assign(static_cast<std::size_t>(n), Link{});
  for (Link& L : p.chain.links) {
    L.length = l;
    L.mass = 1.0;
    L.inertia = l * l / 12.0;
    L.com_from_a = 0.5;
    L.radius = 0.02 * l / 0.25;
  }
  p.initial.joints = VecX::Constant(n - 1, -220.0 / (n - 1) * kDegToRad);
  validate(p);
  return p;
}

/// Scaling table: N = state.range(0) controlled joints, time objective, wall time per
/// stage (s), Ipopt iterations, time per iteration, NLP size and Jacobian nonzeros.
void BM_PlanScaling(benchmark::State& state) {
  const DockingProblem problem = homogeneousChain(static_cast<int>(state.range(0)));
  IpoptSolver solver(IpoptOptions{});
  PlanOptions options;
  options.solver = &solver;
  options.compare_resolved_rate = false;
  PlanResult r;
  for (auto _ : state) {
    r = plan(problem, options);
    benchmark::DoNotOptimize(r.total_time);
  }
  state.counters["planned"] = r.status == PlanStatus::Planned ? 1.0 : 0.0;
  if (r.sampling) state.counters["sampling_s"] = r.sampling->time;
  if (r.bound) {
    state.counters["bound_s"] = r.bound->time;
    state.counters["bound_boxes"] = static_cast<double>(r.bound->boxes);
  }
  if (r.validation) state.counters["validated"] = r.validation->status == DockingStatus::Captured ? 1.0 : 0.0;
  if (r.optimization) {
    const OptimizationResult& o = *r.optimization;
    state.counters["optimization_s"] = o.time;
    state.counters["ipopt_iter"] = o.iterations;
    state.counters["s_per_iter"] = o.iterations > 0 ? o.time / o.iterations : 0.0;
    state.counters["variables"] = o.variables;
    state.counters["rows"] = o.constraints;
    state.counters["jac_nnz"] = o.jacobian_nonzeros;
    state.counters["hess_nnz"] = o.hessian_nonzeros;
    state.counters["T_s"] = o.duration;
  }
  if (r.lowerBound() && r.optimization) state.counters["gap_pct"] = 100.0 * (r.optimization->duration / *r.lowerBound() - 1.0);
}

/// The shipped long chains stage by stage: chain_41_link (state.range(0) = 41) or chain_101_link
/// (101), time objective, the whole `symdock plan` pipeline (the resolved-rate comparison flights
/// included, timed as rr_s: the total less the stages). Wall time per stage (s), Ipopt iterations,
/// the NLP size and the active clearance rows' share of the Jacobian.
void BM_PlanLongChainStages(benchmark::State& state) {
  const DockingProblem problem =
      loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/chain_" + std::to_string(state.range(0)) + "_link.yaml");
  IpoptSolver solver(IpoptOptions{});
  PlanOptions options;
  options.solver = &solver;
  options.objective = PlanningSpec::Objective::Time;
  PlanResult r;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    r = plan(problem, options);
    total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.total_time);
  }
  state.counters["planned"] = r.status == PlanStatus::Planned ? 1.0 : 0.0;
  double stages = 0.0;
  if (r.sampling) state.counters["sampling_s"] = r.sampling->time, stages += r.sampling->time;
  if (r.bound) {
    state.counters["bound_s"] = r.bound->time, stages += r.bound->time;
    state.counters["bound_boxes"] = static_cast<double>(r.bound->boxes);
  }
  if (r.optimization) {
    const OptimizationResult& o = *r.optimization;
    state.counters["optimization_s"] = o.time, stages += o.time;
    state.counters["ipopt_iter"] = o.iterations;
    state.counters["variables"] = o.variables;
    state.counters["rows"] = o.constraints;
    state.counters["jac_nnz"] = o.jacobian_nonzeros;
    state.counters["hess_nnz"] = o.hessian_nonzeros;
    state.counters["T_s"] = o.duration;
  }
  state.counters["rest_s"] = total - stages;
}

/// The certified bound stage alone on a shipped long chain (state.range(0) = 41 or 101), with
/// the plan's default budgets (counted in boxes: the same work on any machine).
void BM_BoundLongChain(benchmark::State& state) {
  const DockingProblem problem =
      loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/chain_" + std::to_string(state.range(0)) + "_link.yaml");
  VecX q(halfCount(problem.chain.numLinks()));
  symmetricJoints(problem.chain.numLinks(), problem.initial.joints, q);
  DockingTimeBoundOptions options;
  options.search = PlanOptions{}.bound;
  for (auto _ : state) {
    const DockingTimeBound b = dockingTimeBound(problem, q, options);
    benchmark::DoNotOptimize(b.value);
    state.counters["bound_s"] = b.value;
    state.counters["boxes"] = static_cast<double>(b.boxes);
  }
}

/// The smallest clearances of a posture (StructureChecker::certifiedRadius, the sampling stage's
/// check) on the homogeneous 2N-link arch of BM_PlanScaling (N = state.range(0)) at 64 postures
/// along a straight motion from its start, with the broad phase and (state.range(1) = 1) with
/// every pair (CollisionModel::restrictedTo): time per posture, pairs, pairs evaluated per posture.
void BM_ClearanceSummary(benchmark::State& state) {
  const DockingProblem problem = homogeneousChain(static_cast<int>(state.range(0)));
  const CollisionModel full(problem);
  std::vector<int> every(static_cast<std::size_t>(full.numPairs()));
  for (int p = 0; p < full.numPairs(); ++p) every[static_cast<std::size_t>(p)] = p;
  const CollisionModel cm = state.range(1) == 1 ? full.restrictedTo(every) : full;
  CollisionData data(cm);
  VecX q(cm.model.N), dq(cm.model.N);
  symmetricJoints(problem.chain.numLinks(), problem.initial.joints, q);
  for (int j = 0; j < cm.model.N; ++j) dq(j) = 0.002 * ((j * 7919) % 13 - 6) / 6.0;
  long long postures = 0;
  for (auto _ : state) {
    for (int s = 0; s < 64; ++s) {
      const ClearanceSummary c = clearanceSummary(cm, data, q + s * dq);
      benchmark::DoNotOptimize(c.self);
    }
    postures += 64;
  }
  state.SetItemsProcessed(postures);
  state.counters["pairs"] = cm.numPairs();
  state.counters["evaluated_per_posture"] = static_cast<double>(data.exact_pair_evaluations) / static_cast<double>(postures);
}

}  // namespace

BENCHMARK(BM_ClearanceSummary)->ArgsProduct({{5, 10, 20, 50, 100, 200}, {0, 1}});
BENCHMARK(BM_BoundLongChain)->Arg(41)->Arg(101)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanLongChainStages)->Arg(41)->Arg(101)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanScaling)->Arg(2)->Arg(6)->Arg(10)->Arg(20)->Arg(35)->Arg(50)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanTable1Time)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PlanTable1Impact)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFiveLinkTime)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanObstacles12Time)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PlanObstacles12Impact)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanHomogeneous12Time)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PlanHomogeneous12Impact)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanBlockedTime)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1HalfTorque)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFoldCrossingTime)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1Soft1mmTime)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1Soft1mmImpact)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFoldSoftNarrowTime)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanChain41Time)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanChain41Impact)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanChain101Time)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond)->Iterations(1);
