// The long chains plan and validate on the true dynamics with the default pipeline
// (exact Hessian, pair activation scaled with the links): chain_41_link (N = 20) with both
// objectives and chain_101_link (N = 50, two obstacles) with both. Budgets are Ipopt's own
// (iterations and its CPU limit), never the wall clock.
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace symdock;

namespace {

PlanResult planShipped(const std::string& name, PlanningSpec::Objective objective) {
  const DockingProblem p = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml");
  PlanOptions o;
  o.objective = objective;
  o.compare_resolved_rate = false;
  return plan(p, o);
}

void expectPlanned(const std::string& name, PlanningSpec::Objective objective, int max_iterations) {
  const PlanResult r = planShipped(name, objective);
  ASSERT_EQ(r.status, PlanStatus::Planned) << name << ": " << r.message;
  ASSERT_TRUE(r.optimization && r.validation);
  const OptimizationResult& o = *r.optimization;
  std::printf("[ scale    ] %s %s: T = %.4f s, %d iterations, %d variables, %d rows, nnz J %d, nnz H %d, "
              "min clearance %.4f m, final error %.2e m\n",
              name.c_str(), objective == PlanningSpec::Objective::Time ? "time" : "impact", o.duration, o.iterations,
              o.variables, o.constraints, o.jacobian_nonzeros, o.hessian_nonzeros, o.min_clearance,
              r.validation->final_error);
  EXPECT_LE(o.iterations, max_iterations);
  EXPECT_GT(o.hessian_nonzeros, 0);  // the exact Hessian is the default
  EXPECT_GE(o.min_clearance, 0.0);
  EXPECT_EQ(r.validation->status, DockingStatus::Captured);
  if (objective == PlanningSpec::Objective::Time && r.lowerBound()) {
    EXPECT_LE(*r.lowerBound(), o.duration * (1.0 + 1e-9));  // a certified bound is below the plan
  }
}

}  // namespace

// Iteration budgets: measured 22 (time, with the witness start's second solve) and 12 (impact, the
// rest arrival) for N = 20, 69 (time, both solves) and 29 (impact) for N = 50. The time budgets leave
// room for Ipopt's platform-dependent round-off, not for a different algorithm; 80 is the issue's
// goal for every impact plan.
// The returned solve is the window re-plan's: its flight arrives 0.02 mm/s above the window's upper
// side (the tracker's arrival correction, docs/flight.md §3.3, flies the planned arrival speed to
// within that), and the re-plan solves from the witness start again (71 iterations).
TEST(PlanScale, Chain41TimeOptimal) { expectPlanned("chain_41_link", PlanningSpec::Objective::Time, 75); }
TEST(PlanScale, Chain41ImpactOptimal) { expectPlanned("chain_41_link", PlanningSpec::Objective::Impact, 40); }
TEST(PlanScale, Chain101WithObstaclesTimeOptimal) { expectPlanned("chain_101_link", PlanningSpec::Objective::Time, 100); }
TEST(PlanScale, Chain101WithObstaclesImpactOptimal) {
  expectPlanned("chain_101_link", PlanningSpec::Objective::Impact, 80);
}
