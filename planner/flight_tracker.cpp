// symdock — the C flight tracker's bridge. See flight_tracker.hpp and docs/flight.md.
#include "planner/flight_tracker.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/controllers.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/errors.hpp"
#include "problems/sampling_jitter.hpp"

#include "symdock_flight.h"

#include <boost/crc.hpp>

#include <algorithm>
#include <bit>
#include <cstdarg>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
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

/// %.17g as a C double literal ("-0" becomes "-0.0": a negated integer zero would lose its sign).
std::string literal(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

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
  p.extra_time = validation.extra_time >= 0.0 ? validation.extra_time : std::max(2.0, 10.0 * dT);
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

namespace {

/// printf-style append (the generated source's exact text).
[[gnu::format(printf, 2, 3)]] void appendf(std::string& out, const char* format, ...) {
  std::va_list args, copy;
  va_start(args, format);
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n > 0) {
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(out.data() + at, static_cast<std::size_t>(n) + 1, format, args);
    out.resize(at + static_cast<std::size_t>(n));
  }
  va_end(args);
}

}  // namespace

FlightPlanSource flightPlanSource(const FlightPlanData& p) {
  const int N = p.n_joints, K = p.numKnots();
  FlightPlanSource src;
  std::string& h = src.header;
  appendf(h,
          "/* sdf_plan_data.h - the flight plan of '%s' as const data for symdock::flight (docs/flight.md §2.2).\n"
          " * Generated by symdock (planner/flight_tracker.cpp): do not edit. */\n"
          "#ifndef SDF_PLAN_DATA_H\n#define SDF_PLAN_DATA_H\n\n#include \"symdock_flight.h\"\n\n"
          "#define SDF_PLAN_DATA_N_LINKS %d\n#define SDF_PLAN_DATA_N_JOINTS %d\n#define SDF_PLAN_DATA_N_KNOTS %d\n\n"
          "extern const sdf_plan symdock_plan;\n\n#endif /* SDF_PLAN_DATA_H */\n",
          p.name.c_str(), p.n_links, N, K);

  std::string& c = src.source;
  appendf(c,
          "/* sdf_plan_data.c - the flight plan of '%s' (n = %d, N = %d, K = %d knots, T = %s s).\n"
          " * Generated by symdock (planner/flight_tracker.cpp): do not edit. Values are the planner's doubles;\n"
          " * the float build casts them (the CRCs of both builds are below). */\n"
          "#include \"sdf_plan_data.h\"\n\n"
          "#if SDF_MAX_JOINTS < %d\n"
          "#error \"this plan has N = %d symmetric joints: build every source with -DSDF_MAX_JOINTS=%d or more\"\n"
          "#endif\n\n"
          "#define SDF_PD_R(x) ((sdf_real)(x))\n\n",
          p.name.c_str(), p.n_links, N, K, literal(p.duration()).c_str(), N, N, N);
  auto array = [&](const char* type, const char* name, const std::vector<double>& v, bool real) {
    appendf(c, "static const %s %s[%zu] = {", type, name, v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      appendf(c, "%s%s%s%s%s", i ? "," : "", i % 4 == 0 ? "\n    " : " ", real ? "SDF_PD_R(" : "",
              literal(v[i]).c_str(), real ? ")" : "");
    }
    appendf(c, "};\n");
  };
  auto vec = [](const VecX& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  auto knots = [&](const MatX& m) {
    std::vector<double> out;
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < N; ++j) out.push_back(m(j, k));
    return out;
  };
  array("sdf_real", "sdf_pd_length", vec(p.length), true);
  array("sdf_real", "sdf_pd_mass_factor", vec(p.mass_factor), true);
  array("sdf_real", "sdf_pd_c", vec(p.c), true);
  array("sdf_time", "sdf_pd_knot_t", vec(p.knot_t), false);
  array("sdf_real", "sdf_pd_knot_q", knots(p.knot_q), true);
  array("sdf_real", "sdf_pd_knot_qd", knots(p.knot_qd), true);
  auto R = [](double v) { return "SDF_PD_R(" + literal(v) + ")"; };
  appendf(c, "\nconst sdf_plan symdock_plan = {\n");
  appendf(c, "    SDF_PLAN_SCHEMA,\n    (uint32_t)sizeof(sdf_real),\n");
  appendf(c, "    /* model */ {%d, %d, %d, %s, %s, sdf_pd_length, sdf_pd_mass_factor, sdf_pd_c},\n", p.n_links, N,
          p.parity, R(p.l_star).c_str(), R(p.total_length).c_str());
  appendf(c, "    /* gains */ {%s, %s, %s, %s, %s, %s, %s, %d},\n", R(p.gain).c_str(), R(p.feedback_sigma0).c_str(),
          R(p.final_sigma0).c_str(), R(p.final_lambda0).c_str(), R(p.singular_threshold).c_str(), R(p.speed).c_str(),
          R(p.capture_tolerance).c_str(), p.terminal_ramp);
  appendf(c, "    /* limits */ {%s, %s, %s, %s, %d},\n", R(p.max_rate).c_str(), R(p.encoder_min).c_str(),
          R(p.encoder_max).c_str(), R(p.max_target_range).c_str(), p.max_vision_dropout);
  appendf(c, "    /* timing */ {%s, %s, %s},\n", literal(p.sampling_time).c_str(), literal(p.extra_time).c_str(),
          literal(p.max_hold).c_str());
  appendf(c, "    /* trajectory */ {%d, %d, sdf_pd_knot_t, sdf_pd_knot_q, sdf_pd_knot_qd},\n", p.interpolation, K);
  appendf(c, "    /* target */ {{%s, %s}, {%s, %s}},\n", R(p.target_p0.x()).c_str(), R(p.target_p0.y()).c_str(),
          R(p.target_v.x()).c_str(), R(p.target_v.y()).c_str());
  appendf(c, "#if SDF_REAL_IS_FLOAT\n    0x%08Xu, 0x%08Xu\n#else\n    0x%08Xu, 0x%08Xu\n#endif\n};\n",
          flightPlanHeaderCrc(p, FlightReal::Float), flightPlanCrc(p, FlightReal::Float),
          flightPlanHeaderCrc(p, FlightReal::Double), flightPlanCrc(p, FlightReal::Double));
  return src;
}

void writeFlightPlanSource(const FlightPlanData& p, const std::string& directory) {
  std::filesystem::create_directories(directory);
  const FlightPlanSource src = flightPlanSource(p);
  for (const auto& [name, text] : {std::pair{kFlightPlanHeaderFile, &src.header}, std::pair{kFlightPlanSourceFile, &src.source}}) {
    const std::string path = directory + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("writeFlightPlanSource: cannot write " + path);
    const bool bad = std::fwrite(text->data(), 1, text->size(), f) != text->size();
    if (std::fclose(f) != 0 || bad) throw std::runtime_error("writeFlightPlanSource: error writing " + path);
  }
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

namespace {

/// tracker_log.csv's header line (docs/flight.md §6).
std::string trackerLogHeader(int joints) {
  std::string s = "t";
  for (int j = 1; j <= joints; ++j) s += ",theta_" + std::to_string(j);
  s += ",target_rel_x,target_rel_y,valid";
  for (int j = 1; j <= joints; ++j) s += ",rate_" + std::to_string(j);
  s += ",mode,status\n";
  return s;
}

/// One row: numbers as %.17g, valid / mode / status as integers.
std::string trackerLogLine(int joints, const FlightInput& in, const FlightOutput& out) {
  checkSize("tracker log: theta", in.theta.size(), joints);
  checkSize("tracker log: rate", out.rate.size(), joints);
  std::string s;
  char buf[64];
  auto num = [&](double v, bool comma) {
    std::snprintf(buf, sizeof buf, comma ? ",%.17g" : "%.17g", v);
    s += buf;
  };
  num(in.t, false);
  for (int j = 0; j < joints; ++j) num(in.theta(j), true);
  num(in.target_rel.x(), true);
  num(in.target_rel.y(), true);
  s += "," + std::to_string(in.valid);
  for (int j = 0; j < joints; ++j) num(out.rate(j), true);
  s += "," + std::to_string(out.mode) + "," + std::to_string(out.status) + "\n";
  return s;
}

}  // namespace

std::string trackerLogCsv(int joints, const std::vector<TrackerLogRow>& rows) {
  std::string s = trackerLogHeader(joints);
  for (const TrackerLogRow& row : rows) s += trackerLogLine(joints, row.in, row.out);
  return s;
}

TrackerLog::TrackerLog(const std::string& path, int joints) : path_(path), joints_(joints) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error("TrackerLog: cannot write " + path);
  std::fputs(trackerLogHeader(joints).c_str(), file_);
}

TrackerLog::~TrackerLog() {
  try {
    close();
  } catch (...) {
  }
}

void TrackerLog::write(const FlightInput& in, const FlightOutput& out) {
  if (!file_) throw std::logic_error("TrackerLog::write: closed");
  std::fputs(trackerLogLine(joints_, in, out).c_str(), file_);
  ++rows_;
}

void TrackerLog::close() {
  if (!file_) return;
  const bool bad = std::ferror(file_) != 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (bad || rc != 0) throw std::runtime_error("TrackerLog: error writing " + path_);
}

FlightResult flyFlight(const DockingProblem& problem, const Trajectory& trajectory, FlightTracker& tracker,
                       const FlightLoopOptions& options) {
  const ChainModel& chain = problem.chain;
  const SymmetricModel model = makeSymmetricModel(chain);
  const int n = chain.numLinks(), N = model.N;
  if (trajectory.empty() || trajectory.dimension() != N) {
    throw std::invalid_argument("flyFlight: the trajectory is empty or not of the symmetric model's dimension");
  }
  const ValidationOptions& vo = options.validation;
  if (vo.substeps < 1) throw std::invalid_argument("ValidationOptions.substeps: must be >= 1");
  const double dT = problem.control.sampling_time;
  const double T = trajectory.duration();
  const double extra = vo.extra_time >= 0.0 ? vo.extra_time : std::max(2.0, 10.0 * dT);
  const double t_end = T + extra;
  const double t_eps = 1e-9 * std::max(1.0, t_end);
  checkSensorErrors("flyFlight: control", problem.control.encoder_bias, problem.control.sampling_jitter, n - 1);
  if (const int st = tracker.init(); st != SDF_OK) {
    throw std::invalid_argument(std::string("flyFlight: sdf_init returned ") + flightStatusName(st));
  }
  JitterSequence jitter(problem.control.sampling_jitter);

  SimulatorOptions so = vo.simulator;
  so.events.clear();
  so.time_limit = std::numeric_limits<double>::infinity();
  Simulator sim(chain, so);
  const VecX& theta0 = problem.initial.joints;
  sim.resetFromJoints(initialBaseAngle(chain, theta0, 0.0), theta0, VecX::Zero(n - 1));

  FlightResult r;
  Points2 P(2, n + 1);
  VecX theta(n - 1), q(N);
  bool first = true;
  double frame0 = 0.0;
  auto frameAt = [&](const VecX& psi) {
    jointPositions(chain, psi, P);
    jointAngles(psi, theta);
    symmetricJoints(n, theta, q);
    const double angle = modelFrameAngle(chain, P, q);
    if (first) {
      frame0 = angle;
      first = false;
    }
    r.frame_rotation = std::max(r.frame_rotation, std::abs(wrapAngle(angle - frame0)));
  };
  const RateSchedule schedule = [&](double tt, RefVec out) {
    if (tracker.rate(tt, out) != SDF_OK) ++r.rate_errors;
  };
  std::vector<double> breakpoints;
  FlightOutput out;
  for (int k = 0;; ++k) {
    const double t = sim.t();
    const unsigned valid = options.valid ? options.valid(k, t) : (kFlightValidEncoders | kFlightValidVision);
    FlightInput in = sensorInput(problem, sim, valid);
    if (!(valid & kFlightValidVision)) in.target_rel.setConstant(std::numeric_limits<double>::quiet_NaN());
    // End A's velocity is that of the command arriving at this sample: read it before the step
    // (the simulator evaluates the schedule, sdf_rate, at the current time).
    const Vec2 v_A = sim.endAVelocity();
    const int st = tracker.step(in, out);
    if (options.log) options.log->write(in, out);
    frameAt(sim.psi());
    r.sample_t.push_back(t);
    ++r.samples;
    r.time = t;
    r.tracker_status = st;
    r.tracker_mode = out.mode;
    if (st == SDF_WARN_VISION_DROPOUT) ++r.dropout_samples;
    if (out.sigma_min > 0.0) r.min_sigma = std::min(r.min_sigma, out.sigma_min);
    const Vec2 pA = sim.endA();
    const Vec2 pT = problem.target.position + problem.target.velocity * t;
    r.final_error = (pT - pA).norm();
    if (t <= T + t_eps) {
      r.max_tracking_error = std::max(r.max_tracking_error, (endA(model, trajectory.position(std::min(t, T))) - pA).norm());
    }
    if (out.mode == SDF_MODE_CAPTURED) {
      r.status = DockingStatus::Captured;
      r.message = "captured: the tracker saw |target_rel| below the capture tolerance at a sample t >= T";
      jointPositions(chain, sim.psi(), P);
      const ContactState c = contactState(chain, problem.target, P, v_A);
      r.normal_speed = c.normal_speed;
      r.tangential_speed = c.tangential_speed;
      r.impulse = c.impulse;
      return r;
    }
    if (out.mode == SDF_MODE_SAFE_HOLD) {
      r.status = st == SDF_ERR_SINGULAR ? DockingStatus::Singular : DockingStatus::Timeout;
      r.message = std::string("safe hold: ") + flightStatusName(st);
      return r;
    }
    // The hold of validatePlan: dT (1 + x_k), cut at T with no sliver, then at T + extra.
    const double hold = dT * jitter.next();
    double h;
    if (t < T - t_eps) {
      h = std::min(hold, T - t);
      if (T - (t + h) < 1e-3 * dT) h = T - t;
    } else {
      h = std::min(hold, t_end - t);
    }
    breakpoints.clear();
    for (Eigen::Index i = 0; i < trajectory.times().size(); ++i) {
      const double tk = trajectory.times()(i);
      if (tk > t + t_eps && tk < t + h - t_eps) breakpoints.push_back(tk);
    }
    const Trace tr = sim.replay(schedule, h, h / vo.substeps, breakpoints);
    if (tr.status.status == SimStatus::Failure) {
      r.status = DockingStatus::SolverFailure;
      r.message = "integrator failure: " + tr.status.message;
      r.time = sim.t();
      return r;
    }
    for (std::size_t i = 1; i < tr.psi.size(); ++i) frameAt(tr.psi[i]);
  }
}

}  // namespace symdock
