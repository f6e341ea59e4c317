// symdock — the thin Ipopt adapter of the collocation transcription, which knows no solver.
// Only ipopt_solver.cpp knows Ipopt, and it is the Ipopt module libsymdock_ipopt.so
// (planner/ipopt_module_detail.hpp, docs/architecture.md "The run-time modules"), which the first
// IpoptSolver loads: the core (planner/ipopt_client.cpp) and its callers link no Ipopt, MUMPS or
// SCOTCH and need no Ipopt include path. The solver's settings and why:
// docs/physics.md §10 "Solver"; their measured effect: docs/benchmarks.md "Where the planner's time went".
//
// One IpoptApplication is created and initialised once per IpoptSolver and reused for every
// solve (Ipopt's application set-up and option parsing are paid once).
// Each solve hands Ipopt a fresh TNLP over the given CollocationProblem via OptimizeTNLP (never
// ReOptimizeTNLP, which throws with a new TNLP object).
//
// Hessian: hessian_approximation = exact by default, from CollocationProblem::hessianValues()
// (planner/collocation_hessian.cpp); limited-memory (L-BFGS) with IpoptOptions::exact_hessian = false.
// Barrier: with the exact Hessian, mu_strategy monotone from mu_init = 1e-3. KKT systems: the
// small-system solver (planner/kkt_solver.hpp, as Ipopt's ma27) up to small_kkt_max variables plus
// rows, else MUMPS with SCOTCH's ordering (mumps_pivot_order 3) on one SCOTCH thread
// (docs/physics.md §10 "Solver", "The small-system KKT solver").
//
// Status mapping (Ipopt ApplicationReturnStatus -> OptimizationStatus):
//   Solve_Succeeded, Solved_To_Acceptable_Level            -> Converged (then re-checked: the
//        unscaled max constraint violation must be <= IpoptOptions::max_violation, else Failed)
//   Infeasible_Problem_Detected, Restoration_Failed (with infeasible end point),
//   Search_Direction_Becomes_Too_Small with infeasible end point -> Infeasible
//   Maximum_Iterations_Exceeded, Maximum_CpuTime_Exceeded   -> IterationLimit
//   everything else (and exceptions)                        -> Failed
// A non-converged result never carries a trajectory (OptimizationResult::trajectory is empty).
// Threads. One IpoptSolver is used by one thread at a time (any thread); several may live in
// several threads. Every call into MUMPS (process-global state) is serialised by one process-wide
// mutex: OptimizeTNLP, the destructor and, defensively, the constructor (docs/architecture.md
// "Threads and determinism"). Ipopt 3.11 measures max_cpu_time as the process's CPU time, which
// concurrent threads advance as well.
#pragma once

#include "planner/collocation.hpp"
#include "planner/trajectory.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <memory>
#include <string>
#include <vector>

namespace symdock {

struct IpoptOptions {
  double tol = 1e-8;                ///< Ipopt "tol"
  double acceptable_tol = 1e-6;     ///< Ipopt "acceptable_tol"
  int max_iter = 1000;              ///< Ipopt "max_iter"
  double max_cpu_time = 30.0;       ///< Ipopt "max_cpu_time" [s] (a Numeric option)
  double constr_viol_tol = 1e-7;    ///< Ipopt "constr_viol_tol" (unscaled)
  int print_level = 0;              ///< Ipopt "print_level" (0: silent; "sb" = yes always)
  /// Ipopt "limited_memory_max_history" (L-BFGS only). Ipopt's default 6 leaves the hardest shipped
  /// impact problem (homogeneous_12_link) at the iteration limit; 12 converges, a longer history
  /// converges in fewer but slower iterations (docs/benchmarks.md).
  int lbfgs_history = 12;
  /// true: Ipopt's hessian_approximation = exact with CollocationProblem::hessianValues() (the
  /// default); false: limited-memory (L-BFGS, lbfgs_history). See the file comment.
  bool exact_hessian = true;
  std::string mu_strategy = "monotone";  ///< Ipopt "mu_strategy" (file comment)
  double mu_init = 1e-3;                 ///< Ipopt "mu_init"
  /// Ipopt "mumps_pivot_order" (3: SCOTCH; 0: AMD; 4: PORD; 7: MUMPS chooses). SCOTCH's nested
  /// dissection gives MUMPS few, larger fronts (Table 1's KKT: 26 against PORD's 285), whose
  /// per-front cost dominates these small systems (docs/benchmarks.md "Where the planner's time went").
  int mumps_pivot_order = 3;
  /// The KKT solver: "auto" (the default: the small-system solver, planner/kkt_solver.hpp, when the
  /// NLP has at most `small_kkt_max` variables plus rows, else MUMPS), "mumps" or "small" (always the
  /// small-system solver). docs/physics.md §10 "The small-system KKT solver".
  std::string kkt_solver = "auto";
  int small_kkt_max = 1500;
  /// The small-system solver's threshold u (Ipopt's ma27_pivtol) and the largest u Ipopt may raise
  /// it to when a solve is not accurate enough (ma27_pivtolmax).
  double small_kkt_pivtol = 1e-6;
  double small_kkt_pivtolmax = 0.1;
  /// Ipopt "mumps_mem_percent": MUMPS's workspace beyond its own estimate [%] (Ipopt's default
  /// 1000 allocates 10x the estimate at every factorization; when a factorization runs out, Ipopt
  /// raises it and refactors). 100 avoids paying page faults for the oversized workspace on long
  /// chains.
  int mumps_mem_percent = 100;
  /// Ipopt "min_refinement_steps": iterative refinement steps after every back-solve even when the
  /// residual is already small (Ipopt's default 1). With the exact Hessian the first solve is
  /// accurate, so the forced step only costs MUMPS calls (whose per-call overhead dominates small
  /// systems) without changing iterations or T. Refinement still runs when the residual test asks
  /// for it (max_refinement_steps stays 10).
  int min_refinement_steps = 0;
  /// An Ipopt options file read after the options above (they can be overridden there, e.g. for
  /// print_timing_statistics); "" (the default): none, not even an "ipopt.opt" in the working directory.
  std::string options_file;
  bool derivative_test = false;     ///< Ipopt "derivative_test" = first-order (debugging)
  double derivative_test_tol = 1e-4;
  /// A solve reported as converged is accepted only if the unscaled violation at the returned
  /// point is at most this (bounds and rows).
  double max_violation = 1e-6;
};

class IpoptSolver {
 public:
  /// Creates and initialises the one IpoptApplication. Throws std::runtime_error if Ipopt rejects
  /// an option or fails to initialise, module_detail::ModuleError (exit 20) when the Ipopt module
  /// cannot be loaded.
  explicit IpoptSolver(const IpoptOptions& options = {});
  ~IpoptSolver();
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  /// Solves the transcription from problem.initialGuess(). Expected failures come back as a
  /// status (never thrown); see the file comment. Once `deadline` has expired (its budget or its
  /// stop flag), the next evaluation of a derivative or Ipopt's intermediate callback stops the
  /// solve: OptimizationStatus::Failed without the result's measurements, and the caller checks
  /// the deadline.
  OptimizationResult solve(CollocationProblem& problem, const Deadline& deadline = {});
  const IpoptOptions& options() const { return options_; }
  int solves() const { return solves_; }  ///< number of solve() calls on this application
  /// The KKT solver the last solve() used: "small" or "mumps" ("" before the first).
  const std::string& lastKktSolver() const { return last_kkt_solver_; }

 private:
  struct Impl;
  IpoptOptions options_;
  std::unique_ptr<Impl> impl_;
  int solves_ = 0;
  std::string last_kkt_solver_;
};

/// Convenience: warm start from a waypoint path (start .. goal, e.g. the OMPL stage's output),
/// time-parameterised by PathProfile within the problem's rate and acceleration limits and
/// sampled at options.nodes knots, then transcribed and solved.
OptimizationResult optimizeTrajectory(const DockingProblem& problem, const std::vector<VecX>& waypoints,
                                      const CollocationOptions& options, IpoptSolver& solver);

}  // namespace symdock
