// symdock — stage 3 of the planner: the plan flown on the true free-floating chain. See validation.hpp.
#include "planner/validation.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/problem_setup.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collision.hpp"
#include "problems/sampling_jitter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace symdock {

namespace {


/// Certified lower bound of the true chain's clearance at joint positions P with symmetric joints q
/// (file comment: the symmetric geometry's clearances minus the deviation delta, twice for self
/// pairs). Psym is scratch (2 x (n+1)); *delta receives max_k |P_k - P_k,sym(q)|.
double clearanceBound(const SymmetricModel& model, const CollisionModel& cmodel, CollisionData& cdata, const Points2& P,
                      const VecX& q, Points2& Psym, double* delta) {
  fullChainPoints(model, q, Psym);
  *delta = (P - Psym).colwise().norm().maxCoeff();
  const ClearanceSummary cs = clearanceSummary(cmodel, cdata, q);
  return std::min(cs.obstacle - *delta, cs.self - 2.0 * *delta);
}

}  // namespace

ResolvedRateComparison compareResolvedRate(const DockingProblem& problem, const SimulatorOptions& simulator) {
  const ChainModel& chain = problem.chain;
  const SymmetricModel model = makeSymmetricModel(chain);
  const int n = chain.numLinks(), N = model.N;
  DockingTask task = dockingTask(problem);
  // The planner's frame: obstacles and target are given in the reference frame at t = 0, which
  // validatePlan() also makes the inertial frame.
  task.initial_frame_angle = 0.0;
  const DockingResult d = simulateDocking(chain, ControllerOptions{}, task, simulator);
  ResolvedRateComparison r;
  r.status = d.status;
  r.message = d.message;
  r.time = d.time;
  r.final_error = d.final_error;
  r.joint_limit_excursion = jointLimitExcursion(problem, d.trace.theta);
  const CollisionModel cmodel(problem);
  CollisionData cdata(cmodel);
  Points2 Psym(2, n + 1);
  VecX q(N);
  for (std::size_t i = 0; i < d.trace.size(); ++i) {
    symmetricJoints(n, d.trace.theta[i], q);
    double delta = 0.0;
    const double c = clearanceBound(model, cmodel, cdata, d.trace.points[i], q, Psym, &delta);
    if (c < 0.0 && !r.first_unsafe_time) r.first_unsafe_time = d.trace.t[i];
    r.min_clearance = std::min(r.min_clearance, c);
    r.t.push_back(d.trace.t[i]);
    r.end_a.push_back(d.trace.end_a[i]);
  }
  return r;
}

ValidationResult validatePlan(const DockingProblem& problem, const Trajectory& plan, const ValidationOptions& options) {
  const ChainModel& chain = problem.chain;
  validate(chain);
  const SymmetricModel model = makeSymmetricModel(chain);
  const int n = chain.numLinks(), N = model.N;
  if (plan.empty() || plan.dimension() != N) {
    throw std::invalid_argument("validatePlan: the trajectory is empty or not of the symmetric model's dimension");
  }
  if (!(options.gain > 0.0 && options.gain < 2.0)) throw std::invalid_argument("ValidationOptions.gain: must be in (0, 2)");
  if (options.substeps < 1) throw std::invalid_argument("ValidationOptions.substeps: must be >= 1");
  const double dT = problem.control.sampling_time;
  const double T = plan.duration();
  const double extra = options.extra_time >= 0.0 ? options.extra_time : std::max(2.0, 10.0 * dT);
  const double t_end = T + extra;
  const double tol = problem.control.capture_tolerance;
  const double threshold =
      options.singular_threshold >= 0.0 ? options.singular_threshold : kDefaultSingularFraction * model.total_length;
  const double t_eps = 1e-9 * std::max(1.0, t_end);
  // Feedback within the plan: variable-damping least squares with sigma_0 = lambda_0 (file comment).
  if (!(options.feedback_damping > 0.0)) throw std::invalid_argument("ValidationOptions.feedback_damping: must be > 0");
  RateSolveOptions feedback_solve;
  feedback_solve.method = RateSolveMethod::Auto;
  feedback_solve.sigma_threshold = options.feedback_damping * model.total_length;
  feedback_solve.damping = options.feedback_damping * model.total_length;
  // Sensor errors: the encoders read theta + b; the holds are dT (1 + x_k).
  const VecX& bias = problem.control.encoder_bias;
  checkSensorErrors("validatePlan: control", bias, problem.control.sampling_jitter, n - 1);
  const bool biased = bias.size() > 0;
  JitterSequence jitter(problem.control.sampling_jitter);
  const TargetSpec& target = problem.target;
  auto targetAt = [&target](double t) -> Vec2 { return target.position + target.velocity * t; };

  SimulatorOptions so = options.simulator;
  so.events.clear();
  so.time_limit = std::numeric_limits<double>::infinity();
  Simulator sim(chain, so);
  const VecX& theta0 = problem.initial.joints;
  sim.resetFromJoints(initialBaseAngle(chain, theta0, 0.0), theta0, VecX::Zero(n - 1));

  const CollisionModel cmodel(problem);
  CollisionData cdata(cmodel);
  SymmetricData sdata(model);
  Points2 P(2, n + 1), Psym(2, n + 1);
  VecX theta(n - 1), thetadot(n - 1), q(N), qdot(N), corr = VecX::Zero(N);
  VecX theta_enc(n - 1), q_enc(N);  // what the encoders read, and its symmetric joints

  ValidationResult r;
  // At most one sample per shortest hold dT (1 - w), plus the first and the last.
  r.sample_t.reserve(static_cast<std::size_t>(t_end / (dT * (1.0 - problem.control.sampling_jitter.half_width))) + 3);
  double frame0 = 0.0;
  bool first = true;
  // Measures the true state: fills P, theta, q; returns the measured frame angle; updates the
  // clearance bound, deviation, frame rotation and trace.
  VecX psi_buf(n);
  auto measureAt = [&](double t, const VecX& psi) -> double {
    jointPositions(chain, psi, P);
    jointAngles(psi, theta);
    symmetricJoints(n, theta, q);
    const double angle = modelFrameAngle(chain, P, q);
    if (first) {
      frame0 = angle;
      first = false;
    }
    r.frame_rotation = std::max(r.frame_rotation, std::abs(wrapAngle(angle - frame0)));
    double delta = 0.0;
    r.min_clearance = std::min(r.min_clearance, clearanceBound(model, cmodel, cdata, P, q, Psym, &delta));
    r.max_model_deviation = std::max(r.max_model_deviation, delta);
    r.t.push_back(t);
    r.end_a.push_back(P.col(0));
    r.base_attitude.push_back(psi(0));
    return angle;
  };
  auto measure = [&]() -> double {
    psi_buf = sim.psi();
    return measureAt(sim.t(), psi_buf);
  };
  // Feed-forward schedule of the plan plus the held feedback correction (see the file comment).
  VecX qs(N), qds(N), qdds(N);
  bool limited = false;
  // The correction's profile over the current hold [hold_t0, hold_t0 + hold_h): held (1), or, over
  // the final hold ending at T, the ramp 2 (1 - s / h) (file comment, "Terminal hold").
  double hold_t0 = 0.0, hold_h = 1.0;
  bool ramp = false;
  const RateSchedule schedule = [&](double tt, RefVec out) {
    plan.evaluate(std::min(tt, T), qs, qds, qdds);
    const double w = ramp ? std::max(0.0, 2.0 * (1.0 - (tt - hold_t0) / hold_h)) : 1.0;
    qds += w * corr;
    fullJoints(n, qds, out);
    const double peak = out.cwiseAbs().maxCoeff();
    if (peak > problem.joints.max_rate) {
      out *= problem.joints.max_rate / peak;
      limited = true;
    }
  };
  std::vector<double> breakpoints;

  while (true) {
    const double t = sim.t();
    double angle = measure();  // the truth: P (vision), theta, q, and the metrics
    r.sample_t.push_back(t);
    // The tracker's encoder reading theta + b: its q and, through q, the measured frame's orientation
    // (modelFrameAngle). Without a bias, exactly the true q and angle.
    if (biased) {
      theta_enc = theta + bias;
      symmetricJoints(n, theta_enc, q_enc);
      angle = modelFrameAngle(chain, P, q_enc);
    } else {
      q_enc = q;
    }
    ++r.samples;
    r.time = t;
    const Vec2 pA = P.col(0);
    r.final_error = (targetAt(t) - pA).norm();
    if (t <= T + t_eps) {
      r.max_tracking_error = std::max(r.max_tracking_error, (endA(model, plan.position(std::min(t, T))) - pA).norm());
    }
    if (t >= T - t_eps && r.final_error < tol) {
      r.status = DockingStatus::Captured;
      r.message = "captured at a sample with |P_T - P_A| below the capture tolerance";
      const ContactState c = contactState(chain, target, P, sim.endAVelocity());
      r.normal_speed = c.normal_speed;
      r.tangential_speed = c.tangential_speed;
      r.impulse = c.impulse;
      return r;
    }
    if (t >= t_end - t_eps) {
      r.status = DockingStatus::Timeout;
      r.message = "no capture within the plan's duration plus the extra feedback time";
      return r;
    }
    computeJacobian(model, sdata, q_enc);
    const Mat2 R = rotation(angle);
    const double hold = dT * jitter.next();  // this sample's hold before the cuts below
    double h = hold;
    if (t < T - t_eps) {
      // Within the plan: feed-forward qdot_plan(t) replayed smoothly, plus the held correction. The
      // hold is cut at T (the last sample is at T exactly, with or without jitter).
      h = std::min(hold, T - t);
      if (T - (t + h) < 1e-3 * dT) h = T - t;  // no sliver of a last hold
      const Vec2 e = endA(model, plan.position(t)) - pA;
      const RateSolveInfo info = solveRate(sdata, Vec2(R.transpose() * e * (options.gain / dT)), corr, feedback_solve);
      r.min_sigma = std::min(r.min_sigma, info.sigma_min);
      if (info.lambda > 0.0) ++r.damped_samples;
      breakpoints.clear();
      for (Eigen::Index k = 0; k < plan.times().size(); ++k) {
        const double tk = plan.times()(k);
        if (tk > t + t_eps && tk < t + h - t_eps) breakpoints.push_back(tk);
      }
      limited = false;
      hold_t0 = t;
      hold_h = h;
      ramp = options.terminal_ramp && t + h >= T - t_eps;
      const Trace tr = sim.replay(schedule, h, h / options.substeps, breakpoints);
      if (limited) ++r.rate_limited_samples;
      if (tr.status.status == SimStatus::Failure) {
        r.status = DockingStatus::SolverFailure;
        r.message = "integrator failure: " + tr.status.message;
        r.time = sim.t();
        return r;
      }
      for (std::size_t i = 1; i + 1 < tr.t.size(); ++i) measureAt(tr.t[i], tr.psi[i]);
      continue;
    } else {
      // Pure feedback after T: the singularity guard applies (the goal keeps a margin, sampling.hpp).
      const double sigma = planarSigmaMin(sdata.J_v);
      r.min_sigma = std::min(r.min_sigma, sigma);
      if (threshold > 0.0 && sigma < threshold) {
        r.status = DockingStatus::Singular;
        r.message = "sigma_min(J_v) below the singular threshold at a sample after the plan's duration";
        return r;
      }
      h = std::min(hold, t_end - t);
      const Vec2 dP = targetAt(t) - pA;
      const double dist = dP.norm();
      const double v = std::min(problem.control.speed, dist / dT);
      solveRate(sdata, Vec2(R.transpose() * (dP / dist) * v), qdot);
    }
    fullJoints(n, qdot, thetadot);
    const double peak = thetadot.cwiseAbs().maxCoeff();
    if (peak > problem.joints.max_rate) {
      thetadot *= problem.joints.max_rate / peak;
      ++r.rate_limited_samples;
    }
    const double t_next = t + h;
    for (int s = 1; s <= options.substeps; ++s) {
      const double target_t = s == options.substeps ? t_next : t + h * s / options.substeps;
      const StepStatus st = sim.advance(target_t - sim.t(), thetadot);
      if (st.status == SimStatus::Failure) {
        r.status = DockingStatus::SolverFailure;
        r.message = "integrator failure: " + st.message;
        r.time = sim.t();
        return r;
      }
      if (s < options.substeps) measure();
    }
  }
}

}  // namespace symdock
