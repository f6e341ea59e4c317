// symdock — the C flight tracker (flight/, docs/flight.md) on the ground: its plan built from a
// planned problem, the C trackers behind one interface, and the flight computer's measurements of
// the true state. The closed loop on the true free-floating dynamics (software in the loop) is
// validatePlan's (planner/validation.hpp: validatePlanWith flies any FlightTracker); the C source of
// the plan and the tracker log are rendered in handoff/ (handoff/flight_plan_source.hpp,
// handoff/tracker_log.hpp).
//
// The plan. makeFlightPlanData() turns (DockingProblem, Trajectory, ValidationOptions) into the
// contents of an sdf_plan (docs/flight.md §2.2) in double: the symmetric model (l_i, M_i, c_i, l*),
// the tracker's constants with the same defaults as validatePlan (gain, feedback damping
// sigma_0 = lambda_0 = feedback_damping l, the Eq. 43 solve's RateSolveOptions defaults after T,
// the singular guard, extra time), the limits, the trajectory's knots exactly as planned, and the
// target motion. The same data serves both builds of the C library: the CRC depends on the real
// type (docs/flight.md §2.3), flightPlanCrc() computes it for either, and fillSdfPlan() fills an
// sdf_plan of either build (it names no C type: Plan is sdf_plan of the including translation unit).
//
// The measurements. sensorInput() measures the true state as the flight computer would: encoders =
// true joint angles + control.encoder_bias; camera vector target_rel = R(psi_1)^T (P_T(t) - P_0)
// from the true end A, link 1's true angle and the target.
#pragma once

#include "dynamics/simulation.hpp"
#include "planner/flight_io.hpp"
#include "kinematics/types.hpp"
#include "planner/trajectory.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

/// The flight-only settings of a plan (docs/flight.md §2.2 "limits", §4 "faults").
struct FlightOptions {
  int max_vision_dropout = 2;      ///< samples in a row without vision that keep the degraded command (>= 0)
  /// Longest accepted interval between two samples as a multiple of dT; negative: 1.25 + the
  /// problem's jitter half width (the longest jittered hold is dT (1 + w)).
  double max_hold_factor = -1.0;
  double encoder_margin = 0.2;     ///< accepted encoder range: the joint limits widened by this [rad] (>= 0)
  /// Vision samples with a target_rel component beyond it are invalid [m]; negative: 2 l + |v_T| (T + extra).
  double max_target_range = -1.0;
};

/// The contents of an sdf_plan in double (docs/flight.md §2.2; field names as in symdock_flight.h).
struct FlightPlanData {
  std::string name;  ///< the problem's name (a comment in the generated source)
  int n_links = 0, n_joints = 0, parity = 0;
  double l_star = 0.0, total_length = 0.0;
  VecX length, mass_factor, c;  ///< size N
  double gain = 0.0, feedback_sigma0 = 0.0, final_sigma0 = 0.0, final_lambda0 = 0.0, singular_threshold = 0.0;
  double speed = 0.0, capture_tolerance = 0.0;
  int terminal_ramp = 2;  ///< gains.terminal_ramp: 0 held, 1 ramped to zero, 2 ramped to the arrival correction
  double max_rate = 0.0, encoder_min = 0.0, encoder_max = 0.0, max_target_range = 0.0;
  int max_vision_dropout = 0;
  double sampling_time = 0.0, extra_time = 0.0, max_hold = 0.0;
  int interpolation = 0;         ///< 0 cubic Hermite, 1 quadratic
  VecX knot_t;                   ///< size K [s]
  MatX knot_q, knot_qd;          ///< N x K [rad, rad/s]
  Vec2 target_p0 = Vec2::Zero(), target_v = Vec2::Zero();  ///< planning frame [m, m/s]
  int numKnots() const { return static_cast<int>(knot_t.size()); }
  double duration() const { return knot_t.size() ? knot_t(knot_t.size() - 1) : 0.0; }
};

/// Builds the plan (file comment). Throws LimitsError for more joints or knots than the C builds'
/// maxima allow (wideFlightMaxJoints() = 500, SDF_MAX_KNOTS = 4096), std::invalid_argument for an empty
/// trajectory, one of another dimension than the problem's N, or invalid options.
FlightPlanData makeFlightPlanData(const DockingProblem& problem, const Trajectory& trajectory,
                                  const ValidationOptions& validation = {}, const FlightOptions& flight = {});

enum class FlightReal { Double, Float };
inline const char* toString(FlightReal r) { return r == FlightReal::Double ? "double" : "float"; }

/// CRC-32/ISO-HDLC (boost::crc_32_type) of the plan's serialisation for the C build of real type
/// `real` (docs/flight.md §2.3): of the scalar fields (header_crc), and of everything (crc). Float
/// values are static_cast<float> of the doubles, as the generated source's casts produce them.
std::uint32_t flightPlanHeaderCrc(const FlightPlanData& plan, FlightReal real);
std::uint32_t flightPlanCrc(const FlightPlanData& plan, FlightReal real);

/// The arrays an sdf_plan points to, in the C build's real type (owned storage for fillSdfPlan).
template <class Real>
struct FlightPlanArrays {
  std::vector<Real> length, mass_factor, c, knot_q, knot_qd;  ///< knot-major K x N
  std::vector<double> knot_t;
};

/// Fills `plan` (an sdf_plan of the translation unit's C build, real type Real) from `data`, its
/// arrays into `arrays` (which must outlive the plan and not be resized), schema = `schema`
/// (SDF_PLAN_SCHEMA) and both CRCs from flightPlanCrc().
template <class Plan, class Real>
void fillSdfPlan(const FlightPlanData& data, std::uint32_t schema, FlightPlanArrays<Real>& arrays, Plan& plan) {
  const int N = data.n_joints, K = data.numKnots();
  auto reals = [](const VecX& v) {
    std::vector<Real> out(static_cast<std::size_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = static_cast<Real>(v(i));
    return out;
  };
  auto knots = [&](const MatX& m) {
    std::vector<Real> out(static_cast<std::size_t>(K) * static_cast<std::size_t>(N));
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < N; ++j) out[static_cast<std::size_t>(k * N + j)] = static_cast<Real>(m(j, k));
    return out;
  };
  arrays.length = reals(data.length);
  arrays.mass_factor = reals(data.mass_factor);
  arrays.c = reals(data.c);
  arrays.knot_q = knots(data.knot_q);
  arrays.knot_qd = knots(data.knot_qd);
  arrays.knot_t.assign(data.knot_t.data(), data.knot_t.data() + K);
  plan = Plan{};
  plan.schema = schema;
  plan.real_size = static_cast<std::uint32_t>(sizeof(Real));
  plan.model.n_links = data.n_links;
  plan.model.n_joints = data.n_joints;
  plan.model.parity = data.parity;
  plan.model.l_star = static_cast<Real>(data.l_star);
  plan.model.total_length = static_cast<Real>(data.total_length);
  plan.model.length = arrays.length.data();
  plan.model.mass_factor = arrays.mass_factor.data();
  plan.model.c = arrays.c.data();
  plan.gains.gain = static_cast<Real>(data.gain);
  plan.gains.feedback_sigma0 = static_cast<Real>(data.feedback_sigma0);
  plan.gains.final_sigma0 = static_cast<Real>(data.final_sigma0);
  plan.gains.final_lambda0 = static_cast<Real>(data.final_lambda0);
  plan.gains.singular_threshold = static_cast<Real>(data.singular_threshold);
  plan.gains.speed = static_cast<Real>(data.speed);
  plan.gains.capture_tolerance = static_cast<Real>(data.capture_tolerance);
  plan.gains.terminal_ramp = data.terminal_ramp;
  plan.limits.max_rate = static_cast<Real>(data.max_rate);
  plan.limits.encoder_min = static_cast<Real>(data.encoder_min);
  plan.limits.encoder_max = static_cast<Real>(data.encoder_max);
  plan.limits.max_target_range = static_cast<Real>(data.max_target_range);
  plan.limits.max_vision_dropout = data.max_vision_dropout;
  plan.timing.sampling_time = data.sampling_time;
  plan.timing.extra_time = data.extra_time;
  plan.timing.max_hold = data.max_hold;
  plan.trajectory.interpolation = data.interpolation;
  plan.trajectory.n_knots = K;
  plan.trajectory.knot_t = arrays.knot_t.data();
  plan.trajectory.knot_q = arrays.knot_q.data();
  plan.trajectory.knot_qd = arrays.knot_qd.data();
  for (int i = 0; i < 2; ++i) {
    plan.target.p0[i] = static_cast<Real>(data.target_p0(i));
    plan.target.v[i] = static_cast<Real>(data.target_v(i));
  }
  const FlightReal real = sizeof(Real) == sizeof(float) ? FlightReal::Float : FlightReal::Double;
  plan.header_crc = flightPlanHeaderCrc(data, real);
  plan.crc = flightPlanCrc(data, real);
}

/// An sdf_plan of the including translation unit's C build (Plan = sdf_plan, Real = sdf_real) with
/// its owned storage: `plan` points into `arrays`, both CRCs computed (fillSdfPlan). Movable (the
/// vectors keep their buffers), not copyable.
///   OwnedSdfPlan<sdf_plan, sdf_real> p(makeFlightPlanData(problem, trajectory), SDF_PLAN_SCHEMA);
///   sdf_init(&tracker, &p.plan);
template <class Plan, class Real>
struct OwnedSdfPlan {
  FlightPlanData data;
  FlightPlanArrays<Real> arrays;
  Plan plan{};
  std::uint32_t schema = 0;
  OwnedSdfPlan(FlightPlanData d, std::uint32_t plan_schema) : data(std::move(d)), schema(plan_schema) { refill(); }
  OwnedSdfPlan(const OwnedSdfPlan&) = delete;
  OwnedSdfPlan& operator=(const OwnedSdfPlan&) = delete;
  OwnedSdfPlan(OwnedSdfPlan&&) = default;
  OwnedSdfPlan& operator=(OwnedSdfPlan&&) = default;
  /// Rebuilds the arrays, the plan and its CRCs from `data` (after editing it).
  void refill() { fillSdfPlan(data, schema, arrays, plan); }
};

const char* toString(FlightMode mode);
/// The sdf_status name, e.g. "SDF_ERR_VISION_LOST" ("unknown" otherwise).
const char* flightStatusName(int status);

/// A C tracker of one build (double: makeFlightTracker and makeWideFlightTracker; float: the tests'
/// twin), on its own copy of the plan (planner/flight_tracker_bridge.inc). Statuses are sdf_status values.
class FlightTracker {
 public:
  virtual ~FlightTracker() = default;
  virtual int init() = 0;                                          ///< sdf_init (again)
  virtual int step(const FlightInput& in, FlightOutput& out) = 0;  ///< sdf_step
  virtual int rate(double t, RefVec rate) const = 0;               ///< sdf_rate, n-1 rates
  virtual FlightReal real() const = 0;
};

/// The double build's tracker, initialised (init() == SDF_OK, else it throws std::invalid_argument
/// naming the status): the flight build (symdock::flight) for up to its SDF_MAX_JOINTS = 50 joints,
/// the wide host build (makeWideFlightTracker) beyond.
std::unique_ptr<FlightTracker> makeFlightTracker(const FlightPlanData& plan);

/// The wide host build (symdock::flight_wide, docs/flight.md §5.1): the same sources in double with
/// SDF_MAX_JOINTS = wideFlightMaxJoints(), public names sdfw_ (flight/sdf_host_names.h). Same
/// contract as makeFlightTracker; on a plan both builds accept, both give the same commands.
std::unique_ptr<FlightTracker> makeWideFlightTracker(const FlightPlanData& plan);
int wideFlightMaxJoints();
/// The flight build's SDF_MAX_JOINTS (50): a plan with more joints is flown on the ground by the
/// wide build, and its export is compiled with -DSDF_MAX_JOINTS=N (docs/flight.md §5.1).
int flightMaxJoints();

/// The flight computer's measurements of the true state (file comment): t = sim.t(), encoders
/// theta + control.encoder_bias, target_rel = R(psi_1)^T (P_T(t) - P_0), the given validity flags.
FlightInput sensorInput(const DockingProblem& problem, const Simulator& sim,
                        unsigned valid = kFlightValidEncoders | kFlightValidVision);

}  // namespace symdock
