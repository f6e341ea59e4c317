#include "campaign/dispersions.hpp"

#include "campaign/table.hpp"
#include "dynamics/problem_setup.hpp"
#include "kinematics/types.hpp"
#include "problems/errors.hpp"

#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>

namespace symdock {

namespace {

constexpr double kMaxRelative = 0.5;

}  // namespace

double Scatter::draw(boost::random::mt19937_64& engine) const {
  switch (kind) {
    case Kind::None:
      return 0.0;
    case Kind::Uniform:
      // boost's uniform_real_distribution requires min < max (it loops forever on an empty range).
      if (!(half_width > 0.0)) return 0.0;
      return boost::random::uniform_real_distribution<double>(-half_width, half_width)(engine);
    case Kind::Gaussian: {
      boost::random::normal_distribution<double> n(0.0, 1.0);
      for (;;) {
        const double x = n(engine);
        if (std::abs(x) <= truncate) return sigma * x;
      }
    }
  }
  return 0.0;
}

double Scatter::bound() const {
  switch (kind) {
    case Kind::None: return 0.0;
    case Kind::Gaussian: return sigma * truncate;
    case Kind::Uniform: return half_width;
  }
  return 0.0;
}

nlohmann::ordered_json Scatter::json() const {
  switch (kind) {
    case Kind::None: return {{"distribution", "none"}};
    case Kind::Gaussian: return {{"distribution", "gaussian"}, {"sigma", sigma}, {"truncate", truncate}};
    case Kind::Uniform: return {{"distribution", "uniform"}, {"half_width", half_width}};
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// The dispersion file

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& field, const std::string& reason, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  throw ProblemError(file, field, m.line >= 0 ? fmt::format("{} (line {}, column {})", reason, m.line + 1, m.column + 1) : reason);
}

double number(const std::string& file, const std::string& field, const YAML::Node& n) {
  double v = 0.0;
  try {
    if (!n.IsScalar()) fail(file, field, "must be a number", n);
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(file, field, fmt::format("must be a number, got '{}'", n.Scalar()), n);
  }
  if (!std::isfinite(v)) fail(file, field, "must be finite", n);
  return v;
}

Scatter readScatter(const std::string& file, const std::string& field, const YAML::Node& n, bool relative) {
  if (!n.IsMap()) fail(file, field, "must be a map {distribution: gaussian|uniform|none, ...}", n);
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (k != "distribution" && k != "sigma" && k != "truncate" && k != "half_width") {
      fail(file, field + "." + k, "unknown key (expected distribution, sigma, truncate, half_width)", kv.first);
    }
  }
  if (!n["distribution"]) fail(file, field + ".distribution", "required (gaussian, uniform or none)", n);
  const std::string d = n["distribution"].as<std::string>();
  Scatter s;
  if (d == "none") {
    if (n["sigma"] || n["half_width"] || n["truncate"]) fail(file, field, "distribution none takes no parameters", n);
    return s;
  }
  if (d == "gaussian") {
    if (n["half_width"]) fail(file, field + ".half_width", "is for distribution uniform", n["half_width"]);
    if (!n["sigma"]) fail(file, field + ".sigma", "required for distribution gaussian", n);
    s.kind = Scatter::Kind::Gaussian;
    s.sigma = number(file, field + ".sigma", n["sigma"]);
    if (s.sigma < 0.0) fail(file, field + ".sigma", fmt::format("must be >= 0, got {:g}", s.sigma), n["sigma"]);
    if (n["truncate"]) {
      s.truncate = number(file, field + ".truncate", n["truncate"]);
      if (!(s.truncate >= 0.5 && s.truncate <= 10.0)) {
        fail(file, field + ".truncate", fmt::format("must be in [0.5, 10] (sigmas), got {:g}", s.truncate), n["truncate"]);
      }
    }
    if (relative && s.sigma * s.truncate > kMaxRelative) {
      fail(file, field, fmt::format("sigma x truncate must be <= {:g} (a relative scatter keeps factors positive), got {:g}",
                                    kMaxRelative, s.sigma * s.truncate), n);
    }
    return s;
  }
  if (d == "uniform") {
    if (n["sigma"] || n["truncate"]) fail(file, field, "sigma and truncate are for distribution gaussian", n);
    if (!n["half_width"]) fail(file, field + ".half_width", "required for distribution uniform", n);
    s.kind = Scatter::Kind::Uniform;
    s.half_width = number(file, field + ".half_width", n["half_width"]);
    if (s.half_width < 0.0) fail(file, field + ".half_width", fmt::format("must be >= 0, got {:g}", s.half_width), n["half_width"]);
    if (relative && s.half_width > kMaxRelative) {
      fail(file, field + ".half_width", fmt::format("must be <= {:g} for a relative scatter, got {:g}", kMaxRelative, s.half_width),
           n["half_width"]);
    }
    return s;
  }
  fail(file, field + ".distribution", fmt::format("must be gaussian, uniform or none, got '{}'", d), n["distribution"]);
}

}  // namespace

namespace {

Dispersions readDispersions(const std::string& file, const YAML::Node& root);

}  // namespace

Dispersions loadDispersions(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ProblemError(file, "<file>", "cannot read the dispersion file");
  } catch (const YAML::Exception& e) {
    throw ProblemError(file, "(yaml)", e.what());
  }
  return readDispersions(file, root);
}

Dispersions parseDispersions(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ProblemError(source, "(yaml)", e.what());
  }
  return readDispersions(source, root);
}

namespace {

Dispersions readDispersions(const std::string& file, const YAML::Node& root) {
  Dispersions d;
  if (root.IsNull()) return d;  // an empty file: every default
  if (!root.IsMap()) fail(file, "(root)", "must be a map of dispersion fields", root);
  const std::map<std::string, std::pair<Scatter*, bool>> scatters = {
      {"mass", {&d.mass, true}},
      {"inertia", {&d.inertia, true}},
      {"com", {&d.com, false}},
      {"initial_joints_deg", {&d.initial_joints_deg, false}},
      {"target_velocity", {&d.target_velocity, false}},
      {"sampling_time", {&d.sampling_time, true}},
      {"servo_gain", {&d.servo_gain, true}},
      {"torque_limit", {&d.torque_limit, true}},
      {"encoder_bias_deg", {&d.encoder_bias_deg, false}},
      {"sampling_jitter", {&d.sampling_jitter, true}}};
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (const auto it = scatters.find(k); it != scatters.end()) {
      *it->second.first = readScatter(file, k, kv.second, it->second.second);
    } else if (k == "sensor_noise") {
      d.sensor_noise = number(file, k, kv.second);
      if (!(d.sensor_noise >= 0.0 && d.sensor_noise <= 1.0)) {
        fail(file, k, fmt::format("must be in [0, 1] m, got {:g}", d.sensor_noise), kv.second);
      }
    } else if (k == "drive") {
      const auto drv = parseDrive(kv.second.as<std::string>());
      if (!drv) fail(file, k, fmt::format("must be kinematic or torque, got '{}'", kv.second.as<std::string>()), kv.second);
      d.drive = *drv;
    } else {
      fail(file, k,
           "unknown key (expected mass, inertia, com, initial_joints_deg, target_velocity, sampling_time, servo_gain, "
           "torque_limit, sensor_noise, drive, encoder_bias_deg, sampling_jitter)",
           kv.first);
    }
  }
  // Bounds that depend on the quantity rather than the distribution.
  if (d.com.bound() > 0.5) fail(file, "com", "scatter bound must be <= 0.5 (of the link length)", root["com"]);
  if (d.initial_joints_deg.bound() > 90.0) fail(file, "initial_joints_deg", "scatter bound must be <= 90 deg", root["initial_joints_deg"]);
  if (d.target_velocity.bound() > 1.0) fail(file, "target_velocity", "scatter bound must be <= 1 m/s", root["target_velocity"]);
  if (d.encoder_bias_deg.bound() > plausible::kEncoderBiasDeg.max) {
    fail(file, "encoder_bias_deg",
         fmt::format("scatter bound must be <= {:g} deg (control.encoder_bias_deg)", plausible::kEncoderBiasDeg.max),
         root["encoder_bias_deg"]);
  }
  if (d.sampling_jitter.kind == Scatter::Kind::Gaussian) {
    fail(file, "sampling_jitter.distribution", "must be uniform or none (the per-sample jitter x_k ~ U(-H, H))",
         root["sampling_jitter"]["distribution"]);
  }
  return d;
}

}  // namespace

nlohmann::ordered_json dispersionsJson(const Dispersions& d) {
  return {{"mass", d.mass.json()},
          {"inertia", d.inertia.json()},
          {"com", d.com.json()},
          {"initial_joints_deg", d.initial_joints_deg.json()},
          {"target_velocity", d.target_velocity.json()},
          {"sampling_time", d.sampling_time.json()},
          {"servo_gain", d.servo_gain.json()},
          {"torque_limit", d.torque_limit.json()},
          {"sensor_noise", d.sensor_noise},
          {"drive", toString(d.drive)},
          {"encoder_bias_deg", d.encoder_bias_deg.json()},
          {"sampling_jitter", d.sampling_jitter.json()}};
}

// ---------------------------------------------------------------------------------------------
// The draws of one run

Draw drawRun(const DockingProblem& nominal, const Dispersions& disp, std::uint64_t seed, std::uint64_t r) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), static_cast<std::uint32_t>(r),
                    static_cast<std::uint32_t>(r >> 32)};
  boost::random::mt19937_64 eng(seq);
  Draw d{nominal, {}, {}, {}};
  // Every scatter draw, in draw order, also goes to d.x (the robust planner's sensitivity features).
  const auto take = [&](const Scatter& s) {
    const double v = s.draw(eng);
    d.x.push_back(v);
    return v;
  };
  DockingProblem& p = d.problem;
  for (Link& L : p.chain.links) {
    L.mass *= 1.0 + take(disp.mass);
    L.inertia *= 1.0 + take(disp.inertia);
    L.com_from_a = std::clamp(L.com_from_a + take(disp.com), 0.0, 1.0);
  }
  for (Eigen::Index j = 0; j < p.initial.joints.size(); ++j) {
    p.initial.joints(j) = std::clamp(p.initial.joints(j) + take(disp.initial_joints_deg) / kRadToDeg, p.joints.limit_min,
                                     p.joints.limit_max);
  }
  p.target.velocity.x() += take(disp.target_velocity);
  p.target.velocity.y() += take(disp.target_velocity);
  p.control.sampling_time *= 1.0 + take(disp.sampling_time);
  const double servo = 1.0 + take(disp.servo_gain);
  const double torque = 1.0 + take(disp.torque_limit);
  p.control.noise.std = disp.sensor_noise;
  p.control.noise.seed = eng();
  // The draws that come last (dispersions.hpp): encoder bias per joint (added to the problem's), the jitter seed.
  const Eigen::Index joints = p.initial.joints.size();
  if (p.control.encoder_bias.size() == 0) p.control.encoder_bias = VecX::Zero(joints);
  const bool biased = disp.encoder_bias_deg.kind != Scatter::Kind::None || nominal.control.encoder_bias.size() > 0;
  for (Eigen::Index j = 0; j < joints; ++j) p.control.encoder_bias(j) += take(disp.encoder_bias_deg) / kRadToDeg;
  p.control.sampling_jitter.half_width = disp.sampling_jitter.half_width;  // 0 for none
  p.control.sampling_jitter.seed = eng();
  if (p.joints.max_torque) *p.joints.max_torque *= torque;
  d.simulator = simulatorOptions(p, disp.drive);
  if (d.simulator.servo.kp) {
    *d.simulator.servo.kp *= servo;
    if (d.simulator.servo.kd) *d.simulator.servo.kd *= servo;
  } else {
    d.simulator.servo.time_constant /= servo;  // the default gains' bandwidth
  }
  DrawnParameters& out = d.drawn;
  for (const Link& L : p.chain.links) {
    out.mass.push_back(L.mass);
    out.inertia.push_back(L.inertia);
    out.com.push_back(L.com_from_a);
  }
  for (Eigen::Index j = 0; j < p.initial.joints.size(); ++j) out.theta0_deg.push_back(p.initial.joints(j) * kRadToDeg);
  out.target_vx = p.target.velocity.x();
  out.target_vy = p.target.velocity.y();
  out.sampling_time = p.control.sampling_time;
  out.servo_gain_factor = servo;
  out.max_torque = p.joints.max_torque;
  out.noise_seed = p.control.noise.seed;
  for (Eigen::Index j = 0; j < joints; ++j) out.encoder_bias_deg.push_back(p.control.encoder_bias(j) * kRadToDeg);
  out.jitter_seed = p.control.sampling_jitter.seed;
  if (!biased) p.control.encoder_bias.resize(0);  // no bias at all: the unbiased flight, bit for bit
  return d;
}

}  // namespace symdock
