// symdock — the three-stage planning pipeline. See plan.hpp.
#include "planner/plan.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/deadline.hpp"
#include "planner/trajectory.hpp"

#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

namespace symdock {

namespace {
// printf-style formatting (the planner library does not link fmt; GCC 12 has no std::format).
[[gnu::format(printf, 1, 2)]] std::string strf(const char* f, ...) {
  va_list a, b;
  va_start(a, f);
  va_copy(b, a);
  const int len = std::vsnprintf(nullptr, 0, f, a);
  va_end(a);
  std::string s(static_cast<std::size_t>(len > 0 ? len : 0), '\0');
  if (len > 0) std::vsnprintf(s.data(), s.size() + 1, f, b);
  va_end(b);
  return s;
}
}  // namespace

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
}  // namespace

PlanResult plan(const DockingProblem& problem_in, const PlanOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto report = [&options](int stage, const std::string& line) {
    if (options.on_stage) options.on_stage(stage, line);
  };

  DockingProblem problem = problem_in;
  problem.planning.objective = options.objective;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  PlanResult r;
  r.objective = options.objective;
  r.q_start = VecX(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, r.q_start);
  if (!(options.window_margin >= 0.0 && options.window_margin < 0.5)) {
    throw std::invalid_argument("PlanOptions.window_margin: must be in [0, 0.5)");
  }
  if (options.max_window_replans < 0) throw std::invalid_argument("PlanOptions.max_window_replans: must be >= 0");
  if (!(options.max_seconds > 0.0)) throw std::invalid_argument("PlanOptions.max_seconds: must be > 0");
  // The budget (plan.hpp PlanOptions::max_seconds): each stage stops by its own limit capped by the
  // time left, and the deadline is checked between the stages.
  const Deadline deadline(options.max_seconds, options.stop);
  auto checkBudget = [&deadline](const char* stage) {
    if (deadline.expired()) throwExpired(deadline, stage);
  };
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

  auto finish = [&](PlanStatus status, std::string message) {
    // The outcome is known: a budget that ends during the (optional) comparison leaves it out.
    std::optional<ResolvedRateComparison> comparison, limited;
    if (options.compare_resolved_rate && status != PlanStatus::InfeasibleTarget) {
      try {
        checkBudget("the resolved-rate comparison");
        comparison = compareResolvedRate(problem, options.validation.simulator, deadline);
        limited = compareResolvedRate(problem, options.validation.simulator, deadline, true);
      } catch (const BudgetError& e) {
        report(3, std::string("comparison: not flown (") + e.what() + ")");
      }
    }
    if (comparison && limited) r.resolved_rate_limited = std::move(limited);
    if (comparison) {
      r.resolved_rate = std::move(comparison);
      const ResolvedRateComparison& c = *r.resolved_rate;
      report(3, strf("comparison: resolved-rate control %s at t = %.2f s, final error %.2f mm, min clearance %.4f m%s%s%s",
                     toString(c.status), c.time, 1e3 * c.final_error, c.min_clearance,
                     c.first_unsafe_time ? strf(" (unsafe from t = %.2f s)", *c.first_unsafe_time).c_str() : "",
                     c.joint_limit_excursion > 0.0
                         ? strf(", joints up to %.2f deg beyond their limits", c.joint_limit_excursion * kRadToDeg).c_str()
                         : "",
                     c.within_accel_limit
                         ? ""
                         : strf(", rate steps up to %.3g rad/s^2 (max_accel %g)", c.peak_rate_change,
                                problem.joints.max_accel).c_str()));
      if (r.resolved_rate_limited) {
        const ResolvedRateComparison& l = *r.resolved_rate_limited;
        report(3, strf("comparison: resolved-rate control within max_accel %s at t = %.2f s, final error %.2f mm, min "
                       "clearance %.4f m", toString(l.status), l.time, 1e3 * l.final_error, l.min_clearance));
      }
    }
    r.status = status;
    r.message = std::move(message);
    r.total_time = elapsed();
    return r;
  };

  // The planned window's margins (plan.hpp "Capture window"), checked before any stage runs.
  const TargetSpec& tg = problem.target;
  const double width = tg.capture_speed_max - tg.capture_speed_min;
  const bool signed_speed = tg.docking_axis.has_value() || tg.capture_speed_min > 0.0;
  double margin_lo = (signed_speed ? options.window_margin * width : 0.0) + options.speed_margin_lo;
  double margin_hi = options.window_margin * width + options.speed_margin_hi;
  if (margin_lo + margin_hi >= width) {
    throw std::invalid_argument(strf("PlanOptions.speed_margin_lo/hi: the margins (%g, %g m/s) close the capture window "
                                     "[%g, %g] m/s", margin_lo, margin_hi, tg.capture_speed_min, tg.capture_speed_max));
  }

  // Stage 1: sampling. insideWorkspace is checked first (planJointPath does it too, before any IK).
  if (!insideWorkspace(model, problem.target.position)) {
    report(1, "sampling: target outside the symmetric workspace, not planned");
    return finish(PlanStatus::InfeasibleTarget, "the target is outside the symmetric workspace");
  }
  checkBudget("sampling");
  SamplingOptions so = options.sampling;
  so.time_limit = deadline.cap(so.time_limit);
  so.deadline = &deadline;
  SamplingResult sr = planJointPath(problem, r.q_start, so);
  checkBudget("sampling");
  r.sampling = sr;
  switch (sr.status) {
    case SamplingResult::Status::Solved:
      report(1, strf("sampling: %s in %.1f ms, path length %.3f rad, %zu waypoints",
                     sr.straight_motion ? ("the straight motion (" + sr.planner + " found no path)").c_str()
                                        : (sr.planner + " solved").c_str(),
                     1e3 * sr.time, sr.path_length, sr.path.size()));
      break;
    case SamplingResult::Status::InfeasibleTarget:
      report(1, strf("sampling: infeasible target (%s)", sr.message.c_str()));
      return finish(PlanStatus::InfeasibleTarget, "infeasible target: " + sr.message);
    case SamplingResult::Status::NoPath:
    case SamplingResult::Status::InvalidStart:
      report(1, strf("sampling: %s (%s)", toString(sr.status), sr.message.c_str()));
      return finish(PlanStatus::NoPath, strf("no path (%s): %s", toString(sr.status), sr.message.c_str()));
  }

  // The bound stage: once, for the time objective, for the user's window (bound/time_bound.hpp).
  if (options.objective == PlanningSpec::Objective::Time) {
    DockingTimeBoundOptions bo;
    bo.search = options.bound;
    bo.search.max_seconds = deadline.cap(bo.search.max_seconds);
    bo.search.stop = options.stop;
    bo.terminal_rest = options.collocation.terminal_rest;
    bo.terminal_posture = options.collocation.terminal_posture;
    r.bound = dockingTimeBound(problem, r.q_start, bo);
    checkBudget("the bound");
    report(2, strf("bound: T >= %.4f s (%s), %zu boxes, %.3f s", r.bound->value, toString(r.bound->status),
                   r.bound->boxes, r.bound->time));
  }

  // Stages 2 and 3: the optimiser plans inside the planned window (plan.hpp "Capture window"), the
  // tracker flies it; at most max_window_replans re-plans with the missed side's margin sized by the
  // measured deviation.
  // Retiming changes v_n (v_n / s for a static target): after a retimed v_n left the planned window,
  // the optimiser's window is narrowed by 1.1 times that shift so that the re-solved, retimed plan
  // lands inside the planned window (plan.hpp "Retiming").
  double retime_lo = 0.0, retime_hi = 0.0;
  // The warm starts' time parameterisation of a joint path within the per-joint limits.
  const auto profileOf = [&](const std::vector<VecX>& path) {
    return PathProfile(path, VecX::Constant(model.N, problem.joints.max_rate),
                       VecX::Constant(model.N, problem.joints.max_accel));
  };
  const PathProfile profile = profileOf(sr.path);
  std::optional<IpoptSolver> own;
  IpoptSolver& solver = options.solver ? *options.solver : own.emplace(options.ipopt);
  // The problem the optimiser sees: the user's, with planning.clearance raised after a flight that
  // collided (plan.hpp "Clearance").
  DockingProblem nlp_problem = problem;
  nlp_problem.planning.clearance += options.clearance_margin;
  r.planned_clearance = nlp_problem.planning.clearance;
  // The rest arrival (plan.hpp): without a docking axis, with v_min = 0 and a static target, the
  // impulse's minimum, zero, is attained exactly by arriving at rest; the plan is then the fastest
  // such arrival, the time objective with qdot(T) = 0.
  r.rest_arrival = options.rest_arrival && options.objective == PlanningSpec::Objective::Impact &&
                   !tg.docking_axis && tg.capture_speed_min == 0.0 && tg.velocity.isZero() &&
                   !options.collocation.terminal_posture;
  if (r.rest_arrival) nlp_problem.planning.objective = PlanningSpec::Objective::Time;
  // A window or clearance re-plan starts from the plan it replaces (plan.hpp "Clearance"), a first
  // solve from the path's profile.
  std::optional<Trajectory> replan_start;
  const auto warmStartOf = [&](const CollocationOptions& o) {
    return replan_start ? *replan_start : profile.sample(o.nodes, o.min_duration);
  };
  for (int attempt = 0;; ++attempt) {
    const Vec2 window(tg.capture_speed_min + margin_lo, tg.capture_speed_max - margin_hi);
    r.planned_window = window;
    r.window_replans = attempt - r.retime_replans - r.clearance_replans;
    CollocationOptions copt = options.collocation;
    copt.terminal_rest = copt.terminal_rest || r.rest_arrival;
    copt.capture_window = Vec2(window.x() + retime_lo, window.y() - retime_hi);
    // Stage 2: trajectory optimisation, warm-started from the path.
    std::unique_ptr<CollocationProblem> nlp = std::make_unique<CollocationProblem>(nlp_problem, copt, warmStartOf(copt));
    {
      // One IpoptApplication reused across plans when the caller provides it (MUMPS set-up is the
      // fixed cost of a solve); otherwise one for this plan.
      checkBudget("optimization");
      OptimizationResult opt = solver.solve(*nlp, deadline);
      checkBudget("optimization");
      // At most one re-solve with every row the activation left out: a pair that collided at fine
      // resolution, or the torque rows when the peak torque came out above the limit.
      const bool pairs = opt.collision_between_samples && std::isfinite(copt.pair_activation_distance);
      if (pairs || opt.torque_rows_needed) {
        CollocationOptions all = copt;
        if (pairs) {
          report(2, strf("optimization: collision at fine resolution with the pairs selected within %g m; re-solving "
                         "with every pair", copt.pair_activation_distance));
          all.pair_activation_distance = std::numeric_limits<double>::infinity();
          r.resolved_all_pairs = true;
        }
        if (opt.torque_rows_needed) {
          report(2, strf("optimization: peak torque %.4g N m above the limit without the torque rows; re-solving with "
                         "them", opt.peak_torque));
          all.torque_activation_fraction = 0.0;
          r.resolved_torque_rows = true;
        }
        nlp = std::make_unique<CollocationProblem>(nlp_problem, all, warmStartOf(all));
        const double first_time = opt.time;
        const int first_iterations = opt.iterations;
        opt = solver.solve(*nlp, deadline);
        checkBudget("optimization");
        opt.time += first_time;
        opt.iterations += first_iterations;
      }
      // The witness start (plan.hpp): a second warm start from a path to the bound's witness posture
      // when the plan stays far above the relaxation's witness time; the faster of the two is kept.
      // Static targets only: a goal posture is a path's goal only for them (sampling.hpp goal_posture).
      if (attempt == 0 && opt.status == OptimizationStatus::Converged && tg.velocity.isZero() && r.bound &&
          r.bound->witness.size() == model.N &&
          opt.trajectory.duration() > (1.0 + options.witness_start_gap) * r.bound->witness_time) {
        checkBudget("the witness start");
        SamplingOptions wso = so;
        wso.goal_posture = r.bound->witness;
        const SamplingResult ws = planJointPath(problem, r.q_start, wso);
        checkBudget("the witness start");
        if (ws.status != SamplingResult::Status::Solved) {
          report(2, strf("witness start: not tried, %s (%s)", toString(ws.status), ws.message.c_str()));
        } else {
          PathProfile wprofile = profileOf(ws.path);
          auto wnlp =
              std::make_unique<CollocationProblem>(nlp_problem, copt, wprofile.sample(copt.nodes, copt.min_duration));
          OptimizationResult wo = solver.solve(*wnlp, deadline);
          checkBudget("optimization");
          wo.time += opt.time;
          wo.iterations += opt.iterations;
          const double t_first = opt.trajectory.duration();
          if (wo.status == OptimizationStatus::Converged && wo.trajectory.duration() < t_first) {
            report(2, strf("witness start: T = %.4f s from the bound's witness posture (relaxation %.4f s), against "
                           "%.4f s from the sampled path; kept",
                           wo.trajectory.duration(), r.bound->witness_time, t_first));
            nlp = std::move(wnlp);
            opt = std::move(wo);
            r.witness_start = true;
          } else {
            report(2, strf("witness start: %s, T = %s against %.4f s from the sampled path; not kept",
                           toString(wo.status),
                           wo.status == OptimizationStatus::Converged ? strf("%.4f s", wo.trajectory.duration()).c_str()
                                                                      : "none",
                           t_first));
            opt.time = wo.time;
            opt.iterations = wo.iterations;
          }
        }
      }
      if (r.optimization) {  // a re-plan: the totals count both solves
        opt.time += r.optimization->time;
        opt.iterations += r.optimization->iterations;
      }
      r.optimization = std::move(opt);
    }
    OptimizationResult& opt = *r.optimization;
    if (opt.status != OptimizationStatus::Converged || opt.trajectory.empty()) {
      r.retime_factor = 1.0;
      report(2, strf("optimization: %s (%s) after %d iterations, %.2f s", toString(opt.status),
                     opt.ipopt_status.c_str(), opt.iterations, opt.time));
      return finish(PlanStatus::NlpFailed,
                    strf("trajectory optimisation %s: %s", toString(opt.status), opt.message.c_str()));
    }
    // Retiming (plan.hpp): the exact peaks of the optimiser's interpolant within every joint limit.
    const double v_n_solved = opt.contact.normal_speed, violation_solved = opt.max_constraint_violation;
    r.retime_factor = retimeFactor(opt.trajectory.peaks(), opt.peak_torque, problem.joints);
    if (r.retime_factor > 1.0) {
      opt.trajectory = opt.trajectory.timeScaled(r.retime_factor);
      const VecX x = decisionVector(*nlp, opt.trajectory);
      opt.duration = opt.trajectory.duration();
      opt.objective = nlp->physicalObjective(x.data());
      opt.contact = nlp->contact(x.data());
      opt.max_constraint_violation = nlp->maxViolation(x.data());
      opt.peak_torque = nlp->peakTorque(opt.trajectory, nlp->options().clearance_check_samples);  // = peak / s^2
    }
    // The rest arrival's NLP minimised T; the plan's objective is the impact objective, whose
    // physical value is the impulse (zero at rest).
    if (r.rest_arrival) opt.objective = opt.contact.impulse;
    // The retimed contact speed must still lie in the planned window (to the optimiser's own
    // constraint violation); when the retiming moved it out, re-solve once with the optimiser's
    // window narrowed by the shift (plan.hpp).
    const double v_n = opt.contact.normal_speed, tol = std::max(violation_solved, 1e-9);
    if ((v_n < window.x() - tol || v_n > window.y() + tol) && std::abs(v_n - v_n_solved) > tol &&
        r.retime_replans == 0) {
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
                   r.lowerBound() ? strf(" (lower bound %.3f s)", *r.lowerBound()).c_str() : "",
                   r.retime_factor, opt.contact.normal_speed, window.x(), window.y(), opt.contact.impulse,
                   r.rest_arrival ? " (the rest arrival)" : "", opt.min_clearance));

    // Stage 3: validation on the true dynamics.
    const auto tv = std::chrono::steady_clock::now();
    r.validation = validatePlan(problem, opt.trajectory, options.validation, deadline);
    const double tv_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
    const ValidationResult& v = *r.validation;
    report(3, strf("validation: %s at t = %.2f s in %.2f s, final error %.2f mm, v_n = %.5f m/s, "
                   "impulse %.4g N s, min clearance %.4f m, frame rotation %.4f deg, min sigma %.3g m/rad",
                   toString(v.status), v.time, tv_s, 1e3 * v.final_error, v.normal_speed, v.impulse,
                   v.min_clearance, v.frame_rotation * kRadToDeg, v.min_sigma));
    if (v.status != DockingStatus::Captured) {
      return finish(PlanStatus::ValidationFailed, strf("validation %s: %s", toString(v.status), v.message.c_str()));
    }
    if (v.min_clearance < 0.0) {
      // The flight came closer than planned by the tracker's deviation: re-plan with the required
      // clearance raised by window_safety_factor times that drop (plan.hpp "Clearance").
      const std::string miss = strf("validation: collision along the true motion (clearance %.4f m)", v.min_clearance);
      const double drop = opt.min_clearance - v.min_clearance;
      if (r.clearance_replans >= options.max_window_replans || !(drop > 0.0)) {
        return finish(PlanStatus::ValidationFailed, miss);
      }
      nlp_problem.planning.clearance += options.window_safety_factor * drop;
      r.planned_clearance = nlp_problem.planning.clearance;
      ++r.clearance_replans;
      replan_start = opt.trajectory;
      report(3, strf("%s (planned %.4f m): re-planning with clearance %.4f m", miss.c_str(), opt.min_clearance,
                     nlp_problem.planning.clearance));
      continue;
    }
    const bool below = v.normal_speed < tg.capture_speed_min, above = v.normal_speed > tg.capture_speed_max;
    if (!below && !above) break;
    // The flight left the user's window: the tracker's deviation from the plan's contact speed.
    const double delta = v.normal_speed - opt.contact.normal_speed;
    r.window_deviations.push_back(delta);
    const double floor = options.window_margin * width;  // the NLP's own tolerance on the speed row
    if (below) margin_lo = std::max(margin_lo, options.window_safety_factor * -delta + floor);
    if (above) margin_hi = std::max(margin_hi, options.window_safety_factor * delta + floor);
    const std::string miss = strf("validation: contact normal speed %.5f m/s outside the capture window [%g, %g] m/s",
                                  v.normal_speed, tg.capture_speed_min, tg.capture_speed_max);
    if (r.window_replans >= options.max_window_replans || margin_lo + margin_hi >= width) {
      return finish(PlanStatus::ValidationFailed, miss);
    }
    replan_start = opt.trajectory;
    report(3, strf("%s (planned %.5f m/s): re-planning in [%.5f, %.5f] m/s", miss.c_str(), opt.contact.normal_speed,
                   tg.capture_speed_min + margin_lo, tg.capture_speed_max - margin_hi));
  }
  return finish(PlanStatus::Planned, "planned and validated on the true dynamics");
}

}  // namespace symdock
