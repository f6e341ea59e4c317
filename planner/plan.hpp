// symdock — the three-stage planning pipeline, plan(problem, options) -> PlanResult
// (docs/physics.md §9 "The pipeline", §10-§12):
//   1. sampling     (planner/sampling.hpp): a certified collision-free joint path start -> goal;
//      bound        (planner/bound/time_bound.hpp, time objective only, once per plan): the certified
//                   lower bound on T for the user's capture window, reported with stage 2;
//   2. optimization (planner/collocation.hpp + ipopt_solver.hpp): the time- or impact-minimal
//                   trajectory, warm-started from the path (PathProfile at options.collocation.nodes);
//   3. validation   (planner/validation.hpp): the trajectory flown on the true asymmetric dynamics.
// Each stage, and the re-plan policy between them, is a function of planner/plan_stages.hpp.
// Outcome (PlanStatus), first failing stage wins:
//   InfeasibleTarget  target outside the symmetric workspace, or no valid IK goal configuration
//                     (sampling status InfeasibleTarget) — the optimiser is NOT run;
//   NoPath            sampling found no path (NoPath, or an invalid start configuration);
//   NlpFailed         the optimiser did not converge (its result is kept for the report, never a plan);
//   ValidationFailed  the true-dynamics flight did not capture, or its certified clearance is < 0
//                     (a collision), or its contact normal speed is outside the user's capture window
//                     [v_min, v_max] (target.capture_speed, no tolerance) after the re-plans below;
//   Planned           otherwise: "planned" means FLOWN inside the window.
// Stages that did not run are std::nullopt.
// Capture window (docs/physics.md §9 "Capture window margins"). The optimiser plans inside the
// planned window [v_min + m_lo, v_max - m_hi] (CollocationOptions::capture_window), first with
// m = window_margin (v_max - v_min) on each side (m_lo = 0 without a docking axis and with v_min = 0).
// After a flight outside the user's window the plan is re-solved, at most max_window_replans times,
// with the missed side's m = max(m, window_safety_factor |delta| + window_margin (v_max - v_min)),
// delta = v_n,flown - v_n,planned; it fails when the margins would close the window. The reported
// lower bound is the one for the USER's window, so the gap includes the cost of any margin.
// Clearance (docs/physics.md §9 "Clearance from the flight"). After a flight that touched
// (clearance < 0) the plan is re-solved with the required clearance raised by window_safety_factor
// x the drop d = min clearance planned - min clearance flown, at most max_window_replans times
// (clearance_replans, planned_clearance; the window re-plans have their own count). Both kinds of
// re-plan are warm-started from the plan they replace.
// Rates between the knots (docs/physics.md §10 "Rates between the knots"): the rate and acceleration
// limits hold on the whole trajectory (CollocationOptions::rate_rows), not only at the knots.
// Retiming (docs/physics.md §10 "Retiming"). The solution is slowed uniformly (Trajectory::timeScaled)
// by retimeFactor() of its exact peaks and of the collocation's fine-resolution peak torque; everything
// downstream (validation, T, contact state, the optimisation stage's constraint violation, the
// lower-bound gap) refers to the retimed plan. When the retimed contact speed leaves the planned
// window by more than the solution's own constraint violation, the optimiser's window is narrowed on
// that side and the plan re-solved once (retime_replans; PlanResult::planned_window stays the window
// the retimed plan must meet).
// Witness start (time objective, static target; docs/physics.md §10 "Witness start"). When the first
// converged plan's T exceeds the bound's witness time by more than witness_start_gap, a path to the
// witness posture is sampled (SamplingOptions::goal_posture; skipped when the posture collides or is
// near-singular), the NLP solved from it, and the plan with the smaller T kept (witness_start; the
// iterations and time count both solves).
// Rest arrival (impact objective without a docking axis, v_min = 0, static target; docs/physics.md
// §10 "The rest arrival"): the NLP is the time objective with qdot(T) = 0 (PlanResult::rest_arrival).
// Comparison (PlanOptions::compare_resolved_rate): once the pipeline ends with any status but
// InfeasibleTarget, the symmetric resolved-rate controller is flown from the same start for
// comparison (validation.hpp compareResolvedRate); it never changes the status.
// Determinism. With a sampler that stops by its own criterion (sampling.hpp: the first solution, or
// the cost threshold) or by max_iterations, the same options give the identical plan.
// Threads. plan() may run on any number of threads at once (shared const problems and options are
// fine) and gives the serial result, under the determinism condition and when no wall-clock or
// CPU-time limit decides the outcome; PlanOptions::solver, when given, is used by one thread at a
// time, and on_stage is called on the planning thread. The process-wide state a plan touches (MUMPS,
// OMPL's output handler and seed generator) and how it is guarded: docs/architecture.md "Threads and
// determinism".
#pragma once

#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/robust_certificate.hpp"
#include "planner/sampling.hpp"
#include "planner/bound/time_bound.hpp"
#include "planner/validation.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// NotCertified: a robust plan (campaign/robust.hpp) whose docked rate could not be proven within its
/// budget; the nominal pipeline never returns it.
enum class PlanStatus { Planned, InfeasibleTarget, NoPath, NlpFailed, ValidationFailed, NotCertified };
/// "planned", "infeasible_target", "no_path", "nlp_failed", "validation_failed", "not_certified".
const char* toString(PlanStatus s);
/// The exit code of a plan status (docs/exit-codes.md): kExitSuccess only for Planned.
ExitCode planExitCode(PlanStatus s);

struct PlanOptions {
  PlanningSpec::Objective objective = PlanningSpec::Objective::Time;
  SamplingOptions sampling;        ///< planner name, seed, ...
  /// nodes, scheme, ...; pair_activation_distance 0.25 m by default here (the clearance rows of the
  /// pairs that come within 0.25 m along the warm start: an order of magnitude faster on the
  /// obstacle problems than every pair), self pairs within 0.5 of their shorter link's length
  /// (collocation.hpp). A result that collides at fine resolution with that
  /// selection is re-solved once with every pair. The torque rows are there when the warm start's
  /// peak torque reaches half of the limit; a result above the limit without them is re-solved once
  /// with them.
  CollocationOptions collocation = [] {
    CollocationOptions c;
    c.pair_activation_distance = 0.25;
    c.pair_activation_self_fraction = 0.5;  // self pairs: within half the shorter link's length
    c.torque_activation_fraction = 0.5;     // torque rows when the warm start reaches half the limit
    return c;
  }();
  IpoptOptions ipopt;              ///< used when `solver` is null
  /// Box budgets and gap of the lower-bound proof (time_bound.hpp; terminal_rest / terminal_posture
  /// follow `collocation`). The proof stops at a 0.1 % relaxation gap (the library's default is
  /// 0.5 %): time plans land within ~0.05 % of the relaxation's witness on the shipped N = 6
  /// problems, so a 0.5 % proof gap would dominate the reported gap. The contact search's
  /// best-first stage gives up after 10,000 boxes without progress (the library's 20,000): the
  /// same bounds on every problem measured, 30 % less bound time on the long chains
  /// (docs/benchmarks.md).
  ChebyshevBoundOptions bound = [] {
    ChebyshevBoundOptions b;
    b.relative_gap = 0.001;
    b.contact_stall_boxes = 10'000;
    return b;
  }();
  /// Prove the bound (time objective, when it is a branch-and-bound proof: boundNeedsProof) on a
  /// thread of its own while the optimisation starts, and wait for it where its result is first
  /// needed (the witness start's test, or the end of the first attempt); false: before the
  /// optimisation, on the calling thread. The plan is the same either way; concurrently its wall
  /// time is about max(bound, first solve) instead of their sum, for the CPU time of both
  /// (docs/architecture.md "Threads and determinism").
  bool concurrent_bound = true;
  /// The bound of an earlier plan of the same problem with the same bound options (`bound`,
  /// collocation.terminal_rest / terminal_posture), used instead of proving it again: the robust
  /// planner's re-plans (campaign/robust.hpp) take the nominal plan's. Its stage line says so. Null:
  /// proved by this plan (time objective). The caller keeps it alive during the call.
  const DockingTimeBound* known_bound = nullptr;
  /// An Ipopt application to reuse across plans (its own options apply); null: one per plan().
  IpoptSolver* solver = nullptr;
  ValidationOptions validation;
  /// Also fly the symmetric resolved-rate controller (validation.hpp compareResolvedRate, with
  /// validation.simulator) for comparison, whenever the target is inside the workspace.
  bool compare_resolved_rate = true;
  /// Margin of the first planned window as a fraction of the user's window width, in [0, 0.5), and
  /// the floor added to a re-plan's margin (file comment "Capture window").
  double window_margin = 1e-4;
  /// Absolute margins added to the first planned window's lower and upper side [m/s] (>= 0, finite;
  /// with window_margin they must leave the window open): the robust planner's speed margins
  /// (campaign/robust.hpp, docs/physics.md §14). 0 for a nominal plan.
  double speed_margin_lo = 0.0, speed_margin_hi = 0.0;
  /// Added to planning.clearance for the optimiser [m] (>= 0, finite): the robust planner's clearance
  /// margin; PlanResult::planned_clearance includes it. 0 for a nominal plan.
  double clearance_margin = 0.0;
  /// Re-plans with a tightened window when the flight's v_n leaves the user's window (file comment).
  int max_window_replans = 2;
  /// The missed side's margin after a flight outside the window: this factor times the measured
  /// deviation |v_n,flown - v_n,planned| (file comment), >= 1.
  double window_safety_factor = 1.5;
  /// The witness start (file comment) when T > (1 + witness_start_gap) x the bound's witness time;
  /// +infinity: never. >= 0.
  double witness_start_gap = 0.02;
  /// The rest arrival (file comment) for the impact objective when its impulse minimum is an arrival
  /// at rest; false: always the impact objective's NLP.
  bool rest_arrival = true;
  /// Called when a stage finishes: (stage 1..3, one-line summary). May be empty.
  std::function<void(int stage, const std::string& line)> on_stage;
  /// Wall-clock budget of the whole plan() [s], > 0 (inf: none). A steady-clock Deadline
  /// (problems/deadline.hpp) caps the sampler's time_limit and the bound's max_seconds, stops Ipopt
  /// from its intermediate callback and the flights between samples, and is checked between the
  /// stages; when it ends before the outcome is known plan() throws BudgetError (kExitBudget)
  /// naming the budget and the stage. When it ends during the resolved-rate comparison (flown
  /// once the status is known) the comparison is left out (PlanResult::resolved_rate empty). It
  /// makes the outcome depend on the machine (file comment, "Determinism"): tests use the
  /// iteration and box budgets. Every stage checks it at least every few tens of milliseconds
  /// (docs/commands.md "Budgets"): sampling in its motion checks, the bound before every box,
  /// Ipopt after every iteration, the flights at every sample.
  double max_seconds = std::numeric_limits<double>::infinity();
  /// A stop request (a front end's Ctrl-C: the CLI's SIGINT handler, Python's KeyboardInterrupt),
  /// watched with the budget by the same Deadline (problems/deadline.hpp): once *stop is true the
  /// running stage ends at its next check and plan() throws InterruptedError (kExitInterrupted)
  /// naming the stage; also during the resolved-rate comparison. nullptr: none. The flag must
  /// outlive the call.
  const std::atomic<bool>* stop = nullptr;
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
  /// Its limited variant (rate changes within max_accel dT per sample; compare_resolved_rate).
  std::optional<ResolvedRateComparison> resolved_rate_limited;
  std::optional<DockingTimeBound> bound;         ///< the bound stage (time objective only)
  /// bound->value when the stage ran and found a goal posture (a proven lower bound on T for the
  /// user's window, in every bound status); std::nullopt otherwise.
  std::optional<double> lowerBound() const {
    return bound && std::isfinite(bound->value) ? std::optional<double>(bound->value) : std::nullopt;
  }
  /// bound->scope, or why there is none.
  std::string lowerBoundScope() const {
    if (bound) return bound->scope;
    return objective == PlanningSpec::Objective::Time ? "stage not run" : "time objective only";
  }
  /// The speed window [v_min, v_max] the returned plan was optimised in (file comment) [m/s].
  Vec2 planned_window = Vec2::Zero();
  int window_replans = 0;       ///< re-plans after a flight outside the window (0..max_window_replans)
  /// Re-plans after a flight that collided (file comment "Clearance"), and the clearance the
  /// returned plan was optimised with [m] (planning.clearance when none).
  int clearance_replans = 0;
  double planned_clearance = 0.0;
  /// v_n,flown - v_n,planned of every flight that left the user's window, in order [m/s]; the
  /// missed side's margin became window_safety_factor times its |deviation| (file comment).
  std::vector<double> window_deviations;
  /// The uniform slow-down s >= 1 applied to the optimiser's solution (file comment, retimeFactor);
  /// 1 when its exact peaks were within the limits (or no converged solution).
  double retime_factor = 1.0;
  /// The plan comes from the witness start (file comment): its NLP warm-started from a path to the
  /// bound's witness posture had the smaller T.
  bool witness_start = false;
  /// The impact objective was planned as the fastest arrival at rest (PlanOptions::rest_arrival);
  /// optimization->objective is then the impulse (zero), as for any impact plan.
  bool rest_arrival = false;
  int retime_replans = 0;       ///< re-plans after a retimed contact speed left the planned window (0 or 1)
  /// The optimiser re-solved with every clearance pair (a pair left out by the activation distance
  /// collided at fine resolution).
  bool resolved_all_pairs = false;
  /// The optimiser re-solved with the torque rows (left out by the activation, the peak torque
  /// came out above the limit).
  bool resolved_torque_rows = false;
  /// The robust planner's certificate (campaign/robust.hpp planRobust); std::nullopt for a nominal
  /// plan. Status Planned with a certificate means certified; NotCertified carries how close it came.
  std::optional<RobustCertificate> robust;
  double total_time = 0.0;                       ///< wall clock of plan() [s] (planRobust: of the whole robust planner)
};

/// The smallest uniform slow-down that brings a trajectory within the joint limits (file comment):
/// s = max(1, rate / max_rate, sqrt(accel / max_accel), sqrt(torque / max_torque) when a torque
/// limit is given) times (1 + 1e-12) against round-off, and exactly 1 when every peak is within
/// its limit. Positions cannot be retimed: they are not part of it.
/// \param peaks        Trajectory::peaks() of the trajectory
/// \param peak_torque  its largest |tau| (peakTorque, or OptimizationResult::peak_torque) [N m]
double retimeFactor(const TrajectoryPeaks& peaks, double peak_torque, const JointSpec& joints);

/// Runs the pipeline (file comment). Expected failures are statuses; caller mistakes (unknown
/// sampling planner, nodes < 3, ...) throw std::invalid_argument.
PlanResult plan(const DockingProblem& problem, const PlanOptions& options = {});

}  // namespace symdock
