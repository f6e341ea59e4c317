// symdock — the C flight tracker's bridge. See flight_tracker.hpp and docs/flight.md.
#include "planner/flight_tracker.hpp"

#include "dynamics/controllers.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/errors.hpp"

#include "symdock_flight.h"

#include <boost/crc.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <type_traits>

#include "planner/flight_tracker_bridge.inc"

namespace symdock {

static_assert(static_cast<int>(FlightMode::Track) == SDF_MODE_TRACK);
static_assert(static_cast<int>(FlightMode::Terminal) == SDF_MODE_TERMINAL);
static_assert(static_cast<int>(FlightMode::Feedback) == SDF_MODE_FEEDBACK);
static_assert(static_cast<int>(FlightMode::Captured) == SDF_MODE_CAPTURED);
static_assert(static_cast<int>(FlightMode::SafeHold) == SDF_MODE_SAFE_HOLD);
static_assert(kFlightSingular == SDF_ERR_SINGULAR && kFlightTimeout == SDF_ERR_TIMEOUT && kFlightOk == SDF_OK);
static_assert(kFlightValidEncoders == SDF_VALID_ENCODERS && kFlightValidVision == SDF_VALID_VISION);
static_assert(std::is_same_v<sdf_real, double>, "the planner links the double build");

namespace {

/// The serialisation of docs/flight.md §2.3 into boost::crc_32_type.
class PlanSerializer {
 public:
  explicit PlanSerializer(FlightReal real) : real_(real) {}
  void u32(std::uint32_t v) {
    unsigned char b[4];
    for (int i = 0; i < 4; ++i) b[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFFu);
    crc_.process_bytes(b, 4);
  }
  void i32(int v) { u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(v))); }
  void f64(double v) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    u32(static_cast<std::uint32_t>(u & 0xFFFFFFFFu));
    u32(static_cast<std::uint32_t>(u >> 32));
  }
  void real(double v) {
    if (real_ == FlightReal::Double) {
      f64(v);
    } else {
      u32(std::bit_cast<std::uint32_t>(static_cast<float>(v)));
    }
  }
  std::uint32_t value() const { return crc_.checksum(); }

 private:
  FlightReal real_;
  boost::crc_32_type crc_;
};

void serializeHeader(const FlightPlanData& p, FlightReal real, PlanSerializer& s) {
  s.u32(SDF_PLAN_SCHEMA);
  s.u32(real == FlightReal::Double ? 8u : 4u);
  s.i32(p.n_links);
  s.i32(p.n_joints);
  s.i32(p.parity);
  s.real(p.l_star);
  s.real(p.total_length);
  for (double v : {p.gain, p.feedback_sigma0, p.final_sigma0, p.final_lambda0, p.singular_threshold, p.speed,
                   p.capture_tolerance}) {
    s.real(v);
  }
  s.i32(p.terminal_ramp);
  for (double v : {p.max_rate, p.encoder_min, p.encoder_max, p.max_target_range}) s.real(v);
  s.i32(p.max_vision_dropout);
  s.f64(p.sampling_time);
  s.f64(p.extra_time);
  s.f64(p.max_hold);
  s.i32(p.interpolation);
  s.i32(p.numKnots());
  s.real(p.target_p0.x());
  s.real(p.target_p0.y());
  s.real(p.target_v.x());
  s.real(p.target_v.y());
}

const char* kStatusNames[] = {"SDF_OK",
                              "SDF_ERR_NULL",
                              "SDF_ERR_NOT_INITIALISED",
                              "SDF_ERR_SCHEMA",
                              "SDF_ERR_SIZE",
                              "SDF_ERR_HEADER_CRC",
                              "SDF_ERR_CRC",
                              "SDF_ERR_PLAN_VALUE",
                              "SDF_ERR_TIME_INVALID",
                              "SDF_ERR_TIME_BACKWARDS",
                              "SDF_ERR_TIME_JUMP",
                              "SDF_ERR_ENCODER",
                              "SDF_WARN_VISION_DROPOUT",
                              "SDF_ERR_VISION_LOST",
                              "SDF_ERR_SINGULAR",
                              "SDF_ERR_TIMEOUT",
                              "SDF_ERR_NUMERIC",
                              "SDF_ERR_SAFE_HOLD",
                              "SDF_ERR_NO_SAMPLE",
                              "SDF_ERR_TIME_RANGE",
                              "SDF_ERR_ABI"};
static_assert(std::size(kStatusNames) == SDF_ERR_ABI + 1);

}  // namespace

const char* toString(FlightMode mode) {
  switch (mode) {
    case FlightMode::Track: return "track";
    case FlightMode::Terminal: return "terminal";
    case FlightMode::Feedback: return "feedback";
    case FlightMode::Captured: return "captured";
    case FlightMode::SafeHold: return "safe_hold";
  }
  return "unknown";
}

const char* flightStatusName(int status) {
  return status >= 0 && status < static_cast<int>(std::size(kStatusNames)) ? kStatusNames[status] : "unknown";
}

FlightPlanData makeFlightPlanData(const DockingProblem& problem, const Trajectory& trajectory,
                                  const ValidationOptions& validation, const FlightOptions& flight) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N, K = trajectory.numKnots();
  if (trajectory.empty() || trajectory.dimension() != N) {
    throw std::invalid_argument("makeFlightPlanData: the trajectory is empty or not of the symmetric model's dimension");
  }
  const int max_joints = std::max(SDF_MAX_JOINTS, wideFlightMaxJoints());
  if (N > max_joints || K > SDF_MAX_KNOTS) {
    throw LimitsError("the tracker is built for at most " + std::to_string(max_joints) + " symmetric joints (" +
                      std::to_string(2 * max_joints + 1) + " links) and " + std::to_string(SDF_MAX_KNOTS) +
                      " knots (SDF_MAX_JOINTS of its wide build, SDF_MAX_KNOTS in flight/symdock_flight.h); this plan has N = " +
                      std::to_string(N) + ", K = " + std::to_string(K) + ", so it cannot be validated or exported");
  }
  if (!(validation.gain > 0.0 && validation.gain < 2.0)) throw std::invalid_argument("ValidationOptions.gain: must be in (0, 2)");
  if (!(validation.feedback_damping > 0.0)) throw std::invalid_argument("ValidationOptions.feedback_damping: must be > 0");
  if (flight.max_vision_dropout < 0) throw std::invalid_argument("FlightOptions.max_vision_dropout: must be >= 0");
  if (!(flight.encoder_margin >= 0.0)) throw std::invalid_argument("FlightOptions.encoder_margin: must be >= 0");
  const double dT = problem.control.sampling_time;
  const double T = trajectory.duration();
  FlightPlanData p;
  p.name = problem.name;
  p.n_links = model.n_links;
  p.n_joints = N;
  p.parity = model.n_links % 2;
  p.l_star = model.l_star;
  p.total_length = model.total_length;
  p.length = model.l;
  p.mass_factor = model.M;
  p.c = model.c;
  // The validation tracker's constants (planner/validation.cpp), docs/physics.md §12.
  p.gain = validation.gain;
  p.feedback_sigma0 = validation.feedback_damping * model.total_length;
  const RateSolveOptions after_T;  // validatePlan's Eq. 43 solve after T uses the defaults
  p.final_sigma0 = after_T.sigma_threshold;
  p.final_lambda0 = after_T.damping;
  p.singular_threshold = validation.singular_threshold >= 0.0 ? validation.singular_threshold
                                                              : kDefaultSingularFraction * model.total_length;
  if (!(std::isfinite(validation.feedback_speed) && validation.feedback_speed <= plausible::kMaxSpeed)) {
    throw std::invalid_argument("ValidationOptions.feedback_speed: must be finite and at most 10 m/s");
  }
  p.speed = validation.feedback_speed > 0.0 ? validation.feedback_speed : problem.control.speed;
  p.capture_tolerance = problem.control.capture_tolerance;
  p.terminal_ramp = validation.terminal_ramp ? (validation.arrival_correction ? 2 : 1) : 0;
  p.max_rate = problem.joints.max_rate;
  p.encoder_min = problem.joints.limit_min - flight.encoder_margin;
  p.encoder_max = problem.joints.limit_max + flight.encoder_margin;
  p.max_vision_dropout = flight.max_vision_dropout;
  p.sampling_time = dT;
  p.extra_time = feedbackTimeAfterT(validation, dT);
  const double factor = flight.max_hold_factor > 0.0 ? flight.max_hold_factor
                                                     : 1.25 + problem.control.sampling_jitter.half_width;
  if (!(factor >= 1.0)) throw std::invalid_argument("FlightOptions.max_hold_factor: must be >= 1");
  p.max_hold = factor * dT;
  p.max_target_range = flight.max_target_range > 0.0
                           ? flight.max_target_range
                           : 2.0 * model.total_length + problem.target.velocity.norm() * (T + p.extra_time);
  p.interpolation = trajectory.interpolation() == Interpolation::CubicHermite ? SDF_INTERP_CUBIC_HERMITE
                                                                               : SDF_INTERP_QUADRATIC;
  p.knot_t = trajectory.times();
  p.knot_q = trajectory.knotPositions();
  p.knot_qd = trajectory.knotVelocities();
  p.target_p0 = problem.target.position;
  p.target_v = problem.target.velocity;
  return p;
}

std::uint32_t flightPlanHeaderCrc(const FlightPlanData& plan, FlightReal real) {
  PlanSerializer s(real);
  serializeHeader(plan, real, s);
  return s.value();
}

std::uint32_t flightPlanCrc(const FlightPlanData& p, FlightReal real) {
  PlanSerializer s(real);
  serializeHeader(p, real, s);
  for (const VecX* v : {&p.length, &p.mass_factor, &p.c}) {
    for (Eigen::Index i = 0; i < v->size(); ++i) s.real((*v)(i));
  }
  for (Eigen::Index k = 0; k < p.knot_t.size(); ++k) s.f64(p.knot_t(k));
  for (const MatX* m : {&p.knot_q, &p.knot_qd}) {
    for (Eigen::Index k = 0; k < m->cols(); ++k)
      for (Eigen::Index j = 0; j < m->rows(); ++j) s.real((*m)(j, k));
  }
  return s.value();
}

int flightMaxJoints() { return SDF_MAX_JOINTS; }

std::unique_ptr<FlightTracker> makeFlightTracker(const FlightPlanData& plan) {
  if (plan.n_joints > SDF_MAX_JOINTS) return makeWideFlightTracker(plan);
  return std::make_unique<CFlightTracker>(plan, "makeFlightTracker");
}

FlightInput sensorInput(const DockingProblem& problem, const Simulator& sim, unsigned valid) {
  FlightInput in;
  in.t = sim.t();
  in.theta = sim.theta();
  if (problem.control.encoder_bias.size() > 0) in.theta += problem.control.encoder_bias;
  const Vec2 target = problem.target.position + problem.target.velocity * in.t;
  // Link 1's frame: origin P_0, x along P_0 -> P_1 (angle psi_1), y at +90 deg (docs/flight.md §2.4).
  in.target_rel = rotation(sim.psi()(0)).transpose() * (target - sim.endA());
  in.valid = valid;
  return in;
}

}  // namespace symdock
