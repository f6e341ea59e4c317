// symdock — the three-stage planning pipeline. See plan.hpp.
#include "planner/plan.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/deadline.hpp"
#include "planner/plan_stages.hpp"
#include "planner/text_format.hpp"
#include "planner/trajectory.hpp"

#include <chrono>
#include <functional>
#include <future>
#include <optional>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

namespace symdock {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Planned: return "planned";
    case PlanStatus::InfeasibleTarget: return "infeasible_target";
    case PlanStatus::NoPath: return "no_path";
    case PlanStatus::NlpFailed: return "nlp_failed";
    case PlanStatus::ValidationFailed: return "validation_failed";
    case PlanStatus::NotCertified: return "not_certified";
  }
  return "unknown";
}

ExitCode planExitCode(PlanStatus s) {
  switch (s) {
    case PlanStatus::Planned: return kExitSuccess;
    case PlanStatus::InfeasibleTarget: return kExitInfeasibleTarget;
    case PlanStatus::NoPath: return kExitNoPath;
    case PlanStatus::NlpFailed: return kExitNlpFailed;
    case PlanStatus::ValidationFailed: return kExitValidationFailed;
    case PlanStatus::NotCertified: return kExitNotCertified;
  }
  return kExitInternal;
}

double retimeFactor(const TrajectoryPeaks& peaks, double peak_torque, const JointSpec& joints) {
  double s = std::max({1.0, peaks.maxRate() / joints.max_rate, std::sqrt(peaks.maxAccel() / joints.max_accel)});
  if (joints.max_torque) s = std::max(s, std::sqrt(peak_torque / *joints.max_torque));
  return s > 1.0 ? s * (1.0 + 1e-12) : 1.0;
}

namespace {

/// Stage 1 (plan.hpp): the target inside the symmetric workspace, then a certified joint path. A
/// failure's status and message, or none when the path was found (r.sampling).
std::optional<std::pair<PlanStatus, std::string>> samplingStage(const DockingProblem& problem, const SymmetricModel& model,
                                                                const SamplingOptions& so, const Deadline& deadline,
                                                                PlanResult& r, const StageReport& report) {
  if (!insideWorkspace(model, problem.target.position)) {
    report(1, "sampling: target outside the symmetric workspace, not planned");
    return std::pair{PlanStatus::InfeasibleTarget, std::string("the target is outside the symmetric workspace")};
  }
  if (deadline.expired()) throwExpired(deadline, "sampling");
  r.sampling = planJointPath(problem, r.q_start, so);
  if (deadline.expired()) throwExpired(deadline, "sampling");
  const SamplingResult& sr = *r.sampling;
  switch (sr.status) {
    case SamplingResult::Status::Solved:
      report(1, strf("sampling: %s in %.1f ms, path length %.3f rad, %zu waypoints",
                     sr.path_source == SamplingResult::PathSource::StraightFirst ? "the certified straight motion"
                     : sr.path_source == SamplingResult::PathSource::StraightFallback
                         ? ("the straight motion (" + sr.planner + " found no path)").c_str()
                         : (sr.planner + " solved").c_str(),
                     1e3 * sr.time, sr.path_length, sr.path.size()));
      return std::nullopt;
    case SamplingResult::Status::InfeasibleTarget:
      report(1, strf("sampling: infeasible target (%s)", sr.message.c_str()));
      return std::pair{PlanStatus::InfeasibleTarget, "infeasible target: " + sr.message};
    case SamplingResult::Status::NoPath:
    case SamplingResult::Status::InvalidStart:
      report(1, strf("sampling: %s (%s)", toString(sr.status), sr.message.c_str()));
      return std::pair{PlanStatus::NoPath, strf("no path (%s): %s", toString(sr.status), sr.message.c_str())};
  }
  return std::nullopt;
}

/// The bound stage's options (time objective, once per plan, for the user's window).
DockingTimeBoundOptions boundOptions(const PlanOptions& options, const Deadline& deadline) {
  DockingTimeBoundOptions bo;
  bo.search = options.bound;
  bo.search.max_seconds = deadline.cap(bo.search.max_seconds);
  bo.search.stop = options.stop;
  bo.terminal_rest = options.collocation.terminal_rest;
  bo.terminal_posture = options.collocation.terminal_posture;
  return bo;
}

}  // namespace

PlanResult plan(const DockingProblem& problem_in, const PlanOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const StageReport report = [&options](int stage, const std::string& line) {
    if (options.on_stage) options.on_stage(stage, line);
  };
  DockingProblem problem = problem_in;
  problem.planning.objective = options.objective;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  PlanResult r;
  r.objective = options.objective;
  r.q_start = VecX(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, r.q_start);
  checkPlanOptions(options);
  if (options.known_bound && options.known_bound->witness.size() != 0 && options.known_bound->witness.size() != model.N) {
    throw std::invalid_argument(strf("PlanOptions.known_bound: a bound of another problem (a witness of %d joints, this "
                                     "problem has %d)", static_cast<int>(options.known_bound->witness.size()), model.N));
  }
  // The budget (plan.hpp PlanOptions::max_seconds): each stage stops by its own limit capped by the
  // time left, and the deadline is checked between the stages.
  const Deadline deadline(options.max_seconds, options.stop);
  const TargetSpec& tg = problem.target;
  WindowMargins margins = plannedWindowMargins(tg, options);  // checked before any stage runs

  const auto finish = [&](PlanStatus status, std::string message) {
    // The outcome is known: a budget that ends during the (optional) comparison leaves it out.
    if (options.compare_resolved_rate && status != PlanStatus::InfeasibleTarget) {
      flyComparison(problem, options.validation.simulator, deadline, r, report);
    }
    r.status = status;
    r.message = std::move(message);
    r.total_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };

  SamplingOptions so = options.sampling;
  so.time_limit = deadline.cap(so.time_limit);
  so.deadline = &deadline;
  if (const auto failed = samplingStage(problem, model, so, deadline, r, report)) return finish(failed->first, failed->second);
  // The bound stage (time objective). A branch-and-bound proof runs concurrently
  // (PlanOptions::concurrent_bound) on a thread of its own, reading only `problem`, r.q_start and
  // its options, while stage 2 starts; it is awaited where its result is first read: the witness
  // start's test, or the end of the first attempt. Its result is the same either way. A closed
  // form (boundNeedsProof false: microseconds) is not worth a thread.
  std::future<DockingTimeBound> pending_bound;
  const auto boundDone = [&](DockingTimeBound b, const char* whose) {
    r.bound = std::move(b);
    if (deadline.expired()) throwExpired(deadline, "the bound");
    report(2, strf("bound: T >= %.4f s (%s), %zu boxes, %.3f s%s", r.bound->value, toString(r.bound->status),
                   r.bound->boxes, r.bound->time, whose));
  };
  if (options.objective == PlanningSpec::Objective::Time) {
    const DockingTimeBoundOptions bo = boundOptions(options, deadline);
    if (options.known_bound) {
      boundDone(*options.known_bound, " (an earlier plan's proof)");
    } else if (options.concurrent_bound && boundNeedsProof(problem, bo)) {
      pending_bound = std::async(std::launch::async, [&problem, &r, bo] { return dockingTimeBound(problem, r.q_start, bo); });
    } else {
      boundDone(dockingTimeBound(problem, r.q_start, bo), "");
    }
  }
  const std::function<const DockingTimeBound*()> awaitBound = [&]() -> const DockingTimeBound* {
    if (pending_bound.valid()) boundDone(pending_bound.get(), "");
    return r.bound ? &*r.bound : nullptr;
  };

  // Stages 2 and 3, re-planned by replanAfterFlight and by the retiming (plan.hpp "Retiming": after a
  // retimed v_n left the planned window, the optimiser's window is narrowed by 1.1 times that shift).
  double retime_lo = 0.0, retime_hi = 0.0;
  // The warm starts' time parameterisation of a joint path within the per-joint limits.
  const auto profileOf = [&](const std::vector<VecX>& path) {
    return PathProfile(path, VecX::Constant(model.N, problem.joints.max_rate), VecX::Constant(model.N, problem.joints.max_accel));
  };
  const PathProfile profile = profileOf(r.sampling->path);
  std::optional<IpoptSolver> own;
  IpoptSolver& solver = options.solver ? *options.solver : own.emplace(options.ipopt);
  // The problem the optimiser sees: the user's, with planning.clearance raised after a flight that
  // collided (plan.hpp "Clearance").
  DockingProblem nlp_problem = problem;
  nlp_problem.planning.clearance += options.clearance_margin;
  r.planned_clearance = nlp_problem.planning.clearance;
  // The rest arrival (plan.hpp): the impact objective's minimum, zero, attained by arriving at rest.
  r.rest_arrival = options.rest_arrival && options.objective == PlanningSpec::Objective::Impact && !tg.docking_axis &&
                   tg.capture_speed_min == 0.0 && tg.velocity.isZero() && !options.collocation.terminal_posture;
  if (r.rest_arrival) nlp_problem.planning.objective = PlanningSpec::Objective::Time;
  // A window or clearance re-plan starts from the plan it replaces (plan.hpp "Clearance"), a first
  // solve from the path's profile.
  std::optional<Trajectory> replan_start;
  const std::function<Trajectory(const CollocationOptions&)> warmStartOf = [&](const CollocationOptions& o) {
    return replan_start ? *replan_start : profile.sample(o.nodes, o.min_duration);
  };
  // The witness start (plan.hpp): the first attempt of a time plan to a static target only.
  std::optional<WitnessStartInputs> witness;
  if (tg.velocity.isZero() && (r.bound || pending_bound.valid())) {
    witness = WitnessStartInputs{awaitBound, so, r.q_start, options.witness_start_gap, profileOf};
  }
  for (int attempt = 0;; ++attempt) {
    const Vec2 window(tg.capture_speed_min + margins.lo, tg.capture_speed_max - margins.hi);
    r.planned_window = window;
    r.window_replans = attempt - r.retime_replans - r.clearance_replans;
    CollocationOptions copt = options.collocation;
    copt.terminal_rest = copt.terminal_rest || r.rest_arrival;
    copt.capture_window = Vec2(window.x() + retime_lo, window.y() - retime_hi);
    AttemptOptimization a = optimizeAttempt(problem, nlp_problem, copt, warmStartOf, solver, deadline,
                                            attempt == 0 && witness ? &*witness : nullptr, report);
    awaitBound();
    r.resolved_all_pairs = r.resolved_all_pairs || a.resolved_all_pairs;
    r.resolved_torque_rows = r.resolved_torque_rows || a.resolved_torque_rows;
    r.witness_start = r.witness_start || a.witness_start;
    if (r.optimization) {  // a re-plan: the totals count both solves
      a.opt.time += r.optimization->time;
      a.opt.iterations += r.optimization->iterations;
    }
    r.optimization = std::move(a.opt);
    OptimizationResult& opt = *r.optimization;
    if (opt.status != OptimizationStatus::Converged || opt.trajectory.empty()) {
      r.retime_factor = 1.0;
      report(2, strf("optimization: %s (%s) after %d iterations, %.2f s", toString(opt.status), opt.ipopt_status.c_str(),
                     opt.iterations, opt.time));
      return finish(PlanStatus::NlpFailed, strf("trajectory optimisation %s: %s", toString(opt.status), opt.message.c_str()));
    }
    const double v_n_solved = opt.contact.normal_speed, violation_solved = opt.max_constraint_violation;
    r.retime_factor = retimeWithinLimits(opt, *a.nlp, problem.joints);
    // The rest arrival's NLP minimised T; the plan's objective is the impulse (zero at rest).
    if (r.rest_arrival) opt.objective = opt.contact.impulse;
    // The retimed contact speed must still lie in the planned window (to the optimiser's own
    // constraint violation); when the retiming moved it out, re-solve once with the optimiser's
    // window narrowed by the shift (plan.hpp "Retiming").
    const double v_n = opt.contact.normal_speed, tol = std::max(violation_solved, 1e-9);
    if ((v_n < window.x() - tol || v_n > window.y() + tol) && std::abs(v_n - v_n_solved) > tol && r.retime_replans == 0) {
      const double shift = 1.1 * std::abs(v_n - v_n_solved) + tol;
      if (v_n < window.x()) retime_lo += shift;
      if (v_n > window.y()) retime_hi += shift;
      if (window.x() + retime_lo < window.y() - retime_hi) {
        report(2, strf("optimization: retimed by %.9f, v_n = %.6f m/s left the planned window [%.6f, %.6f] m/s; "
                       "re-solving with the optimiser's window [%.6f, %.6f] m/s", r.retime_factor, v_n, window.x(),
                       window.y(), window.x() + retime_lo, window.y() - retime_hi));
        ++r.retime_replans;
        continue;
      }
    }
    report(2, strf("optimization: converged in %d iterations, %.2f s, T = %.3f s%s, retimed by %.9f, v_n = %.5f m/s in the planned "
                   "window [%.5f, %.5f] m/s, impulse %.4g N s%s, min clearance %.4f m",
                   opt.iterations, opt.time, opt.duration,
                   r.lowerBound() ? strf(" (lower bound %.3f s)", *r.lowerBound()).c_str() : "", r.retime_factor,
                   opt.contact.normal_speed, window.x(), window.y(), opt.contact.impulse,
                   r.rest_arrival ? " (the rest arrival)" : "", opt.min_clearance));

    // Stage 3: validation on the true dynamics, then the re-plan policy.
    const auto tv = std::chrono::steady_clock::now();
    r.validation = validatePlan(problem, opt.trajectory, options.validation, deadline);
    const double tv_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
    const ValidationResult& v = *r.validation;
    report(3, strf("validation: %s at t = %.2f s in %.2f s, final error %.2f mm, v_n = %.5f m/s, "
                   "impulse %.4g N s, min clearance %.4f m, frame rotation %.4f deg, min sigma %.3g m/rad",
                   toString(v.status), v.time, tv_s, 1e3 * v.final_error, v.normal_speed, v.impulse, v.min_clearance,
                   v.frame_rotation * kRadToDeg, v.min_sigma));
    const FlightDecision d = replanAfterFlight(v, opt, tg, options, r, margins, nlp_problem.planning.clearance);
    if (d.verdict == FlightVerdict::Accept) break;
    if (d.verdict == FlightVerdict::Fail) return finish(PlanStatus::ValidationFailed, d.message);
    r.planned_clearance = nlp_problem.planning.clearance;
    replan_start = opt.trajectory;
    report(3, d.message);
  }
  return finish(PlanStatus::Planned, "planned and validated on the true dynamics");
}

}  // namespace symdock
