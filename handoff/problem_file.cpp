#include "handoff/problem_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace symdock {

namespace {

/// Degrees whose conversion by the loader (deg * kDegToRad) is `rad` again: of rad / kDegToRad and
/// the doubles next to it that convert back exactly (every angle read from a file has one), the one
/// with the shortest text (the file's -170 rather than -170.00000000000003).
double degrees(double rad) {
  const double d = rad / kDegToRad;
  if (!std::isfinite(d)) return d;
  double best = d;
  std::size_t best_length = d * kDegToRad == rad ? fmt::format("{}", d).size() : std::string::npos;
  double x = d;
  for (int k = 0; k < 8; ++k) x = std::nextafter(x, -std::numeric_limits<double>::infinity());
  for (int k = 0; k <= 16; ++k, x = std::nextafter(x, std::numeric_limits<double>::infinity())) {
    if (x * kDegToRad != rad) continue;
    const std::size_t length = fmt::format("{}", x).size();
    if (length < best_length) best = x, best_length = length;
  }
  return best;
}

Json optional(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }
Json optionalDeg(const std::optional<double>& v) { return v ? Json(degrees(*v)) : Json(nullptr); }
Json point(const Vec2& p) { return Json::array({p.x(), p.y()}); }
Json degreesList(const VecX& v) {
  Json out = Json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(degrees(v(k)));
  return out;
}

/// A YAML node read by the loader as JSON: mappings, lists, null; a quoted scalar is a string, a
/// plain one a boolean (true, false), a number (the whole text) or else a string.
Json yamlJson(const YAML::Node& n) {
  if (n.IsMap()) {
    Json out = Json::object();
    for (const auto& kv : n) out[kv.first.Scalar()] = yamlJson(kv.second);
    return out;
  }
  if (n.IsSequence()) {
    Json out = Json::array();
    for (const auto& x : n) out.push_back(yamlJson(x));
    return out;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return s;
  if (s == "true" || s == "false") return s == "true";
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (!s.empty() && res.ec == std::errc() && res.ptr == s.data() + s.size()) return v;
  return s;
}

Json robustJson(const std::optional<RobustSpec>& robust) {
  if (!robust) return nullptr;
  Json dispersions = nullptr;
  if (!robust->dispersions_file.empty()) dispersions = robust->dispersions_file;
  if (!robust->dispersions_yaml.empty()) dispersions = yamlJson(YAML::Load(robust->dispersions_yaml));
  return {{"docked", robust->docked}, {"confidence", robust->confidence}, {"seed", robust->seed}, {"dispersions", dispersions}};
}

// ---- YAML text of the JSON form

/// A string that YAML reads as that string when written plain: a letter or _, then letters, digits
/// and _ . / -, and not a word YAML or the loader reads as something else.
bool plainText(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' || c == '-')) return false;
  }
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* word : {"true", "false", "yes", "no", "on", "off", "y", "n", "null", "inf", "infinity", "nan"}) {
    if (lower == word) return false;
  }
  return true;
}

std::string scalarYaml(const Json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    return fmt::format("{}", d);  // the shortest text that reads back as d
  }
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    if (plainText(s)) return s;
    return v.dump(-1, ' ', false, Json::error_handler_t::replace);  // a YAML double-quoted scalar
  }
  return v.dump();  // integers, booleans
}

/// Not written: the loader's absent field.
bool absent(const Json& v) { return v.is_null() || (v.is_array() && v.empty()); }

std::string flowYaml(const Json& v) {
  if (!v.is_object() && !v.is_array()) return scalarYaml(v);
  std::string s;
  for (const auto& [k, x] : v.items()) {
    if (v.is_object() && absent(x)) continue;
    if (!s.empty()) s += ", ";
    s += v.is_object() ? k + ": " + flowYaml(x) : flowYaml(x);
  }
  return v.is_object() ? "{" + s + "}" : "[" + s + "]";
}

/// An object of scalars and lists of them (written in flow style below the top level).
bool leaf(const Json& object) {
  for (const auto& [k, v] : object.items()) {
    if (v.is_object() || (v.is_array() && !v.empty() && (v.front().is_object()))) return false;
  }
  return true;
}

/// An object's fields in block style at `indent`: nested objects as blocks (below the top level, in
/// flow style when leaf()), lists of objects as block lists of flow items, other lists in flow
/// style. `dispersions`: the loader's YAML text of planning.robust.dispersions when it is inline
/// (written as it is, indented).
void blockYaml(std::string& out, const Json& object, int indent, const std::string& dispersions) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (const auto& [k, v] : object.items()) {
    if (absent(v)) continue;
    if (k == "dispersions" && v.is_object() && !dispersions.empty()) {
      out += pad + k + ":\n";
      std::istringstream lines(dispersions);
      for (std::string line; std::getline(lines, line);) out += pad + "  " + line + "\n";
    } else if (v.is_object() && (indent == 0 || !leaf(v))) {
      out += pad + k + ":\n";
      blockYaml(out, v, indent + 2, dispersions);
    } else if (v.is_array() && v.front().is_object()) {
      out += pad + k + ":\n";
      for (const Json& x : v) out += pad + "  - " + flowYaml(x) + "\n";
    } else {
      out += pad + k + ": " + flowYaml(v) + "\n";
    }
  }
}

}  // namespace

Json problemJson(const DockingProblem& p) {
  Json links = Json::array();
  for (const Link& k : p.chain.links) {
    links.push_back({{"length", k.length}, {"mass", k.mass}, {"inertia", k.inertia}, {"com_from_a", k.com_from_a}, {"radius", k.radius}});
  }
  const JointSpec& j = p.joints;
  const Json joints = {{"limits_deg", {degrees(j.limit_min), degrees(j.limit_max)}},
                       {"max_rate", j.max_rate},
                       {"max_accel", j.max_accel},
                       {"max_torque", optional(j.max_torque)},
                       {"servo", {{"mode", toString(j.servo.mode)}, {"kp", optional(j.servo.kp)}, {"kd", optional(j.servo.kd)}}}};
  const TargetSpec& t = p.target;
  const ControlSpec& c = p.control;
  Json obstacles = Json::array();
  for (const Obstacle& o : p.obstacles) {
    if (o.kind == Obstacle::Kind::Circle) {
      obstacles.push_back({{"circle", {{"center", point(o.circle.center)}, {"radius", o.circle.radius}}}});
    } else {
      Json vertices = Json::array();
      for (const Vec2& v : o.polygon.vertices) vertices.push_back(point(v));
      obstacles.push_back({{"polygon", vertices}});
    }
  }
  Json out;
  out["name"] = p.name;
  out["structure"] = {{"links", links}, {"joints", joints}};
  out["initial"] = {{"joints_deg", degreesList(p.initial.joints)}, {"base_attitude_deg", degrees(p.initial.base_attitude)}};
  out["target"] = {{"position", point(t.position)},
                   {"velocity", point(t.velocity)},
                   {"docking_axis_deg", optionalDeg(t.docking_axis)},
                   {"axis_tolerance_deg", degrees(t.axis_tolerance)},
                   {"capture_speed", {t.capture_speed_min, t.capture_speed_max}},
                   {"max_tangential_speed", t.max_tangential_speed},
                   {"mass", t.mass}};
  out["control"] = {{"sampling_time", c.sampling_time},
                    {"speed", c.speed},
                    {"capture_tolerance", c.capture_tolerance},
                    {"time_limit", c.time_limit},
                    {"noise", {{"std", c.noise.std}, {"seed", c.noise.seed}}},
                    {"encoder_bias_deg", degreesList(c.encoder_bias)},
                    {"sampling_jitter", {{"half_width", c.sampling_jitter.half_width}, {"seed", c.sampling_jitter.seed}}}};
  out["obstacles"] = obstacles;
  out["planning"] = {{"objective", toString(p.planning.objective)},
                     {"time_limit", p.planning.time_limit},
                     {"clearance", p.planning.clearance},
                     {"robust", robustJson(p.planning.robust)}};
  return out;
}

std::string problemYaml(const DockingProblem& p) {
  std::string out;
  blockYaml(out, problemJson(p), 0, p.planning.robust ? p.planning.robust->dispersions_yaml : std::string());
  return out;
}

}  // namespace symdock
