#include "problems/problem.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

namespace symdock {
namespace {

double degToRad(double deg) { return deg * kDegToRad; }
double radToDeg(double rad) { return rad / kDegToRad; }
// Slack for comparing converted degrees with their bounds (180 deg, 90 deg): a few ulps.
constexpr double kAngleSlack = 1e-12;

/// Messages are one line: newlines and tabs from YAML text or parser messages become spaces.
std::string oneLine(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r' || c == '\t'; }, ' ');
  return s;
}

[[noreturn]] void fail(const std::string& file, const std::string& field, const std::string& reason) {
  throw ProblemError(oneLine(file), oneLine(field), oneLine(reason));
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}
std::string deg(double rad) { return num(radToDeg(rad)); }

std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }
std::string joined(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// ------------------------------------------------------------------------------------------------
// Value rules: the single implementation, used by validate() and therefore by the loader.
// ------------------------------------------------------------------------------------------------
struct Rules {
  std::string src;

  void finite(double v, const std::string& field) const {
    if (!std::isfinite(v)) fail(src, field, "must be finite, got " + num(v));
  }
  void positive(double v, const std::string& field) const {
    finite(v, field);
    if (v <= 0.0) fail(src, field, "must be > 0, got " + num(v));
  }
  void nonNegative(double v, const std::string& field) const {
    finite(v, field);
    if (v < 0.0) fail(src, field, "must be >= 0, got " + num(v));
  }
  /// An angle stored in radians whose file field is in degrees.
  void finiteAngle(double rad, const std::string& field) const {
    if (!std::isfinite(rad)) fail(src, field, "must be finite, got " + deg(rad) + " deg");
  }
  void vec2(const Vec2& v, const std::string& field) const {
    finite(v.x(), indexed(field, 0));
    finite(v.y(), indexed(field, 1));
  }
  /// A plausible range (problem.hpp, namespace plausible); `unit` is appended to the interval.
  void within(double v, const Range& range, const std::string& field, const std::string& unit) const {
    finite(v, field);
    if (!range.contains(v)) fail(src, field, "must be in " + interval(range) + unit + ", got " + num(v));
  }
  /// The same for an angle stored in radians whose file field and range are in degrees.
  void withinDeg(double rad, const Range& range_deg, const std::string& field) const {
    finiteAngle(rad, field);
    const Range r{degToRad(range_deg.min) - kAngleSlack, degToRad(range_deg.max) + kAngleSlack};
    if (!r.contains(rad)) fail(src, field, "must be in " + interval(range_deg) + " deg, got " + deg(rad));
  }
  /// A point of the problem's space: both coordinates within +-kMaxPositionLengths L.
  void position(const Vec2& v, const std::string& field, double total_length) const {
    vec2(v, field);
    const double bound = plausible::kMaxPositionLengths * total_length;
    for (int k = 0; k < 2; ++k) {
      if (std::abs(v(k)) > bound) {
        fail(src, indexed(field, static_cast<std::size_t>(k)),
             "must be within +-" + num(plausible::kMaxPositionLengths) + " L = +-" + num(bound) + " m (L = " +
                 num(total_length) + " m, the structure's total length), got " + num(v(k)));
      }
    }
  }
  static std::string interval(const Range& r) { return "[" + num(r.min) + ", " + num(r.max) + "]"; }
};

/// Link rules live in kinematics validate(ChainModel); re-report its messages
/// ("links[i].field: reason" or "chain: reason") with the problem's path.
void validateChain(const Rules& r, const ChainModel& chain) {
  try {
    validate(chain);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const std::size_t colon = msg.find(": ");
    if (colon != std::string::npos && msg.rfind("links[", 0) == 0) {
      fail(r.src, "structure." + msg.substr(0, colon), msg.substr(colon + 2));
    }
    if (colon != std::string::npos && msg.rfind("chain", 0) == 0) {
      fail(r.src, "structure.links", msg.substr(colon + 2));
    }
    fail(r.src, "structure.links", msg);
  }
  const std::size_t n = chain.links.size();
  std::size_t lightest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Link& k = chain.links[i];
    const std::string base = indexed("structure.links", i) + ".";
    r.within(k.length, plausible::kLinkLength, base + "length", " m");
    r.within(k.mass, plausible::kLinkMass, base + "mass", " kg");
    const double ml2 = k.mass * k.length * k.length;
    const Range inertia{plausible::kInertiaRatio.min * ml2, plausible::kInertiaRatio.max * ml2};
    if (!inertia.contains(k.inertia)) {
      fail(r.src, base + "inertia",
           "must be in " + Rules::interval(plausible::kInertiaRatio) + " x m l^2 = " + Rules::interval(inertia) +
               " kg m^2, got " + num(k.inertia));
    }
    const Range radius{0.0, plausible::kRadiusRatio.max * k.length};
    if (!radius.contains(k.radius)) {
      fail(r.src, base + "radius",
           "must be in [0, " + num(plausible::kRadiusRatio.max) + " x length] = " + Rules::interval(radius) +
               " m, got " + num(k.radius));
    }
    if (k.mass < chain.links[lightest].mass) lightest = i;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double m = chain.links[i].mass, m_min = chain.links[lightest].mass;
    if (m > plausible::kMaxMassRatio * m_min) {
      fail(r.src, indexed("structure.links", i) + ".mass",
           "must be at most " + num(plausible::kMaxMassRatio) + " x the lightest link's (links[" +
               std::to_string(lightest) + "], " + num(m_min) + " kg), got " + num(m) + " kg");
    }
  }
}

/// A servo gain, checked as its time constant tau (plausible::kServoTimeConstant) for the chain's
/// inertia scale J: rate-mode kp = J / tau, position-mode kp = J / tau^2, kd = 2 J / tau.
enum class Gain { RateKp, PositionKp, Kd };
void servoGain(const Rules& r, double gain, Gain kind, double J, const std::string& field) {
  r.positive(gain, field);
  const Range tau = plausible::kServoTimeConstant;
  const char* formula = kind == Gain::RateKp ? "J / kp" : kind == Gain::PositionKp ? "sqrt(J / kp)" : "2 J / kd";
  const char* unit = kind == Gain::PositionKp ? "N m/rad" : "N m s/rad";
  const double c = kind == Gain::Kd ? 2.0 * J : J;
  const Range g = kind == Gain::PositionKp ? Range{c / (tau.max * tau.max), c / (tau.min * tau.min)}
                                           : Range{c / tau.max, c / tau.min};
  if (!g.contains(gain)) {
    fail(r.src, field,
         "must be in " + Rules::interval(g) + " " + unit + " (a servo time constant " + formula + " in " +
             Rules::interval(tau) + " s; J = " + num(J) + " kg m^2, the chain's inertia scale), got " + num(gain));
  }
}

void validateJoints(const Rules& r, const JointSpec& j, const ChainModel& chain) {
  const std::string base = "structure.joints.";
  const double bound = std::numbers::pi + kAngleSlack;
  const double lim[2] = {j.limit_min, j.limit_max};
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string field = indexed(base + "limits_deg", k);
    r.finiteAngle(lim[k], field);
    if (std::abs(lim[k]) > bound) fail(r.src, field, "must be in [-180, 180] deg, got " + deg(lim[k]));
  }
  if (!(j.limit_min < j.limit_max)) {
    fail(r.src, base + "limits_deg",
         "min must be < max, got [" + deg(j.limit_min) + ", " + deg(j.limit_max) + "] deg");
  }
  r.positive(j.max_rate, base + "max_rate");
  r.within(j.max_rate, plausible::kJointRate, base + "max_rate", " rad/s");
  r.positive(j.max_accel, base + "max_accel");
  r.within(j.max_accel, plausible::kJointAccel, base + "max_accel", " rad/s^2");
  if (j.max_torque) {
    r.positive(*j.max_torque, base + "max_torque");
    r.within(*j.max_torque, plausible::kJointTorque, base + "max_torque", " N m");
  }
  if (j.servo.mode != ServoSpec::Mode::Rate && j.servo.mode != ServoSpec::Mode::Position) {
    fail(r.src, base + "servo.mode", "must be one of rate, position");
  }
  const double J = servoInertiaScale(chain);
  const bool position = j.servo.mode == ServoSpec::Mode::Position;
  if (j.servo.kp) servoGain(r, *j.servo.kp, position ? Gain::PositionKp : Gain::RateKp, J, base + "servo.kp");
  if (j.servo.kd) servoGain(r, *j.servo.kd, Gain::Kd, J, base + "servo.kd");  // used by the position servo
}

void validateInitial(const Rules& r, const InitialSpec& ini, const JointSpec& j, int n_links) {
  const std::string field = "initial.joints_deg";
  const Eigen::Index expected = n_links - 1;
  if (ini.joints.size() != expected) {
    fail(r.src, field,
         "expected " + std::to_string(expected) + " values (n - 1 joints for " + std::to_string(n_links) +
             " links), got " + std::to_string(ini.joints.size()));
  }
  for (Eigen::Index k = 0; k < ini.joints.size(); ++k) {
    const std::string f = indexed(field, static_cast<std::size_t>(k));
    const double q = ini.joints(k);
    r.finiteAngle(q, f);
    if (q < j.limit_min || q > j.limit_max) {
      fail(r.src, f,
           "must be within structure.joints.limits_deg [" + deg(j.limit_min) + ", " + deg(j.limit_max) +
               "], got " + deg(q));
    }
  }
  r.withinDeg(ini.base_attitude, plausible::kAttitudeDeg, "initial.base_attitude_deg");
}

void validateTarget(const Rules& r, const TargetSpec& t, double total_length) {
  r.position(t.position, "target.position", total_length);
  r.vec2(t.velocity, "target.velocity");
  if (t.velocity.norm() > plausible::kMaxSpeed) {
    fail(r.src, "target.velocity",
         "its norm must be <= " + num(plausible::kMaxSpeed) + " m/s, got " + num(t.velocity.norm()) + " m/s");
  }
  if (t.docking_axis) r.withinDeg(*t.docking_axis, plausible::kAttitudeDeg, "target.docking_axis_deg");
  const std::string tol = "target.axis_tolerance_deg";
  r.finiteAngle(t.axis_tolerance, tol);
  if (t.axis_tolerance <= 0.0 || t.axis_tolerance > 0.5 * std::numbers::pi + kAngleSlack) {
    fail(r.src, tol, "must be in (0, 90] deg, got " + deg(t.axis_tolerance));
  }
  const Range speed{0.0, plausible::kMaxSpeed};
  r.nonNegative(t.capture_speed_min, "target.capture_speed[0]");
  r.within(t.capture_speed_min, speed, "target.capture_speed[0]", " m/s");
  r.finite(t.capture_speed_max, "target.capture_speed[1]");
  r.within(t.capture_speed_max, speed, "target.capture_speed[1]", " m/s");
  if (!(t.capture_speed_min < t.capture_speed_max)) {
    fail(r.src, "target.capture_speed",
         "min must be < max, got [" + num(t.capture_speed_min) + ", " + num(t.capture_speed_max) + "]");
  }
  r.nonNegative(t.max_tangential_speed, "target.max_tangential_speed");
  r.within(t.max_tangential_speed, speed, "target.max_tangential_speed", " m/s");
  if (std::isnan(t.mass) || t.mass <= 0.0) {
    fail(r.src, "target.mass", "must be > 0 or inf, got " + num(t.mass));
  }
  if (!std::isinf(t.mass) && !plausible::kTargetMass.contains(t.mass)) {
    fail(r.src, "target.mass", "must be in " + Rules::interval(plausible::kTargetMass) + " kg or inf, got " + num(t.mass));
  }
}

/// A time limit [s] that the closed loop (or a validation flight) covers sample by sample, the
/// shortest hold being dT (1 - w) under the sampling jitter w (validated before).
void sampledTime(const Rules& r, double t, const ControlSpec& c, const std::string& field) {
  const double samples = plausible::kMaxSamples;
  const double w = c.sampling_jitter.half_width;
  const double max = samples * (c.sampling_time * (1.0 - w));
  if (t > max) {
    fail(r.src, field,
         "must be <= " + num(samples) + " samples of " +
             (w > 0.0 ? "the shortest hold control.sampling_time (1 - sampling_jitter.half_width)" : "control.sampling_time") +
             " = " + num(max) + " s, got " + num(t));
  }
}

void validateControl(const Rules& r, const ControlSpec& c, double total_length, int n_links) {
  r.positive(c.sampling_time, "control.sampling_time");
  r.within(c.sampling_time, plausible::kSamplingTime, "control.sampling_time", " s");
  r.positive(c.speed, "control.speed");
  r.within(c.speed, plausible::kControlSpeed, "control.speed", " m/s");
  r.positive(c.capture_tolerance, "control.capture_tolerance");
  const Range tolerance{plausible::kMinCaptureTolerance, total_length};
  if (!tolerance.contains(c.capture_tolerance)) {
    fail(r.src, "control.capture_tolerance",
         "must be in [" + num(tolerance.min) + " m, L] = " + Rules::interval(tolerance) +
             " m (L the structure's total length), got " + num(c.capture_tolerance));
  }
  r.within(c.sampling_jitter.half_width, plausible::kSamplingJitter, "control.sampling_jitter.half_width", " (of dT)");
  r.positive(c.time_limit, "control.time_limit");
  sampledTime(r, c.time_limit, c, "control.time_limit");
  r.nonNegative(c.noise.std, "control.noise.std");
  if (c.noise.std > total_length) {
    fail(r.src, "control.noise.std",
         "must be in [0, L] = [0, " + num(total_length) + "] m (L the structure's total length), got " + num(c.noise.std));
  }
  // Encoder bias of the closed loops, per joint.
  if (c.encoder_bias.size() != 0 && c.encoder_bias.size() != n_links - 1) {
    fail(r.src, "control.encoder_bias_deg",
         "expected one value or " + std::to_string(n_links - 1) + " values (n - 1 joints for " + std::to_string(n_links) +
             " links), got " + std::to_string(c.encoder_bias.size()));
  }
  for (Eigen::Index k = 0; k < c.encoder_bias.size(); ++k) {
    const std::string f = indexed("control.encoder_bias_deg", static_cast<std::size_t>(k));
    r.withinDeg(c.encoder_bias(k), plausible::kEncoderBiasDeg, f);
  }
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Twice the signed area (positive: counter-clockwise).
double doubleSignedArea(const std::vector<Vec2>& v) {
  double s = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) s += cross(v[k], v[(k + 1) % v.size()]);
  return s;
}

/// Convex, simple, non-degenerate; counter-clockwise too when `require_ccw` (the stored form). The
/// loader runs it with require_ccw = false on the file's vertex order, so that vertex numbers in
/// messages are the file's, before it reverses a clockwise polygon.
void validatePolygon(const Rules& r, const Polygon& poly, const std::string& field, bool require_ccw) {
  const std::vector<Vec2>& v = poly.vertices;
  const std::size_t m = v.size();
  if (m < 3) fail(r.src, field, "needs at least 3 vertices, got " + std::to_string(m));
  if (m > plausible::kMaxPolygonVertices) {
    fail(r.src, field,
         "needs at most " + std::to_string(plausible::kMaxPolygonVertices) + " vertices, got " + std::to_string(m));
  }
  for (std::size_t k = 0; k < m; ++k) r.vec2(v[k], indexed(field, k));
  for (std::size_t k = 0; k < m; ++k) {
    if ((v[(k + 1) % m] - v[k]).norm() == 0.0) {
      fail(r.src, field, "vertices " + std::to_string(k) + " and " + std::to_string((k + 1) % m) + " coincide");
    }
  }
  double extent = 0.0;
  for (const Vec2& p : v) extent = std::max(extent, (p - v[0]).norm());
  const double area2 = doubleSignedArea(v);
  if (std::abs(area2) <= 1e-12 * extent * extent) fail(r.src, field, "is degenerate (zero area)");
  if (require_ccw && area2 < 0.0) fail(r.src, field, "must be counter-clockwise, vertices are clockwise");
  const double orientation = area2 > 0.0 ? 1.0 : -1.0;
  double turning = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 e1 = v[k] - v[(k + m - 1) % m];
    const Vec2 e2 = v[(k + 1) % m] - v[k];
    const double c = orientation * cross(e1, e2);
    if (c < -1e-12 * e1.norm() * e2.norm()) {
      fail(r.src, field, "must be convex, turns the other way at vertex " + std::to_string(k));
    }
    if (c <= 1e-12 * e1.norm() * e2.norm()) {
      fail(r.src, field, "is degenerate, vertex " + std::to_string(k) + " is collinear with its neighbours");
    }
    turning += std::atan2(c, e1.dot(e2));
  }
  // All left turns but winding more than once (a star) is not convex either.
  if (std::abs(turning - 2.0 * std::numbers::pi) > 1e-6) {  // turning is orientation-corrected
    fail(r.src, field, "must be convex and simple, its boundary winds " + num(turning / (2.0 * std::numbers::pi)) +
                           " times");
  }
}

void validateObstacles(const Rules& r, const std::vector<Obstacle>& obstacles, double total_length) {
  if (obstacles.size() > plausible::kMaxObstacles) {
    fail(r.src, "obstacles",
         "at most " + std::to_string(plausible::kMaxObstacles) + " obstacles, got " + std::to_string(obstacles.size()));
  }
  const double far = plausible::kMaxPositionLengths * total_length;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    const std::string base = indexed("obstacles", i);
    if (o.kind == Obstacle::Kind::Circle) {
      r.position(o.circle.center, base + ".circle.center", total_length);
      r.positive(o.circle.radius, base + ".circle.radius");
      if (o.circle.radius > far) {
        fail(r.src, base + ".circle.radius",
             "must be <= " + num(plausible::kMaxPositionLengths) + " L = " + num(far) + " m (L = " + num(total_length) +
                 " m, the structure's total length), got " + num(o.circle.radius));
      }
    } else if (o.kind == Obstacle::Kind::Polygon) {
      validatePolygon(r, o.polygon, base + ".polygon", true);
      for (std::size_t k = 0; k < o.polygon.vertices.size(); ++k) {
        r.position(o.polygon.vertices[k], indexed(base + ".polygon", k), total_length);
      }
    } else {
      fail(r.src, base, "must be a circle or a polygon");
    }
  }
}

void validatePlanning(const Rules& r, const PlanningSpec& p, double total_length, const ControlSpec& control) {
  if (p.objective != PlanningSpec::Objective::Time && p.objective != PlanningSpec::Objective::Impact) {
    fail(r.src, "planning.objective", "must be one of time, impact");
  }
  r.positive(p.time_limit, "planning.time_limit");
  r.within(p.time_limit, plausible::kPlanningTimeLimit, "planning.time_limit", " s");
  sampledTime(r, p.time_limit, control, "planning.time_limit");  // the validation flight
  r.nonNegative(p.clearance, "planning.clearance");
  if (p.robust) {
    for (const auto& [value, field] : {std::pair{p.robust->docked, "planning.robust.docked"},
                                       std::pair{p.robust->confidence, "planning.robust.confidence"}}) {
      if (!(value >= 0.5 && value <= 0.9999)) fail(r.src, field, "must be in [0.5, 0.9999], got " + num(value));
    }
  }
  if (p.clearance > total_length) {
    fail(r.src, "planning.clearance",
         "must be in [0, L] = [0, " + num(total_length) + "] m (L the structure's total length), got " + num(p.clearance));
  }
}

// ------------------------------------------------------------------------------------------------
// Loader: structure and types of the YAML document; values are left to validate().
// ------------------------------------------------------------------------------------------------
std::string kindName(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

/// A YAML number: decimal (from_chars, general format) or inf/.inf/infinity/nan/.nan in any case,
/// optionally signed. `out_of_range` reports a decimal beyond the range of double.
std::optional<double> parseDouble(const std::string& text, bool& out_of_range) {
  out_of_range = false;
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  bool negative = false;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    negative = t[0] == '-';
    t.erase(0, 1);
  }
  if (t == "inf" || t == ".inf" || t == "infinity") {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (t == "nan" || t == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (t.empty() || t[0] == '+' || t[0] == '-') return std::nullopt;
  double v = 0.0;
  const char* end = t.data() + t.size();
  const auto res = std::from_chars(t.data(), end, v, std::chars_format::general);
  if (res.ptr != end) return std::nullopt;
  if (res.ec == std::errc::result_out_of_range) out_of_range = true;
  if (res.ec != std::errc()) return std::nullopt;
  return negative ? -v : v;
}

/// An EventHandler that only lets the parser run (counting documents).
struct IgnoreEvents : YAML::EventHandler {
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

class Loader {
 public:
  explicit Loader(std::string source) : src_(std::move(source)) {}

  DockingProblem load(const std::string& text) {
    YAML::Node root;
    std::size_t documents = 0;
    try {
      // Not YAML::LoadAll: yaml-cpp 0.7 loops forever there on some invalid input, e.g. ",z" (a
      // null document returned again and again; fixed upstream after 0.7, jbeder/yaml-cpp#1319;
      // tests/fuzz/regressions/timeout-yaml-loadall-comma.yaml). Load reads the first document;
      // the parser then looks for a second one, at most once.
      root = YAML::Load(text);
      std::istringstream in(text);
      YAML::Parser parser(in);
      IgnoreEvents ignore;
      while (documents < 2 && parser.HandleNextDocument(ignore)) ++documents;
    } catch (const YAML::ParserException& e) {
      fail(src_, "yaml", where(e.mark) + ": " + e.msg);
    } catch (const YAML::Exception& e) {
      fail(src_, "yaml", e.what());
    }
    if (documents == 0 || root.IsNull()) fail(src_, "yaml", "the document is empty, expected a mapping");
    if (documents > 1) fail(src_, "yaml", "expected one YAML document, got more");
    if (!root.IsMap()) fail(src_, "yaml", "the top level must be a mapping, got " + kindName(root));

    DockingProblem p;
    p.source = src_;
    try {
      readRoot(root, p);
    } catch (const YAML::Exception& e) {  // not expected: every access is checked first
      fail(src_, "yaml", e.what());
    }
    try {
      for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
        Polygon& poly = p.obstacles[i].polygon;
        if (p.obstacles[i].kind != Obstacle::Kind::Polygon) continue;
        validatePolygon(Rules{src_}, poly, indexed("obstacles", i) + ".polygon", false);
        if (doubleSignedArea(poly.vertices) < 0.0) std::reverse(poly.vertices.begin(), poly.vertices.end());
      }
      validate(p);
    } catch (const ProblemError& e) {
      const auto it = marks_.find(e.field());
      if (it == marks_.end()) throw;
      fail(e.file(), e.field(), e.reason() + " (" + where(it->second) + ")");
    }
    return p;
  }

 private:
  std::string src_;
  std::unordered_map<std::string, YAML::Mark> marks_;  ///< field path -> position in the file

  static std::string where(const YAML::Mark& m) {
    if (m.is_null()) return "unknown position";
    return "line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1);
  }
  [[noreturn]] void failAt(const std::string& field, const std::string& reason, const YAML::Node& node) const {
    fail(src_, field, reason + " (" + where(node.Mark()) + ")");
  }

  /// Checks that `node` is a mapping with string keys from `allowed`, each at most once.
  void expectMap(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> allowed) {
    marks_.emplace(path, node.Mark());
    if (!node.IsMap()) failAt(path, "expected a mapping, got " + kindName(node), node);
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) failAt(path, "keys must be plain names, got " + kindName(it->first), it->first);
      const std::string key = it->first.Scalar();
      const std::string field = joined(path, key);
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        failAt(field, "unknown key", it->first);
      }
      if (!seen.insert(key).second) failAt(field, "duplicate key", it->first);
    }
  }

  /// The value of `key` in a checked mapping; nullopt when absent or null (an error if required).
  std::optional<YAML::Node> child(const YAML::Node& map, const std::string& path, const char* key, bool required) {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) {
      if (required) fail(src_, joined(path, key), "missing required field");
      return std::nullopt;
    }
    marks_.emplace(joined(path, key), n.Mark());
    return n;
  }

  double number(const YAML::Node& n, const std::string& path) {
    marks_.emplace(path, n.Mark());
    if (!n.IsScalar()) failAt(path, "expected a number, got " + kindName(n), n);
    if (n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str") {
      failAt(path, "expected a number, got the string \"" + n.Scalar() + "\"", n);
    }
    bool out_of_range = false;
    const std::optional<double> v = parseDouble(n.Scalar(), out_of_range);
    if (out_of_range) failAt(path, "must be finite, got " + kindName(n) + " (outside the range of double)", n);
    if (!v) failAt(path, "expected a number, got " + kindName(n), n);
    return *v;
  }
  double angle(const YAML::Node& n, const std::string& path) { return degToRad(number(n, path)); }

  std::string string(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar()) failAt(path, "expected a string, got " + kindName(n), n);
    return n.Scalar();
  }

  std::uint64_t unsignedInteger(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar() || n.Tag() == "!") failAt(path, "expected a non-negative integer, got " + kindName(n), n);
    std::string t = n.Scalar();
    if (!t.empty() && t[0] == '+') t.erase(0, 1);
    std::uint64_t v = 0;
    const char* end = t.data() + t.size();
    const auto res = std::from_chars(t.data(), end, v);
    if (t.empty() || res.ptr != end || res.ec != std::errc()) {
      failAt(path, "must be a non-negative integer (at most 2^64 - 1), got " + kindName(n), n);
    }
    return v;
  }

  template <class Enum>
  Enum choice(const YAML::Node& n, const std::string& path,
              std::initializer_list<std::pair<const char*, Enum>> options) {
    const std::string s = string(n, path);
    std::string names;
    for (const auto& [name, value] : options) {
      if (s == name) return value;
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    failAt(path, "must be one of " + names + ", got '" + s + "'", n);
  }

  YAML::Node sequence(const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence()) failAt(path, "expected a list, got " + kindName(n), n);
    return n;
  }

  /// A list of exactly two numbers.
  std::pair<double, double> pair(const YAML::Node& n, const std::string& path, const char* what) {
    sequence(n, path);
    if (n.size() != 2) {
      failAt(path, std::string("expected a list of 2 numbers ") + what + ", got " + std::to_string(n.size()) +
                       " values", n);
    }
    return {number(n[0], indexed(path, 0)), number(n[1], indexed(path, 1))};
  }
  Vec2 point(const YAML::Node& n, const std::string& path) {
    const auto [x, y] = pair(n, path, "[X, Y]");
    return {x, y};
  }

  void readRoot(const YAML::Node& root, DockingProblem& p) {
    expectMap(root, "", {"name", "structure", "initial", "target", "control", "obstacles", "planning"});
    p.name = string(*child(root, "", "name", true), "name");
    readStructure(*child(root, "", "structure", true), p);
    readInitial(*child(root, "", "initial", true), p.initial);
    readTarget(*child(root, "", "target", true), p.target);
    readControl(*child(root, "", "control", true), p.control, std::max<std::size_t>(p.chain.links.size(), 1) - 1);
    if (const auto obs = child(root, "", "obstacles", false)) readObstacles(*obs, p.obstacles);
    if (const auto plan = child(root, "", "planning", false)) readPlanning(*plan, p.planning);
  }

  void readStructure(const YAML::Node& node, DockingProblem& p) {
    const std::string path = "structure";
    expectMap(node, path, {"links", "joints"});
    const std::string lpath = path + ".links";
    const YAML::Node links = sequence(*child(node, path, "links", true), lpath);
    for (std::size_t i = 0; i < links.size(); ++i) {
      const std::string ipath = indexed(lpath, i);
      const YAML::Node ln = links[i];
      expectMap(ln, ipath, {"length", "mass", "inertia", "com_from_a", "radius"});
      Link link;
      link.length = number(*child(ln, ipath, "length", true), ipath + ".length");
      link.mass = number(*child(ln, ipath, "mass", true), ipath + ".mass");
      link.inertia = number(*child(ln, ipath, "inertia", true), ipath + ".inertia");
      link.com_from_a = number(*child(ln, ipath, "com_from_a", true), ipath + ".com_from_a");
      if (const auto r = child(ln, ipath, "radius", false)) link.radius = number(*r, ipath + ".radius");
      p.chain.links.push_back(link);
    }

    const std::string jpath = path + ".joints";
    const YAML::Node jn = *child(node, path, "joints", true);
    expectMap(jn, jpath, {"limits_deg", "max_rate", "max_accel", "max_torque", "servo"});
    JointSpec& j = p.joints;
    const auto [lo, hi] = pair(*child(jn, jpath, "limits_deg", true), jpath + ".limits_deg", "[min, max]");
    j.limit_min = degToRad(lo);
    j.limit_max = degToRad(hi);
    j.max_rate = number(*child(jn, jpath, "max_rate", true), jpath + ".max_rate");
    j.max_accel = number(*child(jn, jpath, "max_accel", true), jpath + ".max_accel");
    if (const auto t = child(jn, jpath, "max_torque", false)) j.max_torque = number(*t, jpath + ".max_torque");
    if (const auto s = child(jn, jpath, "servo", false)) {
      const std::string spath = jpath + ".servo";
      expectMap(*s, spath, {"mode", "kp", "kd"});
      if (const auto m = child(*s, spath, "mode", false)) {
        j.servo.mode = choice<ServoSpec::Mode>(*m, spath + ".mode",
                                               {{"rate", ServoSpec::Mode::Rate}, {"position", ServoSpec::Mode::Position}});
      }
      if (const auto kp = child(*s, spath, "kp", false)) j.servo.kp = number(*kp, spath + ".kp");
      if (const auto kd = child(*s, spath, "kd", false)) j.servo.kd = number(*kd, spath + ".kd");
    }
  }

  void readInitial(const YAML::Node& node, InitialSpec& ini) {
    const std::string path = "initial";
    expectMap(node, path, {"joints_deg", "base_attitude_deg"});
    const std::string qpath = path + ".joints_deg";
    const YAML::Node q = sequence(*child(node, path, "joints_deg", true), qpath);
    ini.joints.resize(static_cast<Eigen::Index>(q.size()));
    for (std::size_t k = 0; k < q.size(); ++k) {
      ini.joints(static_cast<Eigen::Index>(k)) = angle(q[k], indexed(qpath, k));
    }
    if (const auto b = child(node, path, "base_attitude_deg", false)) {
      ini.base_attitude = angle(*b, path + ".base_attitude_deg");
    }
  }

  void readTarget(const YAML::Node& node, TargetSpec& t) {
    const std::string path = "target";
    expectMap(node, path,
              {"position", "velocity", "docking_axis_deg", "axis_tolerance_deg", "capture_speed",
               "max_tangential_speed", "mass"});
    t.position = point(*child(node, path, "position", true), path + ".position");
    if (const auto v = child(node, path, "velocity", false)) t.velocity = point(*v, path + ".velocity");
    if (const auto a = child(node, path, "docking_axis_deg", false)) {
      t.docking_axis = angle(*a, path + ".docking_axis_deg");
    }
    if (const auto a = child(node, path, "axis_tolerance_deg", false)) {
      t.axis_tolerance = angle(*a, path + ".axis_tolerance_deg");
    }
    if (const auto c = child(node, path, "capture_speed", false)) {
      const auto [lo, hi] = pair(*c, path + ".capture_speed", "[min, max]");
      t.capture_speed_min = lo;
      t.capture_speed_max = hi;
    }
    if (const auto v = child(node, path, "max_tangential_speed", false)) {
      t.max_tangential_speed = number(*v, path + ".max_tangential_speed");
    }
    if (const auto m = child(node, path, "mass", false)) t.mass = number(*m, path + ".mass");
  }

  void readControl(const YAML::Node& node, ControlSpec& c, std::size_t n_joints) {
    const std::string path = "control";
    expectMap(node, path,
              {"sampling_time", "speed", "capture_tolerance", "time_limit", "noise", "encoder_bias_deg", "sampling_jitter"});
    c.sampling_time = number(*child(node, path, "sampling_time", true), path + ".sampling_time");
    c.speed = number(*child(node, path, "speed", true), path + ".speed");
    c.capture_tolerance = number(*child(node, path, "capture_tolerance", true), path + ".capture_tolerance");
    if (const auto t = child(node, path, "time_limit", false)) c.time_limit = number(*t, path + ".time_limit");
    if (const auto n = child(node, path, "noise", false)) {
      const std::string npath = path + ".noise";
      expectMap(*n, npath, {"std", "seed"});
      if (const auto s = child(*n, npath, "std", false)) c.noise.std = number(*s, npath + ".std");
      if (const auto s = child(*n, npath, "seed", false)) c.noise.seed = unsignedInteger(*s, npath + ".seed");
    }
    if (const auto b = child(node, path, "encoder_bias_deg", false)) {
      const std::string bpath = path + ".encoder_bias_deg";
      if (b->IsScalar()) {  // one bias for every joint; its messages point at the scalar
        c.encoder_bias = VecX::Constant(static_cast<Eigen::Index>(n_joints), angle(*b, bpath));
        for (std::size_t k = 0; k < n_joints; ++k) marks_.emplace(indexed(bpath, k), b->Mark());
      } else {
        if (sequence(*b, bpath).size() == 0) failAt(bpath, "expected one value or a list of n - 1 values, got []", *b);
        c.encoder_bias.resize(static_cast<Eigen::Index>(b->size()));
        for (std::size_t k = 0; k < b->size(); ++k) {
          c.encoder_bias(static_cast<Eigen::Index>(k)) = angle((*b)[k], indexed(bpath, k));
        }
      }
    }
    if (const auto j = child(node, path, "sampling_jitter", false)) {
      const std::string jpath = path + ".sampling_jitter";
      expectMap(*j, jpath, {"half_width", "seed"});
      if (const auto w = child(*j, jpath, "half_width", false)) {
        c.sampling_jitter.half_width = number(*w, jpath + ".half_width");
      }
      if (const auto s = child(*j, jpath, "seed", false)) c.sampling_jitter.seed = unsignedInteger(*s, jpath + ".seed");
    }
  }

  void readObstacles(const YAML::Node& node, std::vector<Obstacle>& obstacles) {
    const std::string path = "obstacles";
    sequence(node, path);
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string ipath = indexed(path, i);
      const YAML::Node on = node[i];
      expectMap(on, ipath, {"circle", "polygon"});
      if (on.size() != 1) failAt(ipath, "must have exactly one of circle, polygon", on);
      Obstacle o;
      if (const auto c = child(on, ipath, "circle", false)) {
        const std::string cpath = ipath + ".circle";
        expectMap(*c, cpath, {"center", "radius"});
        o.kind = Obstacle::Kind::Circle;
        o.circle.center = point(*child(*c, cpath, "center", true), cpath + ".center");
        o.circle.radius = number(*child(*c, cpath, "radius", true), cpath + ".radius");
      } else if (const auto poly = child(on, ipath, "polygon", false)) {
        const std::string ppath = ipath + ".polygon";
        sequence(*poly, ppath);
        o.kind = Obstacle::Kind::Polygon;
        for (std::size_t k = 0; k < poly->size(); ++k) o.polygon.vertices.push_back(point((*poly)[k], indexed(ppath, k)));
      } else {
        failAt(ipath, "must have exactly one of circle, polygon (got null)", on);
      }
      obstacles.push_back(std::move(o));
    }
  }

  void readPlanning(const YAML::Node& node, PlanningSpec& p) {
    const std::string path = "planning";
    expectMap(node, path, {"objective", "time_limit", "clearance", "robust"});
    if (const auto o = child(node, path, "objective", false)) {
      p.objective = choice<PlanningSpec::Objective>(
          *o, path + ".objective", {{"time", PlanningSpec::Objective::Time}, {"impact", PlanningSpec::Objective::Impact}});
    }
    if (const auto t = child(node, path, "time_limit", false)) p.time_limit = number(*t, path + ".time_limit");
    if (const auto c = child(node, path, "clearance", false)) p.clearance = number(*c, path + ".clearance");
    if (const auto rb = child(node, path, "robust", false)) {
      const std::string rpath = path + ".robust";
      RobustSpec& r = p.robust.emplace();
      if (!rb->IsNull()) expectMap(*rb, rpath, {"docked", "confidence", "seed", "dispersions"});
      if (rb->IsNull()) return;
      if (const auto d = child(*rb, rpath, "docked", false)) r.docked = number(*d, rpath + ".docked");
      if (const auto c = child(*rb, rpath, "confidence", false)) r.confidence = number(*c, rpath + ".confidence");
      if (const auto sd = child(*rb, rpath, "seed", false)) r.seed = unsignedInteger(*sd, rpath + ".seed");
      if (const auto d = child(*rb, rpath, "dispersions", false)) {
        if (d->IsMap()) {
          r.dispersions_yaml = YAML::Dump(*d);
        } else if (d->IsScalar()) {
          r.dispersions_file = string(*d, rpath + ".dispersions");
        } else if (!d->IsNull()) {
          failAt(rpath + ".dispersions", "must be a mapping of dispersion fields or a dispersion file's name, got " + kindName(*d), *d);
        }
      }
    }
  }
};

}  // namespace

DockingProblem loadProblem(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail(path, "<file>", "cannot read: no such file");
  if (fs::is_directory(st)) fail(path, "<file>", "cannot read: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "<file>", std::string("cannot read: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "<file>", "cannot read: read error");
  return parseProblem(text.str(), path);
}

DockingProblem parseProblem(const std::string& yaml_text, const std::string& source) {
  return Loader(source).load(yaml_text);
}

void validate(const DockingProblem& problem) {
  const Rules r{problem.source.empty() ? std::string("<problem>") : problem.source};
  if (problem.name.empty()) fail(r.src, "name", "must not be empty");
  if (problem.name.find_first_of(",\"\r\n") != std::string::npos) {
    fail(r.src, "name", "must not contain commas, quotes or line breaks (it is a cell of the campaigns' CSV files)");
  }
  validateChain(r, problem.chain);
  const double L = problem.chain.totalLength();  // finite and > 0 once the chain is valid
  validateJoints(r, problem.joints, problem.chain);
  validateInitial(r, problem.initial, problem.joints, problem.chain.numLinks());
  validateTarget(r, problem.target, L);
  const int n = problem.chain.numLinks();
  validateControl(r, problem.control, L, n);
  validateObstacles(r, problem.obstacles, L);
  validatePlanning(r, problem.planning, L, problem.control);
}

double servoInertiaScale(const ChainModel& chain) {
  // trace(H) = sum_k (W_kk + I_k), W_kk = l_k^2 sum_i m_i A_ik^2 with A_ik = B_ik - b_k (docs/physics.md §7).
  // sum_i m_i B_ik = M b_k gives sum_i m_i A_ik^2 = m_k a_k^2 + sum_{i>k} m_i - M b_k^2.
  const double M = chain.totalMass();
  double tail = 0.0;  // sum_{i>k} m_i
  double J = 0.0;
  for (std::size_t k = chain.links.size(); k-- > 0;) {
    const Link& lk = chain.links[k];
    const double b = (lk.mass * lk.com_from_a + tail) / M;
    const double w = lk.mass * lk.com_from_a * lk.com_from_a + tail - M * b * b;
    J += lk.length * lk.length * std::max(w, 0.0) + lk.inertia;
    tail += lk.mass;
  }
  return J;
}

}  // namespace symdock
