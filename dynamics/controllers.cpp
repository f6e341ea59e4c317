#include "dynamics/controllers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace symdock {

namespace {

void checkPositive(const char* what, double v) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string(what) + ": must be finite and > 0, got " + std::to_string(v));
  }
}


int jacobianColumns(ControllerKind kind, int n) {
  return kind == ControllerKind::Conventional ? n - 1 : halfCount(n);
}

/// Appends the simulator's current state to the trace; the command recorded is the simulator's held
/// command, i.e. the one of the interval ending now. Allocates (trace only, not the control step);
/// `m` and `q` are the caller's workspace.
void record(const Simulator& sim, const ChainModel& chain, const Vec2& target, TraceContent content, StateMeasure& m,
            VecX& q, DockingTrace& tr) {
  const int n = sim.numLinks();
  if (content == TraceContent::Geometry) {
    sim.measurePosture(m);
  } else {
    sim.measure(m);
  }
  tr.t.push_back(sim.t());
  tr.psi.push_back(m.psi);
  tr.theta.push_back(m.theta);
  tr.end_a.emplace_back(m.points.col(0));
  tr.end_b.emplace_back(m.points.col(n));
  symmetricJoints(n, m.theta, q);
  tr.frame_angle.push_back(modelFrameAngle(chain, m.points, q));
  tr.points.push_back(m.points);
  if (content == TraceContent::Geometry) return;
  tr.v_a.push_back(m.v_A);
  tr.command.push_back(sim.command());
  tr.L.push_back(m.L);
  tr.p.push_back(m.p);
  tr.T.push_back(m.T);
  tr.W.push_back(m.W);
  tr.target.push_back(target);
}

/// Statistics over the whole trace that every result reports.
void summarizeTrace(DockingResult& r, const Simulator& sim, const Vec2& target_now) {
  const DockingTrace& tr = r.trace;
  r.time = sim.t();
  r.final_end_a = tr.end_a.back();
  r.final_error = (target_now - r.final_end_a).norm();
  r.final_joints = tr.theta.back();
  r.final_base_attitude = tr.psi.back()(0) - tr.psi.front()(0);
  r.initial_end_a = tr.end_a.front();
  r.final_end_a_velocity = sim.endAVelocity();
  double rot = 0.0, Lmax = 0.0, pmax = 0.0, emax = 0.0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    rot = std::max(rot, std::abs(wrapAngle(tr.frame_angle[i] - tr.frame_angle.front())));
  }
  const bool full = tr.L.size() == tr.size();  // TraceContent::Full
  for (std::size_t i = 0; full && i < tr.size(); ++i) {
    Lmax = std::max(Lmax, std::abs(tr.L[i]));
    pmax = std::max(pmax, tr.p[i].norm());
    emax = std::max(emax, std::abs(tr.T[i] - tr.T.front() - tr.W[i]));
  }
  r.frame_rotation = rot;
  r.max_angular_momentum = Lmax;
  r.max_linear_momentum = pmax;
  if (r.drive == Drive::Torque && full) r.energy_error = emax;
}

void checkInitialJoints(const ChainModel& chain, const VecX& theta) {
  checkSize("initial_joints", theta.size(), chain.numJoints());
  if (!theta.allFinite()) throw std::invalid_argument("initial_joints: non-finite angle");
}

}  // namespace

const char* toString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::Symmetric: return "symmetric";
    case ControllerKind::Semisymmetric: return "semisymmetric";
    case ControllerKind::Conventional: return "conventional";
  }
  return "unknown";
}

std::optional<ControllerKind> parseControllerKind(std::string_view name) {
  if (name == "symmetric") return ControllerKind::Symmetric;
  if (name == "semisymmetric") return ControllerKind::Semisymmetric;
  if (name == "conventional") return ControllerKind::Conventional;
  return std::nullopt;
}

const char* toString(DockingStatus status) {
  switch (status) {
    case DockingStatus::Captured: return "captured";
    case DockingStatus::Singular: return "singular";
    case DockingStatus::Timeout: return "timeout";
    case DockingStatus::Completed: return "completed";
    case DockingStatus::SolverFailure: return "solver_failure";
  }
  return "unknown";
}

DockingController::DockingController(const ChainModel& chain, const ControllerOptions& options)
    : options_(options),
      chain_(chain),
      symmetric_(makeSymmetricModel(chain)),
      floating_(chain),
      sym_data_(symmetric_),
      float_data_(floating_),
      J_(2, jacobianColumns(options.kind, chain.numLinks())),
      q_(VecX::Zero(halfCount(chain.numLinks()))),
      qdot_(VecX::Zero(halfCount(chain.numLinks()))),
      psi_(VecX::Zero(chain.numLinks())),
      ev_sym_data_(symmetric_),
      ev_float_data_(floating_),
      ev_J_(2, jacobianColumns(options.kind, chain.numLinks())),
      ev_q_(VecX::Zero(halfCount(chain.numLinks()))),
      ev_theta_(VecX::Zero(chain.numJoints())) {
  const double l = chain_.totalLength();
  if (std::isnan(options.singular_threshold) || std::isinf(options.singular_threshold)) {
    throw std::invalid_argument("ControllerOptions.singular_threshold: must be finite");
  }
  if (std::isnan(options.damping_threshold) || std::isinf(options.damping_threshold) || std::isnan(options.damping) ||
      std::isinf(options.damping)) {
    throw std::invalid_argument("ControllerOptions: damping_threshold and damping must be finite");
  }
  singular_threshold_ = options.singular_threshold < 0.0 ? kDefaultSingularFraction * l : options.singular_threshold;
  solve_.method = RateSolveMethod::Auto;
  solve_.sigma_threshold = options.damping_threshold >= 0.0 ? options.damping_threshold
                           : singular_threshold_ > 0.0      ? singular_threshold_
                                                            : kDefaultSingularFraction * l;
  solve_.damping = options.damping >= 0.0 ? options.damping : solve_.sigma_threshold;
  J_.setZero();
  ev_J_.setZero();
}

ControlStepInfo DockingController::step(const Points2& sensed_points, const RefVecConst& theta, const Vec2& u,
                                        RefVec thetadot) {
  const int n = floating_.n;
  checkSize("DockingController::step: sensed_points", sensed_points.cols(), n + 1);
  checkSize("DockingController::step: theta", theta.size(), n - 1);
  checkSize("DockingController::step: thetadot", thetadot.size(), n - 1);
  ControlStepInfo out;
  if (options_.kind == ControllerKind::Symmetric) {
    // docs/physics.md §8 / Eq. 43: qdot = J_v,sym(q)^{-1} R^T u in the measured reference frame.
    symmetricJoints(n, theta, q_);
    const double angle = modelFrameAngle(chain_, sensed_points, q_);
    const Vec2 v_F = rotation(angle).transpose() * u;
    computeJacobian(symmetric_, sym_data_, q_);
    const RateSolveInfo info = solveRate(sym_data_, v_F, qdot_, solve_);
    fullJoints(n, qdot_, thetadot);
    out.sigma_min = info.sigma_min;
    out.lambda = info.lambda;
    return out;
  }
  // The generalized Jacobian needs the absolute angles: psi_1 from the sensed link 1 direction,
  // the others from the encoders (J* only rotates with psi_1, so its singular values are exact).
  const Vec2 link1 = sensed_points.col(1) - sensed_points.col(0);
  absoluteAngles(std::atan2(link1.y(), link1.x()), theta, psi_);
  RateSolveInfo info;
  if (options_.kind == ControllerKind::Conventional) {
    generalizedJacobian(floating_, float_data_, psi_, J_);
    info = solvePlanarRate(J_, u, thetadot, solve_);
  } else {
    symmetricGeneralizedJacobian(floating_, float_data_, psi_, J_);
    info = solvePlanarRate(J_, u, qdot_, solve_);
    fullJoints(n, qdot_, thetadot);
  }
  out.sigma_min = info.sigma_min;
  out.lambda = info.lambda;
  return out;
}

double DockingController::sigmaMin(const RefVecConst& psi) {
  const int n = floating_.n;
  checkSize("DockingController::sigmaMin: psi", psi.size(), n);
  switch (options_.kind) {
    case ControllerKind::Symmetric:
      jointAngles(psi, ev_theta_);
      symmetricJoints(n, ev_theta_, ev_q_);
      computeJacobian(symmetric_, ev_sym_data_, ev_q_);
      return planarSigmaMin(ev_sym_data_.J_v);
    case ControllerKind::Conventional:
      generalizedJacobian(floating_, ev_float_data_, psi, ev_J_);
      return planarSigmaMin(ev_J_);
    case ControllerKind::Semisymmetric:
      symmetricGeneralizedJacobian(floating_, ev_float_data_, psi, ev_J_);
      return planarSigmaMin(ev_J_);
  }
  return 0.0;
}

double modelFrameAngle(const ChainModel& chain, const Points2& points, const RefVecConst& q) {
  const int n = chain.numLinks();
  checkSize("modelFrameAngle: q", q.size(), halfCount(n));
  const double angle = measuredFrame(chain, points).angle;
  // Even n: P_{N-1} - P_{N+1} = 2 l_N cos(phi_N) e_X with phi_N = q_N / 2 in the model frame.
  if (n % 2 == 0 && std::cos(0.5 * q(q.size() - 1)) < 0.0) return wrapAngle(angle + std::numbers::pi);
  return angle;
}

double initialBaseAngle(const ChainModel& chain, const RefVecConst& theta, double frame_angle) {
  checkSize("initialBaseAngle: theta", theta.size(), chain.numJoints());
  VecX psi(chain.numLinks());
  absoluteAngles(0.0, theta, psi);
  Points2 P;
  jointPositions(chain, psi, P);
  VecX q(halfCount(chain.numLinks()));
  symmetricJoints(chain.numLinks(), theta, q);
  // Rotating the whole chain by -alpha rotates its reference frame by -alpha.
  return frame_angle - modelFrameAngle(chain, P, q);
}

void checkSensorErrors(const std::string& where, const VecX& encoder_bias, const JitterOptions& jitter, Eigen::Index joints) {
  if (encoder_bias.size() > 0) {
    checkSize((where + ".encoder_bias").c_str(), encoder_bias.size(), joints);
    if (!encoder_bias.allFinite()) throw std::invalid_argument(where + ".encoder_bias: non-finite bias");
  }
  if (!jitter.valid()) {
    throw std::invalid_argument(where + ".sampling_jitter.half_width: must be in [0, " + std::to_string(kMaxSamplingJitter) +
                                "], got " + std::to_string(jitter.half_width));
  }
}

DockingResult simulateDocking(const ChainModel& chain, const ControllerOptions& controller, const DockingTask& task,
                              const SimulatorOptions& simulator) {
  validate(chain);
  const int n = chain.numLinks();
  checkInitialJoints(chain, task.initial_joints);
  checkPositive("DockingTask.sampling_time", task.sampling_time);
  checkPositive("DockingTask.speed", task.speed);
  checkPositive("DockingTask.capture_tolerance", task.capture_tolerance);
  checkPositive("DockingTask.time_limit", task.time_limit);
  if (!(task.max_rate > 0.0)) throw std::invalid_argument("DockingTask.max_rate: must be > 0");
  if (!(task.max_accel > 0.0)) throw std::invalid_argument("DockingTask.max_accel: must be > 0");
  if (!std::isfinite(task.noise.std) || task.noise.std < 0.0) {
    throw std::invalid_argument("DockingTask.noise.std: must be finite and >= 0");
  }
  if (task.trace_substeps < 1) throw std::invalid_argument("DockingTask.trace_substeps: must be >= 1");
  checkSensorErrors("DockingTask", task.encoder_bias, task.sampling_jitter, n - 1);
  const bool biased = task.encoder_bias.size() > 0;
  if (!task.target_position.allFinite() || !task.target_velocity.allFinite() || !std::isfinite(task.initial_frame_angle)) {
    throw std::invalid_argument("DockingTask: non-finite target or frame angle");
  }

  DockingController ctl(chain, controller);
  const double threshold = ctl.singularThreshold();
  SimulatorOptions so = simulator;
  so.time_limit = std::numeric_limits<double>::infinity();  // the loop below owns the time limit
  so.events.clear();
  so.posture_events.clear();
  if (threshold > 0.0) {
    // docs/physics.md §8 singularity guard between samples: sigma_min(psi(t)) crosses the threshold.
    so.posture_events.push_back([&ctl, threshold](double, const RefVecConst& psi) { return ctl.sigmaMin(psi) - threshold; });
  }
  Simulator sim(chain, so);
  const VecX zero = VecX::Zero(n - 1);
  sim.resetFromJoints(initialBaseAngle(chain, task.initial_joints, task.initial_frame_angle), task.initial_joints, zero);

  DockingResult r;
  r.controller = controller.kind;
  r.drive = so.drive;
  r.singular_threshold = threshold;
  auto targetAt = [&task](double t) -> Vec2 { return task.target_position + task.target_velocity * t; };
  StateMeasure measured;
  VecX q_trace(halfCount(n));
  record(sim, chain, targetAt(sim.t()), task.trace, measured, q_trace, r.trace);

  std::mt19937_64 rng(task.noise.seed);
  std::normal_distribution<double> noise(0.0, task.noise.std > 0.0 ? task.noise.std : 1.0);
  auto perturb = [&](double x) { return task.noise.std > 0.0 ? x + noise(rng) : x; };

  JitterSequence jitter(task.sampling_jitter);  // step 7: the hold factors 1 + x_k

  // Preallocated per-sample buffers (the controller step itself does not allocate).
  Points2 P(2, n + 1), sensed(2, n + 1);
  VecX theta(n - 1), theta_sensed(n - 1), thetadot(n - 1), previous = VecX::Zero(n - 1);
  const FloatingChain floating(chain);
  FloatingData fdata(floating);
  PlanarJacobian J_true(2, n - 1);
  const double dT = task.sampling_time, V = task.speed;
  const double t_eps = 1e-9 * std::max(1.0, task.time_limit);
  bool stopped = false;
  while (!stopped) {
    const double t = sim.t();
    const auto psi = sim.state().head(n);
    jointPositions(chain, psi, P);
    jointAngles(psi, theta);
    if (biased) {
      theta_sensed = theta + task.encoder_bias;  // step 1: the encoders read theta + b
    } else {
      theta_sensed = theta;
    }
    for (Eigen::Index j = 0; j < P.cols(); ++j) {
      sensed(0, j) = perturb(P(0, j));
      sensed(1, j) = perturb(P(1, j));
    }
    DockingSample s;
    s.t = t;
    s.end_a = P.col(0);
    s.end_a_sensed = sensed.col(0);
    s.target = targetAt(t);
    s.target_sensed = Vec2(perturb(s.target.x()), perturb(s.target.y()));
    const Vec2 dP = s.target_sensed - s.end_a_sensed;
    s.error = dP.norm();
    ++r.samples;
    if (task.on_sample) task.on_sample(t, s.error);
    if (s.error < task.capture_tolerance) {  // docs/physics.md §8: docking declared at the first such sample
      r.status = DockingStatus::Captured;
      r.message = "captured at a sample with |dP| below the capture tolerance";
      r.sample_log.push_back(s);
      break;
    }
    if (t >= task.time_limit - t_eps) {
      r.status = DockingStatus::Timeout;
      r.message = "time limit reached without capture";
      r.sample_log.push_back(s);
      break;
    }
    const double v = std::min(V, s.error / dT);
    s.shortened = v < V;
    const Vec2 u = dP / s.error * v;
    const ControlStepInfo info = ctl.step(sensed, theta_sensed, u, thetadot);
    s.sigma_min = info.sigma_min;
    r.min_sigma = std::min(r.min_sigma, info.sigma_min);
    if (threshold > 0.0 && info.sigma_min < threshold) {
      r.status = DockingStatus::Singular;
      r.message = "singularity guard: sigma_min below the threshold at a sample";
      r.sample_log.push_back(s);
      break;
    }
    const double peak = thetadot.cwiseAbs().maxCoeff();
    if (peak > task.max_rate) {
      thetadot *= task.max_rate / peak;
      s.rate_limited = true;
      ++r.rate_limited_samples;
    }
    // The limited variant: the command's change per sample within max_accel dT.
    const double step = (thetadot - previous).cwiseAbs().maxCoeff();
    if (step > task.max_accel * dT) {
      thetadot = previous + (thetadot - previous) * (task.max_accel * dT / step);
      ++r.accel_limited_samples;
    }
    r.peak_rate_change = std::max(r.peak_rate_change, (thetadot - previous).cwiseAbs().maxCoeff() / dT);
    previous = thetadot;
    s.speed = v;
    s.wanted_velocity = u;
    generalizedJacobian(floating, fdata, psi, J_true);
    s.achieved_velocity.noalias() = J_true * thetadot;
    s.hold_factor = jitter.next();
    const double hold = std::min(dT * s.hold_factor, task.time_limit - t);  // never beyond the time limit
    s.hold = hold;
    r.sample_log.push_back(s);
    for (int k = 1; k <= task.trace_substeps; ++k) {
      const double t_next = t + hold * static_cast<double>(k) / static_cast<double>(task.trace_substeps);
      const StepStatus st = sim.advance(std::max(t_next - sim.t(), 1e-15), thetadot, t + hold);
      record(sim, chain, targetAt(sim.t()), task.trace, measured, q_trace, r.trace);
      if (st.status == SimStatus::Event) {
        r.status = DockingStatus::Singular;
        r.message = "singularity guard: sigma_min crossed the threshold between samples (root event)";
        r.sample_log.back().hold = sim.t() - t;
        stopped = true;
        break;
      }
      if (st.status == SimStatus::Failure) {
        r.status = DockingStatus::SolverFailure;
        r.message = st.message;
        r.sample_log.back().hold = sim.t() - t;
        stopped = true;
        break;
      }
    }
  }

  summarizeTrace(r, sim, targetAt(sim.t()));
  // Speed ratio (paper Fig. 6b): full-length steps commanded at V_e, chord length of the true end A.
  SpeedRatio& sr = r.speed_ratio;
  double sum = 0.0;
  sr.min = std::numeric_limits<double>::infinity();
  sr.max = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < r.sample_log.size(); ++k) {
    const DockingSample& a = r.sample_log[k];
    const double full = dT * a.hold_factor;  // the hold not cut by the time limit or a stop
    if (a.shortened || a.speed <= 0.0 || std::abs(a.hold - full) > 1e-9 * dT) continue;
    const double ratio = (r.sample_log[k + 1].end_a - a.end_a).norm() / full / V;
    sum += ratio;
    sr.min = std::min(sr.min, ratio);
    sr.max = std::max(sr.max, ratio);
    ++sr.count;
  }
  if (sr.count > 0) {
    sr.mean = sum / sr.count;
  } else {
    sr.min = sr.max = 0.0;
  }
  if (!std::isfinite(r.min_sigma)) r.min_sigma = 0.0;
  return r;
}

DockingResult simulateOpenLoop(const ChainModel& chain, const OpenLoopTask& task, const SimulatorOptions& simulator) {
  validate(chain);
  const int n = chain.numLinks();
  checkInitialJoints(chain, task.initial_joints);
  checkSize("OpenLoopTask.rates", task.rates.size(), n - 1);
  if (!task.rates.allFinite()) throw std::invalid_argument("OpenLoopTask.rates: non-finite rate");
  checkPositive("OpenLoopTask.duration", task.duration);
  checkPositive("OpenLoopTask.output_interval", task.output_interval);
  if (!task.target_position.allFinite() || !task.target_velocity.allFinite() || !std::isfinite(task.initial_frame_angle)) {
    throw std::invalid_argument("OpenLoopTask: non-finite target or frame angle");
  }
  SimulatorOptions so = simulator;
  so.time_limit = std::numeric_limits<double>::infinity();
  so.events.clear();
  so.posture_events.clear();
  Simulator sim(chain, so);
  sim.resetFromJoints(initialBaseAngle(chain, task.initial_joints, task.initial_frame_angle), task.initial_joints,
                      VecX::Zero(n - 1));
  DockingResult r;
  r.drive = so.drive;
  auto targetAt = [&task](double t) -> Vec2 { return task.target_position + task.target_velocity * t; };
  StateMeasure measured;
  VecX q_trace(halfCount(n));
  record(sim, chain, targetAt(0.0), TraceContent::Full, measured, q_trace, r.trace);
  const long steps = std::max(1L, static_cast<long>(std::ceil(task.duration / task.output_interval - 1e-9)));
  r.status = DockingStatus::Completed;
  r.message = "open-loop replay completed";
  for (long k = 1; k <= steps; ++k) {
    const double t_next = std::min(task.duration, static_cast<double>(k) * task.output_interval);
    const StepStatus st = sim.advance(std::max(t_next - sim.t(), 1e-15), task.rates, task.duration);
    record(sim, chain, targetAt(sim.t()), TraceContent::Full, measured, q_trace, r.trace);
    if (st.status == SimStatus::Failure) {
      r.status = DockingStatus::SolverFailure;
      r.message = st.message;
      break;
    }
    if (task.on_output) task.on_output(sim.t());
  }
  summarizeTrace(r, sim, targetAt(sim.t()));
  r.min_sigma = 0.0;
  return r;
}

}  // namespace symdock
