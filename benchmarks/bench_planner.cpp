// Scenario benchmarks of the three-stage planner (SPEC §7): wall time end to end on one core (the
// resolved-rate comparison is not timed), with the plan's quality as counters: planned (1/0), T [s],
// the certified lower bound and the gap to it (time objective), Ipopt iterations, the validated
// final error [m], contact impulse [N s] and peak joint torque [N m]; and the scenario comparison
// against resolved-rate control (Eq. 43) flown on the same true dynamics: rr_captured (1/0),
// rr_time_s (its capture or stop time) and rr_clearance_m (its certified minimum clearance; < 0:
// it collides). Also the validated contact speed vn_flown_mps (inside the user's window when planned)
// and the window re-plans; soft-docking rows narrow target.capture_speed to [v_min, v_max].
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <benchmark/benchmark.h>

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
  if (result.lower_bound && result.optimization) {
    state.counters["lower_bound_s"] = *result.lower_bound;
    state.counters["gap_pct"] = 100.0 * (result.optimization->duration / *result.lower_bound - 1.0);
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
// Issue 8: a target whose only IK branch lies across the fold of J_v, and soft docking at 1 mm/s.
void BM_PlanFoldCrossingTime(benchmark::State& s) { runPlan(s, "fold_four_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanTable1Soft1mmTime(benchmark::State& s) {
  runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Time, 0.0, Window{0.0, 1e-3});
}
void BM_PlanTable1Soft1mmImpact(benchmark::State& s) {
  runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Impact, 0.0, Window{0.0, 1e-3});
}
void BM_PlanFoldSoftNarrowTime(benchmark::State& s) {
  runPlan(s, "fold_four_link.yaml", PlanningSpec::Objective::Time, 0.0, Window{0.5e-3, 1e-3});
}

}  // namespace

BENCHMARK(BM_PlanTable1Time)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PlanTable1Impact)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFiveLinkTime)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanObstacles12Time)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PlanObstacles12Impact)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanHomogeneous12Time)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PlanHomogeneous12Impact)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanBlockedTime)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1HalfTorque)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFoldCrossingTime)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1Soft1mmTime)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanTable1Soft1mmImpact)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFoldSoftNarrowTime)->Unit(benchmark::kMillisecond)->Iterations(3);
