// The small-system KKT solver inside Ipopt (planner/kkt_solver.hpp, IpoptOptions::kkt_solver)
// against MUMPS on the shipped problems: the same plans (docs/physics.md §10 "The small-system KKT
// solver").
#include "planner/ipopt_solver.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace symdock;

namespace {

DockingProblem load(const std::string& name) {
  return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml");
}

/// A plan with the given kkt_solver; `used` is the solver the last Ipopt solve took.
PlanResult planWith(const DockingProblem& p, PlanningSpec::Objective objective, const std::string& kkt,
                    std::string* used = nullptr) {
  IpoptOptions io;
  io.kkt_solver = kkt;
  IpoptSolver solver(io);
  PlanOptions o;
  o.objective = objective;
  o.solver = &solver;
  PlanResult r = plan(p, o);
  if (used) *used = solver.lastKktSolver();
  return r;
}

/// The same status, T to 1e-9 and the same number of Ipopt iterations with either KKT solver.
void expectSamePlan(const std::string& name, PlanningSpec::Objective objective, const std::string& kkt) {
  const DockingProblem p = load(name);
  const PlanResult mumps = planWith(p, objective, "mumps");
  std::string used;
  const PlanResult small = planWith(p, objective, kkt, &used);
  EXPECT_EQ(used, "small") << name;
  const char* what = objective == PlanningSpec::Objective::Time ? "time" : "impact";
  ASSERT_EQ(mumps.status, PlanStatus::Planned) << name << " " << what << ": " << mumps.message;
  ASSERT_EQ(small.status, mumps.status) << name << " " << what << ": " << small.message;
  ASSERT_TRUE(mumps.optimization && small.optimization);
  const OptimizationResult& a = *mumps.optimization;
  const OptimizationResult& b = *small.optimization;
  std::printf("%-22s %-6s T %.10f / %.10f  iterations %d / %d  optimisation %.1f / %.1f ms\n", name.c_str(), what,
              a.duration, b.duration, a.iterations, b.iterations, 1e3 * a.time, 1e3 * b.time);
  EXPECT_NEAR(b.duration, a.duration, 1e-9 * a.duration) << name << " " << what;
  EXPECT_EQ(b.iterations, a.iterations) << name << " " << what;
  EXPECT_EQ(small.validation.has_value(), mumps.validation.has_value());
}

}  // namespace

// Every shipped problem the automatic choice gives the small-system solver, both objectives.
TEST(KktIpopt, SmallProblemsPlanAsWithMumps) {
  for (const char* name : {"matunaga_four_link", "five_link_odd", "homogeneous_12_link", "fold_four_link",
                           "blocked_four_link", "obstacles_12_link"}) {
    for (const auto objective : {PlanningSpec::Objective::Time, PlanningSpec::Objective::Impact}) {
      expectSamePlan(name, objective, "auto");
    }
  }
}

// The long chains are above small_kkt_max, where "auto" is MUMPS; the small solver forced on
// chain_41_link gives the same plan as well.
TEST(KktIpopt, LongChainForcedToTheSmallSolver) {
  expectSamePlan("chain_41_link", PlanningSpec::Objective::Time, "small");
}

TEST(KktIpopt, AutomaticChoiceBySize) {
  IpoptSolver solver;
  PlanOptions o;
  o.solver = &solver;
  const PlanResult t1 = plan(load("matunaga_four_link"), o);
  ASSERT_EQ(t1.status, PlanStatus::Planned);
  EXPECT_EQ(solver.lastKktSolver(), "small");
  IpoptOptions io;
  io.small_kkt_max = 10;
  IpoptSolver big(io);
  o.solver = &big;
  const PlanResult t2 = plan(load("matunaga_four_link"), o);
  ASSERT_EQ(t2.status, PlanStatus::Planned);
  EXPECT_EQ(big.lastKktSolver(), "mumps");
  EXPECT_NEAR(t2.optimization->duration, t1.optimization->duration, 1e-9 * t1.optimization->duration);
  IpoptOptions bad;
  bad.kkt_solver = "ma57";
  EXPECT_THROW(IpoptSolver{bad}, std::runtime_error);
}
