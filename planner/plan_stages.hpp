// symdock planner — the stages plan() (planner/plan.hpp) is made of, each a function of its own:
// the options' check, the planned window's margins, the optimisation of one attempt (the solve, its
// re-solve with every row, the witness start), the retiming, the re-plan policy after a validation
// flight, and the resolved-rate comparison. The contracts are plan.hpp's file comment, by section;
// the method: docs/physics.md §9-§12.
#pragma once

#include "planner/bound/time_bound.hpp"
#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/plan.hpp"
#include "planner/sampling.hpp"
#include "planner/trajectory.hpp"
#include "planner/validation.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace symdock {

/// A stage's progress line (PlanOptions::on_stage; stage 1 sampling, 2 bound and optimisation, 3
/// validation and comparison).
using StageReport = std::function<void(int stage, const std::string& line)>;

/// Throws std::invalid_argument naming the first PlanOptions field out of its range (window_margin,
/// max_window_replans, max_seconds, window_safety_factor, witness_start_gap, the speed and clearance
/// margins).
void checkPlanOptions(const PlanOptions& options);

/// The planned window's margins below (lo) and above (hi) the user's window [m/s].
struct WindowMargins {
  double lo = 0.0, hi = 0.0;
};
/// The first attempt's margins (plan.hpp "Capture window"): window_margin (v_max - v_min) on each
/// side (below only for a signed speed: a docking axis or v_min > 0), plus speed_margin_lo / _hi.
/// Throws std::invalid_argument when they close the window.
WindowMargins plannedWindowMargins(const TargetSpec& target, const PlanOptions& options);

/// The witness start's inputs (plan.hpp "Witness start"): the bound with its witness, the sampling
/// options of the first path, the start, and the gap above the witness time that triggers it.
struct WitnessStartInputs {
  /// The bound (waiting for it when it is computed concurrently, PlanOptions::concurrent_bound); null
  /// when there is none.
  std::function<const DockingTimeBound*()> bound;
  SamplingOptions sampling;
  VecX q_start;
  double gap = 0.0;
  /// The warm start's time parameterisation of a joint path (PathProfile within the joint limits).
  std::function<PathProfile(const std::vector<VecX>&)> profile;
};

/// What the optimisation of one attempt did.
struct AttemptOptimization {
  OptimizationResult opt;
  std::unique_ptr<CollocationProblem> nlp;  ///< the NLP `opt` solves (the retiming re-evaluates on it)
  bool resolved_all_pairs = false;    ///< re-solved with every collision pair (a collision between samples)
  bool resolved_torque_rows = false;  ///< re-solved with the torque rows (a peak torque above the limit)
  bool witness_start = false;         ///< the witness start's plan was kept
};

/// Stage 2 of one attempt: the NLP of `nlp_problem` with `copt`, warm-started from
/// warm_start(copt), solved; at most one re-solve with every row the activation left out; then,
/// with `witness` (the first attempt of a static target's time plan only), the witness start when the
/// converged T exceeds (1 + gap) times the witness time, keeping the faster plan. Iterations and
/// times count every solve. Throws BudgetError / InterruptedError when `deadline` ends.
AttemptOptimization optimizeAttempt(const DockingProblem& problem, const DockingProblem& nlp_problem,
                                    const CollocationOptions& copt,
                                    const std::function<Trajectory(const CollocationOptions&)>& warm_start,
                                    IpoptSolver& solver, const Deadline& deadline, const WitnessStartInputs* witness,
                                    const StageReport& report);

/// Retiming (plan.hpp "Retiming"): slows `opt`'s trajectory uniformly by retimeFactor of its exact
/// peaks and peak torque, and re-evaluates its duration, objective, contact, constraint violation
/// and peak torque on `nlp` (whose evaluation work space it uses). Returns the factor (1: unchanged,
/// nothing re-evaluated).
double retimeWithinLimits(OptimizationResult& opt, CollocationProblem& nlp, const JointSpec& joints);

/// The re-plan policy after a validation flight (plan.hpp "Capture window", "Clearance").
enum class FlightVerdict {
  Accept,            ///< captured, collision-free, v_n inside the user's window: the plan
  ReplanClearance,   ///< collided: re-plan with the required clearance raised
  ReplanWindow,      ///< v_n outside the window: re-plan with the missed side's margin raised
  Fail,              ///< not captured, or no re-plan left (or the margins would close the window)
};
struct FlightDecision {
  FlightVerdict verdict = FlightVerdict::Accept;
  std::string message;  ///< why it failed or re-plans (the progress line's, PlanResult::message's text)
};
/// Decides after flight `v` of plan `opt` (the attempt's window re-plans so far in
/// r.window_replans). A clearance re-plan raises `clearance` by window_safety_factor times the drop
/// planned - flown and counts r.clearance_replans; a window re-plan records the deviation in
/// r.window_deviations and raises the missed side of `margins` to window_safety_factor |delta| +
/// window_margin (v_max - v_min) (never lowering it). Both are refused after max_window_replans of
/// their kind.
FlightDecision replanAfterFlight(const ValidationResult& v, const OptimizationResult& opt, const TargetSpec& target,
                                 const PlanOptions& options, PlanResult& r, WindowMargins& margins, double& clearance);

/// The comparison (plan.hpp "Comparison"): compareResolvedRate, the paper's law and its limited
/// variant, on `problem` with `simulator`, reported on stage 3; both left out when `deadline` ends
/// first (never an error).
void flyComparison(const DockingProblem& problem, const SimulatorOptions& simulator, const Deadline& deadline,
                   PlanResult& r, const StageReport& report);

}  // namespace symdock
