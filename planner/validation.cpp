// symdock — stage 3 of the planner: the plan flown on the true free-floating chain. See validation.hpp.
#include "planner/validation.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/problem_setup.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collision.hpp"
#include "planner/flight_tracker.hpp"
#include "problems/sampling_jitter.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace symdock {

ResolvedRateComparison compareResolvedRate(const DockingProblem& problem, const SimulatorOptions& simulator,
                                           const Deadline& deadline, bool limited) {
  const ChainModel& chain = problem.chain;
  DockingTask task = dockingTask(problem);
  // The planner's frame: obstacles and target are given in the reference frame at t = 0, which
  // validatePlan() also makes the inertial frame.
  task.initial_frame_angle = 0.0;
  if (limited) task.max_accel = problem.joints.max_accel;
  if (deadline.watched()) {
    task.on_sample = [&deadline](double t, double) {
      if (deadline.expired()) throwExpired(deadline, "the resolved-rate comparison flight", t);
    };
  }
  const DockingResult d = simulateDocking(chain, ControllerOptions{}, task, simulator);
  ResolvedRateComparison r;
  r.status = d.status;
  r.message = d.message;
  r.time = d.time;
  r.final_error = d.final_error;
  r.joint_limit_excursion = jointLimitExcursion(problem, d.trace.theta);
  r.limited = limited;
  r.peak_rate_change = d.peak_rate_change;
  r.within_accel_limit = d.peak_rate_change <= problem.joints.max_accel * (1.0 + 1e-9);
  const CollisionModel cmodel(problem);
  CollisionData cdata(cmodel);
  for (std::size_t i = 0; i < d.trace.size(); ++i) {
    const ClearanceSummary cs = pointClearances(cmodel, cdata, d.trace.points[i]);
    const double c = std::min(cs.obstacle, cs.self);
    if (c < 0.0 && !r.first_unsafe_time) r.first_unsafe_time = d.trace.t[i];
    r.min_clearance = std::min(r.min_clearance, c);
    r.t.push_back(d.trace.t[i]);
    r.end_a.push_back(d.trace.end_a[i]);
  }
  return r;
}

ValidationResult validatePlan(const DockingProblem& problem, const Trajectory& plan, const ValidationOptions& options,
                              const Deadline& deadline) {
  // The tracker is the C flight tracker (docs/flight.md §3) on the plan these options describe:
  // gain, feedback damping, terminal ramp, singular threshold and extra time are its plan's
  // constants (makeFlightPlanData checks them).
  if (plan.empty()) throw std::invalid_argument("validatePlan: the trajectory is empty or not of the symmetric model's dimension");
  return validatePlan(problem, makeFlightPlanData(problem, plan, options), plan, options, deadline);
}

ValidationResult validatePlan(const DockingProblem& problem, const FlightPlanData& flight_plan, const Trajectory& plan,
                              const ValidationOptions& options, const Deadline& deadline) {
  if (flight_plan.n_links != problem.chain.numLinks()) {
    throw std::invalid_argument("validatePlan: the onboard plan is not of this trajectory and chain");
  }
  const std::unique_ptr<FlightTracker> tracker = makeFlightTracker(flight_plan);
  return validatePlanWith(problem, flight_plan, plan, *tracker, options, deadline);
}

ValidationResult validatePlanWith(const DockingProblem& problem, const FlightPlanData& flight_plan, const Trajectory& plan,
                                  FlightTracker& tracker, const ValidationOptions& options, const Deadline& deadline,
                                  const ValidationHooks& hooks) {
  const ChainModel& chain = problem.chain;
  validate(chain);
  const SymmetricModel model = makeSymmetricModel(chain);
  const int n = chain.numLinks(), N = model.N;
  if (plan.empty() || plan.dimension() != N) {
    throw std::invalid_argument("validatePlan: the trajectory is empty or not of the symmetric model's dimension");
  }
  if (flight_plan.n_links != n || flight_plan.n_joints != N || flight_plan.numKnots() != plan.times().size()) {
    throw std::invalid_argument("validatePlan: the onboard plan is not of this trajectory and chain");
  }
  if (options.substeps < 1) throw std::invalid_argument("ValidationOptions.substeps: must be >= 1");
  const double dT = problem.control.sampling_time;
  const double T = plan.duration();
  const double t_end = T + flight_plan.extra_time;
  const double t_eps = 1e-9 * std::max(1.0, t_end);
  const double max_rate = problem.joints.max_rate;
  checkSensorErrors("validatePlan: control", problem.control.encoder_bias, problem.control.sampling_jitter, n - 1);
  JitterSequence jitter(problem.control.sampling_jitter);
  const TargetSpec& target = problem.target;

  SimulatorOptions so = options.simulator;
  so.events.clear();
  so.posture_events.clear();
  so.time_limit = std::numeric_limits<double>::infinity();
  // A single-precision tracker's rates carry its rounding (~6e-8 relative) as noise in t, below
  // which a one-step method's error estimate keeps cutting the step; the multistep Adams method
  // integrates through it (docs/physics.md §7 "Integration").
  if (so.method == IntegrationMethod::Auto && so.drive == Drive::Kinematic && tracker.real() == FlightReal::Float) {
    so.method = IntegrationMethod::Adams;
  }
  Simulator sim(chain, so);
  const VecX& theta0 = problem.initial.joints;
  sim.resetFromJoints(initialBaseAngle(chain, theta0, 0.0), theta0, VecX::Zero(n - 1));

  const CollisionModel cmodel(problem);
  CollisionData cdata(cmodel);
  Points2 P(2, n + 1), Psym(2, n + 1);
  VecX theta(n - 1), q(N);

  ValidationResult r;
  // At most one sample per shortest hold dT (1 - w), plus the first and the last.
  r.sample_t.reserve(static_cast<std::size_t>(t_end / (dT * (1.0 - problem.control.sampling_jitter.half_width))) + 3);
  double frame0 = 0.0;
  bool first = true;
  // Measures the true state at a trace point: the clearance bound, model deviation, frame
  // rotation (the measured reference frame from the true points) and the trace.
  VecX thetadot(n - 1);
  // `psidot` is read with record_joints only (the trace then has it).
  auto measureAt = [&](double t, const VecX& psi, const VecX* psidot, int mode) {
    jointPositions(chain, psi, P);
    jointAngles(psi, theta);
    if (options.record_joints) {
      jointAngles(*psidot, thetadot);  // theta is linear in psi (theta_j = psi_j - psi_{j+1}): so are the rates
      r.theta.push_back(theta);
      r.thetadot.push_back(thetadot);
      r.mode.push_back(mode);
    }
    symmetricJoints(n, theta, q);
    const double angle = modelFrameAngle(chain, P, q);
    if (first) {
      frame0 = angle;
      first = false;
    }
    r.frame_rotation = std::max(r.frame_rotation, std::abs(wrapAngle(angle - frame0)));
    const ClearanceSummary cs = pointClearances(cmodel, cdata, P);
    r.min_clearance = std::min({r.min_clearance, cs.obstacle, cs.self});
    fullChainPoints(model, q, Psym);
    r.max_model_deviation = std::max(r.max_model_deviation, (P - Psym).colwise().norm().maxCoeff());
    r.t.push_back(t);
    r.end_a.push_back(P.col(0));
    r.base_attitude.push_back(psi(0));
  };
  // Between samples the joints are driven by the tracker's own command (sdf_rate: the smooth
  // feed-forward plus the held or ramped correction, or the held feedback after T). A hold is
  // rate limited when the tracker's uniform scaling reached max_rate somewhere in it.
  bool limited = false;
  int rate_errors = 0;
  const RateSchedule schedule = [&](double tt, RefVec out) {
    if (tracker.rate(tt, out) != kFlightOk) ++rate_errors;
    if (out.size() > 0 && out.cwiseAbs().maxCoeff() >= max_rate * (1.0 - 1e-12)) limited = true;
  };
  std::vector<double> breakpoints;
  FlightOutput out;
  SymmetricData sdata(model);
  VecX q_enc(N);

  while (true) {
    const double t = sim.t();
    if (deadline.expired()) throwExpired(deadline, "the validation flight", t);
    const VecX psidot = options.record_joints ? sim.psidot() : VecX();
    measureAt(t, sim.psi(), &psidot, 0);  // its mode: the step's, below
    r.sample_t.push_back(t);
    ++r.samples;
    r.time = t;
    const Vec2 pA = P.col(0);
    r.final_error = (target.position + target.velocity * t - pA).norm();
    if (t <= T + t_eps) {
      r.max_tracking_error = std::max(r.max_tracking_error, (endA(model, plan.position(std::min(t, T))) - pA).norm());
    }
    // End A's velocity is that of the command arriving at this sample: read it before the step
    // (the schedule is the tracker's, which the step replaces).
    const Vec2 v_A = sim.endAVelocity();
    // Encoders theta + b, the camera vector; the hook's validity flags (ValidationHooks::valid).
    const unsigned valid = hooks.valid ? hooks.valid(r.samples - 1, t) : kFlightValidEncoders | kFlightValidVision;
    FlightInput in = sensorInput(problem, sim, valid);
    if (!(valid & kFlightValidVision)) in.target_rel.setConstant(std::numeric_limits<double>::quiet_NaN());
    const int st = tracker.step(in, out);
    r.tracker_log.push_back({in, out});
    if (options.record_joints) r.mode.back() = out.mode;
    if (out.sigma_min > 0.0) r.min_sigma = std::min(r.min_sigma, out.sigma_min);
    const bool before_T = out.mode == static_cast<int>(FlightMode::Track) || out.mode == static_cast<int>(FlightMode::Terminal);
    if (before_T && out.sigma_min < flight_plan.feedback_sigma0) ++r.damped_samples;
    if (out.mode == static_cast<int>(FlightMode::Captured)) {
      r.status = DockingStatus::Captured;
      r.message = "captured at a sample with |P_T - P_A| below the capture tolerance";
      const ContactState c = contactState(chain, target, P, v_A);
      r.normal_speed = c.normal_speed;
      r.tangential_speed = c.tangential_speed;
      r.impulse = c.impulse;
      return r;
    }
    if (out.mode == static_cast<int>(FlightMode::SafeHold)) {
      if (st == kFlightSingular) {
        // The tracker reports no sigma_min with a fault: the guard's value, from the same encoders.
        symmetricJoints(n, in.theta, q_enc);
        computeJacobian(model, sdata, q_enc);
        r.min_sigma = std::min(r.min_sigma, planarSigmaMin(sdata.J_v));
        r.status = DockingStatus::Singular;
        r.message = "sigma_min(J_v) below the singular threshold at a sample after the plan's duration";
      } else if (st == kFlightTimeout) {
        r.status = DockingStatus::Timeout;
        r.message = "no capture within the plan's duration plus the extra feedback time";
      } else {
        r.status = DockingStatus::Timeout;
        r.message = std::string("the flight tracker entered its safe hold: ") + flightStatusName(st);
      }
      return r;
    }
    // The hold of the sampling clock: dT (1 + x_k) (control.sampling_jitter), cut at T with no
    // sliver, then at T + extra. Without jitter it ends at the tracker's requested t_next; with
    // jitter the tracker keeps its own nominal hold (terminal ramp, docs/flight.md §3.3).
    const double hold = dT * jitter.next();
    double h;
    if (t < T - t_eps) {
      h = std::min(hold, T - t);
      if (T - (t + h) < 1e-3 * dT) h = T - t;
    } else {
      h = std::min(hold, t_end - t);
    }
    breakpoints.clear();
    for (Eigen::Index k = 0; k < plan.times().size(); ++k) {
      const double tk = plan.times()(k);
      if (tk > t + t_eps && tk < t + h - t_eps) breakpoints.push_back(tk);
    }
    limited = false;
    const Trace tr = sim.replay(schedule, h, h / options.substeps, breakpoints,
                                options.record_joints ? TraceColumns::State : TraceColumns::Angles);
    if (limited) ++r.rate_limited_samples;
    if (tr.status.status == SimStatus::Failure) {
      r.status = DockingStatus::SolverFailure;
      r.message = "integrator failure: " + tr.status.message;
      r.time = sim.t();
      return r;
    }
    // sdf_rate accepts [t_k, t_k + max_hold]: past it (a world whose clock holds longer than the
    // onboard plan accepts) it commands zero, and the next sdf_step faults (SDF_ERR_TIME_JUMP).
    if (rate_errors > 0 && h <= flight_plan.max_hold + t_eps) {
      throw std::logic_error("validatePlan: sdf_rate refused a time inside the hold it commands");
    }
    rate_errors = 0;
    for (std::size_t i = 1; i + 1 < tr.t.size(); ++i) {
      measureAt(tr.t[i], tr.psi[i], options.record_joints ? &tr.psidot[i] : nullptr, out.mode);
    }
  }
}

}  // namespace symdock
