// symdock — the three-stage planning pipeline of SPEC §7:
//   1. sampling     (planner/sampling.hpp): a certified collision-free joint path start -> goal;
//   2. optimization (planner/collocation.hpp + ipopt_solver.hpp): the time- or impact-minimal
//                   trajectory, warm-started from the path (PathProfile at options.collocation.nodes);
//   3. validation   (planner/validation.hpp): the trajectory flown on the true asymmetric dynamics.
// Outcome (PlanStatus), first failing stage wins:
//   InfeasibleTarget  target outside the symmetric workspace, or no valid IK goal configuration
//                     (sampling status InfeasibleTarget) — the optimiser is NOT run;
//   NoPath            sampling found no path (NoPath, or an invalid start configuration);
//   NlpFailed         the optimiser did not converge (its result is kept for the report, never a plan);
//   ValidationFailed  the true-dynamics flight did not capture, or its certified clearance is < 0
//                     (a collision), or its contact normal speed is outside the capture window
//                     [v_min - speed_tolerance, v_max + speed_tolerance];
//   Planned           otherwise.
// Comparison (PlanOptions::compare_resolved_rate): once the pipeline ends with any status but
// InfeasibleTarget, the symmetric resolved-rate controller is flown from the same start for
// comparison (validation.hpp compareResolvedRate); it never changes the status.
// Stages that did not run are std::nullopt. Determinism: with a sampler that stops by its own
// criterion (sampling.hpp: the first solution, or the cost threshold) or by max_iterations, the same
// options give the identical plan (Ipopt and the simulation are deterministic).
#pragma once

#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/sampling.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <functional>
#include <optional>
#include <string>

namespace symdock {

enum class PlanStatus { Planned, InfeasibleTarget, NoPath, NlpFailed, ValidationFailed };
/// "planned", "infeasible_target", "no_path", "nlp_failed", "validation_failed".
const char* toString(PlanStatus s);

struct PlanOptions {
  PlanningSpec::Objective objective = PlanningSpec::Objective::Time;
  SamplingOptions sampling;        ///< planner name, seed, ...
  /// nodes, scheme, ...; pair_activation_distance 0.25 m by default here (the clearance rows of the
  /// pairs that come within 0.25 m along the warm start; measured: obstacles_12_link impact 13.3 s
  /// with every pair, 1.3 s with these). A result that collides at fine resolution with that
  /// selection is re-solved once with every pair.
  CollocationOptions collocation = [] {
    CollocationOptions c;
    c.pair_activation_distance = 0.25;
    return c;
  }();
  IpoptOptions ipopt;              ///< used when `solver` is null
  /// An Ipopt application to reuse across plans (its own options apply); null: one per plan().
  IpoptSolver* solver = nullptr;
  ValidationOptions validation;
  /// Also fly the symmetric resolved-rate controller (validation.hpp compareResolvedRate, with
  /// validation.simulator) for comparison, whenever the target is inside the workspace.
  bool compare_resolved_rate = true;
  /// Tolerance on the capture window of the validated contact normal speed [m/s]; negative:
  /// 0.1 * target.capture_speed_max (zero-order hold of the last sample and the feedback change
  /// the arrival speed slightly from the plan's).
  double speed_tolerance = -1.0;
  /// Called when a stage finishes: (stage 1..3, one-line summary). May be empty.
  std::function<void(int stage, const std::string& line)> on_stage;
};

struct PlanResult {
  PlanStatus status = PlanStatus::NoPath;
  std::string message;
  PlanningSpec::Objective objective = PlanningSpec::Objective::Time;
  VecX q_start;                                  ///< symmetric start posture (size N)
  std::optional<SamplingResult> sampling;
  std::optional<OptimizationResult> optimization;
  std::optional<ValidationResult> validation;
  std::optional<ResolvedRateComparison> resolved_rate;  ///< the baseline (compare_resolved_rate)
  /// Certified lower bound on T (time objective, when certified for the NLP's whole terminal set:
  /// CollocationProblem::lowerBoundCertified()); std::nullopt otherwise.
  std::optional<double> lower_bound;
  std::string lower_bound_scope;                 ///< the scope text (or why there is none)
  double total_time = 0.0;                       ///< wall clock of plan() [s]
};

/// Runs the pipeline (file comment). Expected failures are statuses; caller mistakes (unknown
/// sampling planner, nodes < 3, ...) throw std::invalid_argument.
PlanResult plan(const DockingProblem& problem, const PlanOptions& options = {});

}  // namespace symdock
