// Scenario benchmarks of the three-stage planner (SPEC §7): wall time end to end on one core, with
// the plan's quality as counters: planned (1/0), T [s], the certified lower bound and the gap to it
// (time objective), Ipopt iterations, the validated final error [m] and contact impulse [N s].
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <benchmark/benchmark.h>

#include <string>

using namespace symdock;

namespace {

void runPlan(benchmark::State& state, const std::string& file, PlanningSpec::Objective objective) {
  const DockingProblem problem = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + file);
  IpoptSolver solver(IpoptOptions{});  // one application for every iteration, as a service would
  PlanOptions options;
  options.objective = objective;
  options.solver = &solver;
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
  if (result.validation) state.counters["final_error_m"] = result.validation->final_error;
}

void BM_PlanTable1Time(benchmark::State& s) { runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanTable1Impact(benchmark::State& s) { runPlan(s, "matunaga_four_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanFiveLinkTime(benchmark::State& s) { runPlan(s, "five_link_odd.yaml", PlanningSpec::Objective::Time); }
void BM_PlanObstacles12Time(benchmark::State& s) { runPlan(s, "obstacles_12_link.yaml", PlanningSpec::Objective::Time); }
void BM_PlanObstacles12Impact(benchmark::State& s) { runPlan(s, "obstacles_12_link.yaml", PlanningSpec::Objective::Impact); }
void BM_PlanHomogeneous12Time(benchmark::State& s) { runPlan(s, "homogeneous_12_link.yaml", PlanningSpec::Objective::Time); }

}  // namespace

BENCHMARK(BM_PlanTable1Time)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PlanTable1Impact)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanFiveLinkTime)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PlanObstacles12Time)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PlanObstacles12Impact)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanHomogeneous12Time)->Unit(benchmark::kMillisecond)->Iterations(2);
