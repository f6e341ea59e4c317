#include "planner/plan_stages.hpp"

#include "kinematics/types.hpp"
#include "planner/text_format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace symdock {

namespace {

/// The collocation decision vector (collocation.hpp layout) of a trajectory on nlp's K nodes.
VecX decisionVector(const CollocationProblem& nlp, const Trajectory& tr) {
  VecX x(nlp.numVariables());
  x(CollocationProblem::kTimeIndex) = tr.duration();
  for (int k = 0; k < nlp.numNodes(); ++k) {
    for (int j = 0; j < nlp.dimension(); ++j) {
      x(nlp.qIndex(k, j)) = tr.knotPositions()(j, k);
      x(nlp.qdIndex(k, j)) = tr.knotVelocities()(j, k);
      x(nlp.uIndex(k, j)) = tr.knotAccelerations()(j, k);
    }
  }
  return x;
}

void checkBudget(const Deadline& deadline, const char* stage) {
  if (deadline.expired()) throwExpired(deadline, stage);
}

}  // namespace

void checkPlanOptions(const PlanOptions& options) {
  if (!(options.window_margin >= 0.0 && options.window_margin < 0.5)) {
    throw std::invalid_argument("PlanOptions.window_margin: must be in [0, 0.5)");
  }
  if (options.max_window_replans < 0) throw std::invalid_argument("PlanOptions.max_window_replans: must be >= 0");
  if (!(options.max_seconds > 0.0)) throw std::invalid_argument("PlanOptions.max_seconds: must be > 0");
  if (!(options.window_safety_factor >= 1.0 && std::isfinite(options.window_safety_factor))) {
    throw std::invalid_argument("PlanOptions.window_safety_factor: must be finite and >= 1");
  }
  if (!(options.witness_start_gap >= 0.0)) throw std::invalid_argument("PlanOptions.witness_start_gap: must be >= 0");
  for (const auto& [name, value] : {std::pair{"speed_margin_lo", options.speed_margin_lo},
                                     std::pair{"speed_margin_hi", options.speed_margin_hi},
                                     std::pair{"clearance_margin", options.clearance_margin}}) {
    if (!(value >= 0.0 && std::isfinite(value))) {
      throw std::invalid_argument(std::string("PlanOptions.") + name + ": must be finite and >= 0");
    }
  }
}

WindowMargins plannedWindowMargins(const TargetSpec& tg, const PlanOptions& options) {
  const double width = tg.capture_speed_max - tg.capture_speed_min;
  const bool signed_speed = tg.docking_axis.has_value() || tg.capture_speed_min > 0.0;
  WindowMargins m;
  m.lo = (signed_speed ? options.window_margin * width : 0.0) + options.speed_margin_lo;
  m.hi = options.window_margin * width + options.speed_margin_hi;
  if (m.lo + m.hi >= width) {
    throw std::invalid_argument(strf("PlanOptions.speed_margin_lo/hi: the margins (%g, %g m/s) close the capture window "
                                     "[%g, %g] m/s", m.lo, m.hi, tg.capture_speed_min, tg.capture_speed_max));
  }
  return m;
}

namespace {

/// The witness start of a converged first plan `a` (plan.hpp "Witness start"), when it is far enough
/// above the witness time; keeps the faster plan in `a`.
void tryWitnessStart(const DockingProblem& problem, const DockingProblem& nlp_problem, const CollocationOptions& copt,
                     IpoptSolver& solver, const Deadline& deadline, const WitnessStartInputs& w,
                     const DockingTimeBound& bound, const StageReport& report, AttemptOptimization& a) {
  OptimizationResult& opt = a.opt;
  checkBudget(deadline, "the witness start");
  SamplingOptions wso = w.sampling;
  wso.goal_posture = bound.witness;
  const SamplingResult ws = planJointPath(problem, w.q_start, wso);
  checkBudget(deadline, "the witness start");
  if (ws.status != SamplingResult::Status::Solved) {
    report(2, strf("witness start: not tried, %s (%s)", toString(ws.status), ws.message.c_str()));
    return;
  }
  PathProfile wprofile = w.profile(ws.path);
  auto wnlp = std::make_unique<CollocationProblem>(nlp_problem, copt, wprofile.sample(copt.nodes, copt.min_duration));
  OptimizationResult wo = solver.solve(*wnlp, deadline);
  checkBudget(deadline, "optimization");
  wo.time += opt.time;
  wo.iterations += opt.iterations;
  const double t_first = opt.trajectory.duration();
  if (wo.status == OptimizationStatus::Converged && wo.trajectory.duration() < t_first) {
    report(2, strf("witness start: T = %.4f s from the bound's witness posture (relaxation %.4f s), against "
                   "%.4f s from the sampled path; kept",
                   wo.trajectory.duration(), bound.witness_time, t_first));
    a.nlp = std::move(wnlp);
    opt = std::move(wo);
    a.witness_start = true;
  } else {
    report(2, strf("witness start: %s, T = %s against %.4f s from the sampled path; not kept", toString(wo.status),
                   wo.status == OptimizationStatus::Converged ? strf("%.4f s", wo.trajectory.duration()).c_str() : "none",
                   t_first));
    opt.time = wo.time;
    opt.iterations = wo.iterations;
  }
}

}  // namespace

AttemptOptimization optimizeAttempt(const DockingProblem& problem, const DockingProblem& nlp_problem,
                                    const CollocationOptions& copt,
                                    const std::function<Trajectory(const CollocationOptions&)>& warm_start,
                                    IpoptSolver& solver, const Deadline& deadline, const WitnessStartInputs* witness,
                                    const StageReport& report) {
  AttemptOptimization a;
  a.nlp = std::make_unique<CollocationProblem>(nlp_problem, copt, warm_start(copt));
  checkBudget(deadline, "optimization");
  a.opt = solver.solve(*a.nlp, deadline);
  checkBudget(deadline, "optimization");
  OptimizationResult& opt = a.opt;
  // At most one re-solve with every row the activation left out: a pair that collided at fine
  // resolution, or the torque rows when the peak torque came out above the limit.
  const bool pairs = opt.collision_between_samples && std::isfinite(copt.pair_activation_distance);
  if (pairs || opt.torque_rows_needed) {
    CollocationOptions all = copt;
    if (pairs) {
      report(2, strf("optimization: collision at fine resolution with the pairs selected within %g m; re-solving "
                     "with every pair", copt.pair_activation_distance));
      all.pair_activation_distance = std::numeric_limits<double>::infinity();
      a.resolved_all_pairs = true;
    }
    if (opt.torque_rows_needed) {
      report(2, strf("optimization: peak torque %.4g N m above the limit without the torque rows; re-solving with "
                     "them", opt.peak_torque));
      all.torque_activation_fraction = 0.0;
      a.resolved_torque_rows = true;
    }
    a.nlp = std::make_unique<CollocationProblem>(nlp_problem, all, warm_start(all));
    const double first_time = opt.time;
    const int first_iterations = opt.iterations;
    opt = solver.solve(*a.nlp, deadline);
    checkBudget(deadline, "optimization");
    opt.time += first_time;
    opt.iterations += first_iterations;
  }
  if (witness && opt.status == OptimizationStatus::Converged) {
    const DockingTimeBound* bound = witness->bound ? witness->bound() : nullptr;
    if (bound && bound->witness.size() == witness->q_start.size() &&
        opt.trajectory.duration() > (1.0 + witness->gap) * bound->witness_time) {
      tryWitnessStart(problem, nlp_problem, copt, solver, deadline, *witness, *bound, report, a);
    }
  }
  return a;
}

double retimeWithinLimits(OptimizationResult& opt, CollocationProblem& nlp, const JointSpec& joints) {
  const double s = retimeFactor(opt.trajectory.peaks(), opt.peak_torque, joints);
  if (s > 1.0) {
    opt.trajectory = opt.trajectory.timeScaled(s);
    const VecX x = decisionVector(nlp, opt.trajectory);
    opt.duration = opt.trajectory.duration();
    opt.objective = nlp.physicalObjective(x.data());
    opt.contact = nlp.contact(x.data());
    opt.max_constraint_violation = nlp.maxViolation(x.data());
    opt.peak_torque = nlp.peakTorque(opt.trajectory, nlp.options().clearance_check_samples);  // = peak / s^2
  }
  return s;
}

FlightDecision replanAfterFlight(const ValidationResult& v, const OptimizationResult& opt, const TargetSpec& tg,
                                 const PlanOptions& options, PlanResult& r, WindowMargins& margins, double& clearance) {
  if (v.status != DockingStatus::Captured) {
    return {FlightVerdict::Fail, strf("validation %s: %s", toString(v.status), v.message.c_str())};
  }
  if (v.min_clearance < 0.0) {
    // The flight came closer than planned by the tracker's deviation: re-plan with the required
    // clearance raised by window_safety_factor times that drop.
    const std::string miss = strf("validation: collision along the true motion (clearance %.4f m)", v.min_clearance);
    const double drop = opt.min_clearance - v.min_clearance;
    if (r.clearance_replans >= options.max_window_replans || !(drop > 0.0)) return {FlightVerdict::Fail, miss};
    clearance += options.window_safety_factor * drop;
    ++r.clearance_replans;
    return {FlightVerdict::ReplanClearance,
            strf("%s (planned %.4f m): re-planning with clearance %.4f m", miss.c_str(), opt.min_clearance, clearance)};
  }
  const bool below = v.normal_speed < tg.capture_speed_min, above = v.normal_speed > tg.capture_speed_max;
  if (!below && !above) return {FlightVerdict::Accept, ""};
  // The flight left the user's window: the tracker's deviation from the plan's contact speed.
  const double width = tg.capture_speed_max - tg.capture_speed_min;
  const double delta = v.normal_speed - opt.contact.normal_speed;
  r.window_deviations.push_back(delta);
  const double floor = options.window_margin * width;  // the NLP's own tolerance on the speed row
  if (below) margins.lo = std::max(margins.lo, options.window_safety_factor * -delta + floor);
  if (above) margins.hi = std::max(margins.hi, options.window_safety_factor * delta + floor);
  const std::string miss = strf("validation: contact normal speed %.5f m/s outside the capture window [%g, %g] m/s",
                                v.normal_speed, tg.capture_speed_min, tg.capture_speed_max);
  if (r.window_replans >= options.max_window_replans || margins.lo + margins.hi >= width) return {FlightVerdict::Fail, miss};
  return {FlightVerdict::ReplanWindow,
          strf("%s (planned %.5f m/s): re-planning in [%.5f, %.5f] m/s", miss.c_str(), opt.contact.normal_speed,
               tg.capture_speed_min + margins.lo, tg.capture_speed_max - margins.hi)};
}

void flyComparison(const DockingProblem& problem, const SimulatorOptions& simulator, const Deadline& deadline,
                   PlanResult& r, const StageReport& report) {
  std::optional<ResolvedRateComparison> comparison, limited;
  try {
    checkBudget(deadline, "the resolved-rate comparison");
    comparison = compareResolvedRate(problem, simulator, deadline);
    limited = compareResolvedRate(problem, simulator, deadline, true);
  } catch (const BudgetError& e) {
    report(3, std::string("comparison: not flown (") + e.what() + ")");
  }
  if (comparison && limited) r.resolved_rate_limited = std::move(limited);
  if (!comparison) return;
  r.resolved_rate = std::move(comparison);
  const ResolvedRateComparison& c = *r.resolved_rate;
  report(3, strf("comparison: resolved-rate control %s at t = %.2f s, final error %.2f mm, min clearance %.4f m%s%s%s",
                 toString(c.status), c.time, 1e3 * c.final_error, c.min_clearance,
                 c.first_unsafe_time ? strf(" (unsafe from t = %.2f s)", *c.first_unsafe_time).c_str() : "",
                 c.joint_limit_excursion > 0.0
                     ? strf(", joints up to %.2f deg beyond their limits", c.joint_limit_excursion * kRadToDeg).c_str()
                     : "",
                 c.within_accel_limit ? ""
                                      : strf(", rate steps up to %.3g rad/s^2 (max_accel %g)", c.peak_rate_change,
                                             problem.joints.max_accel).c_str()));
  if (r.resolved_rate_limited) {
    const ResolvedRateComparison& l = *r.resolved_rate_limited;
    report(3, strf("comparison: resolved-rate control within max_accel %s at t = %.2f s, final error %.2f mm, min "
                   "clearance %.4f m", toString(l.status), l.time, 1e3 * l.final_error, l.min_clearance));
  }
}

}  // namespace symdock
