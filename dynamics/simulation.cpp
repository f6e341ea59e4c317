#include "dynamics/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace symdock {

namespace {

double timeEps(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

void checkFinitePositive(const char* what, double v) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string(what) + ": must be finite and > 0, got " + std::to_string(v));
  }
}

// theta_j = x_j - x_{j+1} for angles and rates alike (docs/physics.md §1).
template <class In, class Out>
void differences(const In& x, Out&& out) {
  for (Eigen::Index j = 0; j + 1 < x.size(); ++j) out(j) = x(j) - x(j + 1);
}

/// The integrators of this thread's finished simulators, for its next simulators of the same state
/// size and integrator (CvodesIntegrator::rebind, ErkIntegrator::rebind): a campaign flies thousands
/// of flights, and creating and freeing SUNDIALS' memory and solvers was ~2 % of each.
constexpr std::size_t kPooledIntegrators = 4;

std::vector<std::unique_ptr<OdeIntegrator>>& integratorPool() {
  thread_local std::vector<std::unique_ptr<OdeIntegrator>> pool;
  return pool;
}

/// A pooled integrator of this kind (Integrator), rebound by `canTake` and `rebind`, else a new one.
template <class Integrator, class CanTake, class Rebind>
std::unique_ptr<OdeIntegrator> fromPool(CanTake canTake, Rebind rebind) {
  auto& pool = integratorPool();
  for (auto it = pool.begin(); it != pool.end(); ++it) {
    auto* candidate = dynamic_cast<Integrator*>(it->get());
    if (candidate != nullptr && canTake(*candidate)) {
      std::unique_ptr<OdeIntegrator> integrator = std::move(*it);
      pool.erase(it);
      rebind(*candidate);
      return integrator;
    }
  }
  return nullptr;
}

/// The integrator of `method` (not Auto) with `options`' tolerances (else the method's defaults)
/// and step limits: a pooled one rebound, else a new one.
std::unique_ptr<OdeIntegrator> takeIntegrator(int size, OdeIntegrator::RhsFunction rhs, IntegrationMethod method,
                                              const SimulatorOptions& options) {
  if (method == IntegrationMethod::RungeKutta) {
    const ErkOptions eo{options.rtol.value_or(kRungeKuttaRtol), options.atol.value_or(kRungeKuttaAtol),
                        options.max_steps, options.max_step};
    std::unique_ptr<OdeIntegrator> pooled = fromPool<ErkIntegrator>(
        [&](const ErkIntegrator& i) { return i.size() == size; }, [&](ErkIntegrator& i) { i.rebind(std::move(rhs), eo); });
    return pooled ? std::move(pooled) : std::make_unique<ErkIntegrator>(size, std::move(rhs), eo);
  }
  const CvodesOptions co{method == IntegrationMethod::Adams ? CvodesMethod::Adams : CvodesMethod::Bdf,
                         options.rtol.value_or(kCvodesRtol), options.atol.value_or(kCvodesAtol), options.max_steps,
                         options.max_step, false};
  std::unique_ptr<OdeIntegrator> pooled =
      fromPool<CvodesIntegrator>([&](const CvodesIntegrator& i) { return i.canRebind(size, co); },
                                 [&](CvodesIntegrator& i) { i.rebind(std::move(rhs), co); });
  return pooled ? std::move(pooled) : std::make_unique<CvodesIntegrator>(size, std::move(rhs), co);
}

}  // namespace

const char* toString(Drive drive) {
  switch (drive) {
    case Drive::Kinematic: return "kinematic";
    case Drive::Torque: return "torque";
  }
  return "unknown";
}

std::optional<Drive> parseDrive(std::string_view name) {
  if (name == "kinematic") return Drive::Kinematic;
  if (name == "torque") return Drive::Torque;
  return std::nullopt;
}

const char* toString(SimStatus s) {
  switch (s) {
    case SimStatus::Reached: return "reached";
    case SimStatus::Event: return "event";
    case SimStatus::TimeLimit: return "time limit";
    case SimStatus::Failure: return "integrator failure";
  }
  return "unknown";
}

void PiecewiseConstantRates::validate(int n_joints) const {
  if (times.empty()) throw std::invalid_argument("PiecewiseConstantRates: no segments");
  checkSize("PiecewiseConstantRates: rates rows", rates.rows(), n_joints);
  checkSize("PiecewiseConstantRates: rates cols", rates.cols(), static_cast<Eigen::Index>(times.size()));
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || (i > 0 && times[i] <= times[i - 1])) {
      throw std::invalid_argument("PiecewiseConstantRates: times must be finite and strictly increasing (index " +
                                  std::to_string(i) + ")");
    }
  }
  if (!rates.allFinite()) throw std::invalid_argument("PiecewiseConstantRates: non-finite rate");
}

RateSchedule PiecewiseConstantRates::schedule() const {
  return [times = times, rates = rates](double t, RefVec thetadot) {
    // segment i with times[i] <= t < times[i+1]; before times[0] the first one.
    const auto it = std::upper_bound(times.begin(), times.end(), t);
    const Eigen::Index i = (it == times.begin()) ? 0 : static_cast<Eigen::Index>(it - times.begin()) - 1;
    thetadot = rates.col(i);
  };
}

Simulator::Simulator(const ChainModel& chain, SimulatorOptions options)
    : model_(chain),
      options_(std::move(options)),
      rhs_data_(model_),
      event_data_(model_),
      query_data_(model_),
      command_(VecX::Zero(model_.n - 1)),
      rate_buf_(VecX::Zero(model_.n - 1)),
      theta_buf_(VecX::Zero(model_.n - 1)),
      thetadot_buf_(VecX::Zero(model_.n - 1)),
      tau_buf_(VecX::Zero(model_.n - 1)),
      psidot_buf_(VecX::Zero(model_.n)),
      measure_rates_(VecX::Zero(model_.n - 1)) {
  if (options_.rtol) checkFinitePositive("SimulatorOptions.rtol", *options_.rtol);
  if (options_.atol) checkFinitePositive("SimulatorOptions.atol", *options_.atol);
  if (options_.max_steps <= 0) throw std::invalid_argument("SimulatorOptions.max_steps: must be > 0");
  if (!(options_.max_step >= 0.0)) throw std::invalid_argument("SimulatorOptions.max_step: must be >= 0");
  const int n = model_.n;
  const bool torque = options_.drive == Drive::Torque;
  if (torque) {
    // Default gains from the posture-independent inertia scale J = trace(H) >= lambda_max(H)
    // (see kDefaultServoTimeConstant); explicit gains win.
    const ServoOptions& s = options_.servo;
    checkFinitePositive("ServoOptions.time_constant", s.time_constant);
    const double J = model_.inertia_scale, ts = s.time_constant;
    if (s.mode == ServoMode::Rate) {
      if (s.kd) throw std::invalid_argument("ServoOptions.kd: only for the position servo");
      kp_ = s.kp.value_or(J / ts);
      checkFinitePositive("ServoOptions.kp", kp_);
    } else {
      kp_ = s.kp.value_or(J / (ts * ts));
      kd_ = s.kd.value_or(2.0 * J / ts);
      checkFinitePositive("ServoOptions.kp", kp_);
      if (!std::isfinite(kd_) || kd_ < 0.0) throw std::invalid_argument("ServoOptions.kd: must be finite and >= 0");
    }
    if (s.max_torque) checkFinitePositive("ServoOptions.max_torque", *s.max_torque);
  }
  const IntegrationMethod method = options_.method != IntegrationMethod::Auto ? options_.method
                                   : torque                                   ? IntegrationMethod::Bdf
                                                                              : IntegrationMethod::RungeKutta;
  y_ = VecX::Zero(torque ? 3 * n : n);
  integrator_ = takeIntegrator(
      static_cast<int>(y_.size()), [this](double t, const RefVecConst& y, RefVec ydot) { rhs(t, y, ydot); }, method,
      options_);
  installEvents();
  reset(VecX::Zero(n), VecX::Zero(n));
}

Simulator::~Simulator() {
  if (!integrator_) return;
  try {
    integrator_->unbind();
    auto& pool = integratorPool();
    if (pool.size() < kPooledIntegrators) pool.push_back(std::move(integrator_));
  } catch (...) {
    // not pooled: freed with the simulator
  }
}

void Simulator::installEvents() {
  const int count = static_cast<int>(options_.events.size() + options_.posture_events.size());
  for (const EventFunction& e : options_.events) {
    if (!e) throw std::invalid_argument("Simulator: empty event function");
  }
  for (const PostureEventFunction& e : options_.posture_events) {
    if (!e) throw std::invalid_argument("Simulator: empty posture event function");
  }
  if (count == 0) {
    integrator_->setRootFunctions(0, {});
  } else {
    integrator_->setRootFunctions(count, [this](double t, const RefVecConst& y, RefVec g) { roots(t, y, g); });
  }
  needs_restart_ = true;
}

void Simulator::setEvents(std::vector<EventFunction> events) {
  options_.events = std::move(events);
  installEvents();
}

void Simulator::reset(const RefVecConst& psi0, const RefVecConst& psidot0, double t0) {
  const int n = model_.n;
  checkSize("Simulator::reset: psi0", psi0.size(), n);
  checkSize("Simulator::reset: psidot0", psidot0.size(), n);
  if (!psi0.allFinite() || !psidot0.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("Simulator::reset: non-finite initial state");
  }
  L0_ = symdock::angularMomentum(model_, query_data_, psi0, psidot0);
  differences(psidot0, command_);
  schedule_ = nullptr;
  y_.head(n) = psi0;
  if (options_.drive == Drive::Torque) {
    y_.segment(n, n) = psidot0;
    differences(psi0, y_.segment(2 * n, n - 1));
    y_(3 * n - 1) = 0.0;
  }
  t_ = t0;
  needs_restart_ = true;
}

void Simulator::resetFromJoints(double psi1, const RefVecConst& theta0, const RefVecConst& thetadot0, double t0) {
  const int n = model_.n;
  checkSize("Simulator::resetFromJoints: theta0", theta0.size(), n - 1);
  checkSize("Simulator::resetFromJoints: thetadot0", thetadot0.size(), n - 1);
  VecX psi(n), psidot(n);
  absoluteAngles(psi1, theta0, psi);
  attitudeRates(model_, query_data_, psi, thetadot0, psidot, 0.0);
  reset(psi, psidot, t0);
}

void Simulator::currentRates(double t, RefVec thetadot_ref) const {
  if (schedule_) {
    // Inside the segment [segment_lo_, segment_hi_) between breakpoints: the schedule's left limit
    // at the segment end, so that the integrator's evaluation at the breakpoint itself does not see
    // the next segment (the integrator restarts there).
    schedule_(std::clamp(t, segment_lo_, segment_hi_), thetadot_ref);
  } else {
    thetadot_ref = command_;
  }
}

void Simulator::servoTorque(const RefVecConst& psi, const RefVecConst& psidot, const RefVecConst& theta_ref,
                            const RefVecConst& thetadot_ref, RefVec tau) const {
  const ServoOptions& s = options_.servo;
  for (Eigen::Index j = 0; j < tau.size(); ++j) {
    const double thetadot = psidot(j) - psidot(j + 1);
    double tj = kp_ * (thetadot_ref(j) - thetadot);  // rate servo
    if (s.mode == ServoMode::Position) {
      const double theta = psi(j) - psi(j + 1);
      tj = kp_ * (theta_ref(j) - theta) + kd_ * (thetadot_ref(j) - thetadot);
    }
    if (s.max_torque) tj = std::clamp(tj, -*s.max_torque, *s.max_torque);
    tau(j) = tj;
  }
}

void Simulator::rhs(double t, const RefVecConst& y, RefVec ydot) {
  const int n = model_.n;
  currentRates(t, rate_buf_);
  if (options_.drive == Drive::Kinematic) {
    // docs/physics.md §7 kinematic drive: psidot = G(psi) thetadot (+ the constant momentum L0), O(n).
    attitudeRates(model_, rhs_data_, y, rate_buf_, ydot, L0_);
    return;
  }
  // docs/physics.md §7 torque drive: y = [psi, psidot, theta_ref, W].
  const auto psi = y.head(n);
  const auto psidot = y.segment(n, n);
  servoTorque(psi, psidot, y.segment(2 * n, n - 1), rate_buf_, tau_buf_);
  forwardDynamics(model_, rhs_data_, psi, psidot, tau_buf_, ydot.segment(n, n));
  ydot.head(n) = psidot;
  ydot.segment(2 * n, n - 1) = rate_buf_;
  differences(psidot, thetadot_buf_);
  ydot(3 * n - 1) = tau_buf_.dot(thetadot_buf_);  // power of the joint torques
}

void Simulator::psidotOf(double t, const RefVecConst& y, RefVec psidot) const {
  const int n = model_.n;
  if (options_.drive == Drive::Torque) {
    psidot = y.segment(n, n);
    return;
  }
  currentRates(t, theta_buf_);
  attitudeRates(model_, event_data_, y.head(n), theta_buf_, psidot, L0_);
}

void Simulator::roots(double t, const RefVecConst& y, RefVec g) {
  const int n = model_.n;
  const std::size_t full = options_.events.size();
  if (full > 0) {
    psidotOf(t, y, psidot_buf_);
    computeVelocities(model_, event_data_, y.head(n), psidot_buf_);
  }
  for (std::size_t i = 0; i < full; ++i) {
    g(static_cast<Eigen::Index>(i)) = options_.events[i](t, y.head(n), psidot_buf_, event_data_);
  }
  for (std::size_t i = 0; i < options_.posture_events.size(); ++i) {
    g(static_cast<Eigen::Index>(full + i)) = options_.posture_events[i](t, y.head(n));
  }
}

void Simulator::restart() {
  integrator_->reset(t_, y_);
  step_stop_ = t_;
  needs_restart_ = false;
}

StepStatus Simulator::integrateTo(double t_target, double t_stop) {
  StepStatus st;
  if (t_target - t_ <= timeEps(t_)) {
    st.t = t_;
    return st;
  }
  try {
    step_stop_ = std::max(t_stop, t_target);
    const OdeIntegrator::Return r = integrator_->integrate(t_target, step_stop_);
    y_ = integrator_->y();
    t_ = (r == OdeIntegrator::Return::Root) ? integrator_->t() : t_target;
    if (r == OdeIntegrator::Return::Root) {
      st.status = SimStatus::Event;
      const auto& found = integrator_->rootsFound();
      for (std::size_t i = 0; i < found.size(); ++i) {
        if (found[i] != 0) {
          st.event = static_cast<int>(i);
          break;
        }
      }
      st.message = "event " + std::to_string(st.event) + " at t = " + std::to_string(t_);
    }
  } catch (const SundialsError& e) {
    y_ = integrator_->y();
    t_ = integrator_->t();
    needs_restart_ = true;
    st.status = SimStatus::Failure;
    st.message = e.what();
  }
  st.t = t_;
  return st;
}

StepStatus Simulator::advance(double dt, const RefVecConst& thetadot_command) {
  return advance(dt, thetadot_command, t_ + dt);
}

StepStatus Simulator::advance(double dt, const RefVecConst& thetadot_command, double hold_end) {
  checkSize("Simulator::advance: thetadot_command", thetadot_command.size(), model_.n - 1);
  checkFinitePositive("Simulator::advance: dt", dt);
  if (!thetadot_command.allFinite()) throw std::invalid_argument("Simulator::advance: non-finite command");
  StepStatus st;
  if (t_ >= options_.time_limit - timeEps(t_)) {
    st.status = SimStatus::TimeLimit;
    st.t = t_;
    st.message = "time limit reached";
    return st;
  }
  if (schedule_) {
    schedule_ = nullptr;
    needs_restart_ = true;
  }
  if (thetadot_command != command_) {  // zero-order hold: the RHS jumps, restart the integrator
    command_ = thetadot_command;
    needs_restart_ = true;
  }
  const double wanted = t_ + dt;
  const double target = std::min(wanted, options_.time_limit);
  const double stop = std::min(std::max(hold_end, wanted), options_.time_limit);
  // The integrator's steps may have gone as far as the last stop time: an earlier one restarts it.
  if (stop < step_stop_ - timeEps(step_stop_)) needs_restart_ = true;
  if (needs_restart_) restart();
  st = integrateTo(target, stop);
  if (st.status == SimStatus::Reached && target < wanted) {
    st.status = SimStatus::TimeLimit;
    st.message = "time limit reached";
  }
  return st;
}

Trace Simulator::replay(const RateSchedule& thetadot, double duration, double output_interval,
                        const std::vector<double>& breakpoints, TraceColumns columns) {
  if (!thetadot) throw std::invalid_argument("Simulator::replay: empty schedule");
  checkFinitePositive("Simulator::replay: duration", duration);
  checkFinitePositive("Simulator::replay: output_interval", output_interval);
  std::vector<double> bps(breakpoints);
  std::sort(bps.begin(), bps.end());
  schedule_ = thetadot;
  // The segment containing [t, next breakpoint): evaluate the schedule no later than just before it.
  auto setSegment = [this](double lo, double hi) {
    segment_lo_ = -std::numeric_limits<double>::infinity();
    segment_hi_ = std::isfinite(hi) ? hi - 1e-9 * std::max(hi - lo, timeEps(hi)) : hi;
  };
  restart();
  Trace trace;
  record(trace, columns);
  const double t0 = t_;
  const double t_end = t0 + duration;
  const double t_stop = std::min(t_end, options_.time_limit);
  long k = 1;
  double next_out = std::min(t0 + output_interval, t_end);
  auto bp = std::upper_bound(bps.begin(), bps.end(), t_ + timeEps(t_));
  while (t_ < t_stop - timeEps(t_stop)) {
    double next_bp = (bp != bps.end()) ? *bp : std::numeric_limits<double>::infinity();
    if (std::abs(next_bp - next_out) <= timeEps(next_out)) next_bp = next_out;
    setSegment(t_, next_bp);
    const double target = std::min({next_out, next_bp, t_stop});
    const StepStatus st = integrateTo(target, std::min(next_bp, t_stop));
    if (st.status != SimStatus::Reached) {
      setSegment(t_, std::numeric_limits<double>::infinity());
      record(trace, columns);
      trace.status = st;
      return trace;
    }
    if (bp != bps.end() && t_ >= next_bp - timeEps(next_bp)) {  // discontinuity of the schedule
      bp = std::upper_bound(bps.begin(), bps.end(), t_ + timeEps(t_));
      setSegment(t_, bp != bps.end() ? *bp : std::numeric_limits<double>::infinity());
      restart();
    }
    if (t_ >= next_out - timeEps(next_out)) {
      record(trace, columns);
      ++k;
      next_out = std::min(t0 + static_cast<double>(k) * output_interval, t_end);
    } else if (t_ >= t_stop - timeEps(t_stop)) {
      record(trace, columns);
    }
  }
  setSegment(t_, std::numeric_limits<double>::infinity());
  trace.status.t = t_;
  if (t_stop < t_end) {
    trace.status.status = SimStatus::TimeLimit;
    trace.status.message = "time limit reached";
  }
  return trace;
}

Trace Simulator::replay(const PiecewiseConstantRates& schedule, double duration, double output_interval) {
  schedule.validate(model_.n - 1);
  return replay(schedule.schedule(), duration, output_interval, schedule.breakpoints());
}

Trace Simulator::replay(const JointTrajectory& trajectory, double duration, double output_interval) {
  if (!trajectory.theta || !trajectory.thetadot) throw std::invalid_argument("Simulator::replay: empty trajectory");
  const int n = model_.n;
  VecX theta0(n - 1), thetadot0(n - 1), psi(n), psidot(n);
  trajectory.theta(t_, theta0);
  trajectory.thetadot(t_, thetadot0);
  absoluteAngles(y_(0), theta0, psi);
  attitudeRates(model_, query_data_, psi, thetadot0, psidot, L0_);
  y_.head(n) = psi;
  if (options_.drive == Drive::Torque) {
    y_.segment(n, n) = psidot;
    y_.segment(2 * n, n - 1) = theta0;
  }
  return replay(trajectory.thetadot, duration, output_interval, trajectory.breakpoints);
}

VecX Simulator::theta() const {
  VecX th(model_.n - 1);
  differences(y_.head(model_.n), th);
  return th;
}

VecX Simulator::psidot() const {
  const int n = model_.n;
  if (options_.drive == Drive::Torque) return y_.segment(n, n);
  VecX rates(n - 1), pd(n);
  currentRates(t_, rates);
  attitudeRates(model_, query_data_, y_.head(n), rates, pd, L0_);
  return pd;
}

VecX Simulator::thetadot() const {
  const VecX pd = psidot();
  VecX td(model_.n - 1);
  differences(pd, td);
  return td;
}

VecX Simulator::thetaRef() const {
  if (options_.drive == Drive::Torque) return y_.segment(2 * model_.n, model_.n - 1);
  return theta();
}

VecX Simulator::torque() const {
  if (options_.drive != Drive::Torque) throw std::logic_error("Simulator::torque: only for the torque drive");
  const int n = model_.n;
  VecX rates(n - 1), tau(n - 1);
  currentRates(t_, rates);
  servoTorque(y_.head(n), y_.segment(n, n), y_.segment(2 * n, n - 1), rates, tau);
  return tau;
}

Points2 Simulator::points() const {
  computePositions(model_, query_data_, y_.head(model_.n));
  return query_data_.points;
}

Vec2 Simulator::endA() const {
  computePositions(model_, query_data_, y_.head(model_.n));
  return query_data_.p_A;
}

Vec2 Simulator::endAVelocity() const {
  const VecX pd = psidot();
  computeVelocities(model_, query_data_, y_.head(model_.n), pd);
  return query_data_.v_A;
}

double Simulator::angularMomentum() const {
  const VecX pd = psidot();
  return symdock::angularMomentum(model_, query_data_, y_.head(model_.n), pd);
}

Vec2 Simulator::linearMomentum() const {
  const VecX pd = psidot();
  computeVelocities(model_, query_data_, y_.head(model_.n), pd);
  return symdock::linearMomentum(model_, query_data_);
}

double Simulator::kineticEnergy() const {
  const VecX pd = psidot();
  return symdock::kineticEnergy(model_, query_data_, y_.head(model_.n), pd);
}

double Simulator::work() const { return options_.drive == Drive::Torque ? y_(3 * model_.n - 1) : 0.0; }

void Simulator::measure(StateMeasure& m) const {
  const int n = model_.n;
  m.psi = y_.head(n);
  m.psidot.resize(n);
  if (options_.drive == Drive::Torque) {
    m.psidot = y_.segment(n, n);
  } else {
    currentRates(t_, measure_rates_);
    attitudeRates(model_, query_data_, m.psi, measure_rates_, m.psidot, L0_);
  }
  m.theta.resize(n - 1);
  differences(m.psi, m.theta);
  computeVelocities(model_, query_data_, m.psi, m.psidot);
  m.points = query_data_.points;
  m.v_A = query_data_.v_A;
  m.p = symdock::linearMomentum(model_, query_data_);
  m.L = symdock::angularMomentum(model_, query_data_, m.psi, m.psidot);
  m.T = symdock::kineticEnergy(model_, query_data_, m.psi, m.psidot);
  m.W = work();
}

void Simulator::measurePosture(StateMeasure& m) const {
  const int n = model_.n;
  m.psi = y_.head(n);
  m.theta.resize(n - 1);
  differences(m.psi, m.theta);
  computePositions(model_, query_data_, m.psi);
  m.points = query_data_.points;
}

void Simulator::record(Trace& trace, TraceColumns columns) const {
  if (columns != TraceColumns::All) {
    trace.t.push_back(t_);
    trace.psi.emplace_back(y_.head(model_.n));
    if (columns == TraceColumns::State) trace.psidot.push_back(psidot());
    return;
  }
  StateMeasure& m = record_measure_;
  measure(m);
  trace.t.push_back(t_);
  trace.psi.push_back(m.psi);
  trace.psidot.push_back(m.psidot);
  trace.theta.push_back(m.theta);
  trace.p_A.emplace_back(m.points.col(0));
  trace.v_A.push_back(m.v_A);
  trace.p.push_back(m.p);
  trace.L.push_back(m.L);
  trace.T.push_back(m.T);
  trace.W.push_back(m.W);
}

}  // namespace symdock
