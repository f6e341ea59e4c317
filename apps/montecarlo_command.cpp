// `symdock montecarlo PROBLEM --runs R [--dispersions FILE] [--seed S] [--jobs J] [--out DIR] [--json]`:
// plans once on the nominal problem (sampling seed 1), then flies the plan's tracker (validatePlan)
// and the symmetric resolved-rate controller (Eq. 43) on R dispersed TRUE chains (issue 11).
//
// Dispersions (YAML, every field optional, the defaults below; unknown keys and bad values are
// errors naming the file and the field, exit 3). A scatter is {distribution: gaussian, sigma: S,
// truncate: K} (N(0, S^2) truncated to |x| <= K S by rejection), {distribution: uniform,
// half_width: H} (U(-H, H)) or {distribution: none}:
//   mass             gaussian 0.02, 3    relative, per link: m_i (1 + x)
//   inertia          gaussian 0.03, 3    relative, per link: I_i (1 + x)
//   com              uniform 0.01        absolute, per link: com_from_a + x, clamped to [0, 1]
//   initial_joints_deg gaussian 0.5, 3   per joint [deg], clamped to the joint limits
//   target_velocity  gaussian 0.0005, 3  per axis [m/s], added to target.velocity
//   sampling_time    uniform 0.02        relative, per RUN: control.sampling_time (1 + x), the nominal dT that
//                                        the controllers know and hold for (a clock-rate error)
//   servo_gain       gaussian 0.1, 3     relative: kp, kd (1 + x), or the default gains' bandwidth (torque drive)
//   torque_limit     gaussian 0.05, 3    relative: max_torque (1 + x) (torque drive, when the problem has one)
//   sensor_noise     0.0005              std of the sensed end A and target [m] (control.noise.std), a
//                                        fresh noise seed per run
//   drive            kinematic           or torque
//   encoder_bias_deg gaussian 0.1, 3     per joint [deg]: a constant encoder offset b_j, added to the
//                                        problem's control.encoder_bias_deg; the controllers read theta + b
//                                        (SPEC §6, controllers.hpp step 1), the truth stays theta; bound <= 10 deg
//   sampling_jitter  uniform 0.05        relative, per SAMPLE: the hold of sample k is dT (1 + x_k), x_k ~
//                                        U(-H, H) drawn from a fresh jitter seed per run (replaces the
//                                        problem's control.sampling_jitter; uniform or none)
// Relative scatters must keep factors positive: K S <= 0.5 and H <= 0.5.
//
// Reproducibility: run r's draws come from boost::random::mt19937_64 seeded by std::seed_seq{seed
// (two 32-bit halves), r (two halves)}, in a fixed order (per link: mass, inertia, com; per joint;
// target vx, vy; dT; servo; torque; noise seed; per joint encoder bias; jitter seed: the last two were
// appended, so the earlier draws keep their values for given (seed, r)), with Boost.Random's
// distributions, whose algorithms are Boost's (std::normal_distribution differs between standard
// libraries). So row r depends only on (seed, r) and the Boost version: any split of the runs
// (threads, MPI ranks) gives identical rows.
#include "campaign_common.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"
#include "handoff/svg.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "planner/plan.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace symdock::cli {

namespace {

constexpr int kMaxRuns = 10000000;
constexpr int kMaxJobs = 256;
constexpr double kMaxRelative = 0.5;

struct Scatter {
  enum class Kind { None, Gaussian, Uniform } kind = Kind::None;
  double sigma = 0.0, truncate = 3.0, half_width = 0.0;

  static Scatter gaussian(double s, double k = 3.0) { return {Kind::Gaussian, s, k, 0.0}; }
  static Scatter uniform(double h) { return {Kind::Uniform, 0.0, 3.0, h}; }
  /// Draws one value (the engine advances the same way for every value of the parameters).
  template <class Engine>
  double draw(Engine& eng) const {
    switch (kind) {
      case Kind::None:
        return 0.0;
      case Kind::Uniform:
        return boost::random::uniform_real_distribution<double>(-half_width, half_width)(eng);
      case Kind::Gaussian: {
        boost::random::normal_distribution<double> n(0.0, 1.0);
        for (;;) {
          const double x = n(eng);
          if (std::abs(x) <= truncate) return sigma * x;
        }
      }
    }
    return 0.0;
  }
  std::string describe() const {
    switch (kind) {
      case Kind::None: return "none";
      case Kind::Gaussian: return fmt::format("gaussian sigma {:g} truncated at {:g} sigma", sigma, truncate);
      case Kind::Uniform: return fmt::format("uniform +-{:g}", half_width);
    }
    return "";
  }
  Json json() const {
    switch (kind) {
      case Kind::None: return {{"distribution", "none"}};
      case Kind::Gaussian: return {{"distribution", "gaussian"}, {"sigma", sigma}, {"truncate", truncate}};
      case Kind::Uniform: return {{"distribution", "uniform"}, {"half_width", half_width}};
    }
    return nullptr;
  }
};

struct Dispersions {
  Scatter mass = Scatter::gaussian(0.02);
  Scatter inertia = Scatter::gaussian(0.03);
  Scatter com = Scatter::uniform(0.01);
  Scatter initial_joints_deg = Scatter::gaussian(0.5);
  Scatter target_velocity = Scatter::gaussian(0.0005);
  Scatter sampling_time = Scatter::uniform(0.02);
  Scatter servo_gain = Scatter::gaussian(0.1);
  Scatter torque_limit = Scatter::gaussian(0.05);
  double sensor_noise = 0.0005;
  Drive drive = Drive::Kinematic;
  Scatter encoder_bias_deg = Scatter::gaussian(0.1);
  Scatter sampling_jitter = Scatter::uniform(0.05);
};

// ---------------------------------------------------------------------------------------------
// The dispersion file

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

Dispersions loadDispersions(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ProblemError(file, file, "cannot read the dispersion file");
  } catch (const YAML::Exception& e) {
    throw ProblemError(file, "(yaml)", e.what());
  }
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
  auto bound = [&](const Scatter& s) { return s.kind == Scatter::Kind::Gaussian ? s.sigma * s.truncate : s.half_width; };
  if (bound(d.com) > 0.5) fail(file, "com", "scatter bound must be <= 0.5 (of the link length)", root["com"]);
  if (bound(d.initial_joints_deg) > 90.0) fail(file, "initial_joints_deg", "scatter bound must be <= 90 deg", root["initial_joints_deg"]);
  if (bound(d.target_velocity) > 1.0) fail(file, "target_velocity", "scatter bound must be <= 1 m/s", root["target_velocity"]);
  if (bound(d.encoder_bias_deg) > plausible::kEncoderBiasDeg.max) {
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

Json dispersionsJson(const Dispersions& d) {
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
// One run

struct Draw {
  DockingProblem problem;
  SimulatorOptions simulator;
  std::vector<std::string> cells;  ///< the drawn parameters, as CSV cells
};

Draw drawRun(const DockingProblem& nominal, const Dispersions& disp, std::uint64_t seed, std::uint64_t r) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), static_cast<std::uint32_t>(r),
                    static_cast<std::uint32_t>(r >> 32)};
  boost::random::mt19937_64 eng(seq);
  Draw d{nominal, {}, {}};
  DockingProblem& p = d.problem;
  for (Link& L : p.chain.links) {
    L.mass *= 1.0 + disp.mass.draw(eng);
    L.inertia *= 1.0 + disp.inertia.draw(eng);
    L.com_from_a = std::clamp(L.com_from_a + disp.com.draw(eng), 0.0, 1.0);
  }
  for (Eigen::Index j = 0; j < p.initial.joints.size(); ++j) {
    p.initial.joints(j) = std::clamp(p.initial.joints(j) + disp.initial_joints_deg.draw(eng) / kRadToDeg, p.joints.limit_min,
                                     p.joints.limit_max);
  }
  p.target.velocity.x() += disp.target_velocity.draw(eng);
  p.target.velocity.y() += disp.target_velocity.draw(eng);
  p.control.sampling_time *= 1.0 + disp.sampling_time.draw(eng);
  const double servo = 1.0 + disp.servo_gain.draw(eng);
  const double torque = 1.0 + disp.torque_limit.draw(eng);
  p.control.noise.std = disp.sensor_noise;
  p.control.noise.seed = eng();
  // Appended draws (file comment): encoder bias per joint (added to the problem's), the jitter seed.
  const Eigen::Index joints = p.initial.joints.size();
  if (p.control.encoder_bias.size() == 0) p.control.encoder_bias = VecX::Zero(joints);
  const bool biased = disp.encoder_bias_deg.kind != Scatter::Kind::None || nominal.control.encoder_bias.size() > 0;
  for (Eigen::Index j = 0; j < joints; ++j) p.control.encoder_bias(j) += disp.encoder_bias_deg.draw(eng) / kRadToDeg;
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
  for (const Link& L : p.chain.links) {
    d.cells.insert(d.cells.end(), {cell(L.mass), cell(L.inertia), cell(L.com_from_a)});
  }
  for (Eigen::Index j = 0; j < p.initial.joints.size(); ++j) d.cells.push_back(cell(p.initial.joints(j) * kRadToDeg));
  d.cells.insert(d.cells.end(), {cell(p.target.velocity.x()), cell(p.target.velocity.y()), cell(p.control.sampling_time),
                                 cell(servo), p.joints.max_torque ? cell(*p.joints.max_torque) : "",
                                 std::to_string(p.control.noise.seed)});
  for (Eigen::Index j = 0; j < joints; ++j) d.cells.push_back(cell(p.control.encoder_bias(j) * kRadToDeg));
  d.cells.push_back(std::to_string(p.control.sampling_jitter.seed));
  if (!biased) p.control.encoder_bias.resize(0);  // no bias at all: the unbiased flight, bit for bit
  return d;
}

bool inWindow(const DockingProblem& p, double v_n) {
  return v_n >= p.target.capture_speed_min && v_n <= p.target.capture_speed_max;
}

const std::vector<std::string>& methodNames() {
  static const std::vector<std::string> m = {"tracker", "resolved_rate"};
  return m;
}
const std::vector<std::string>& resultColumns() {
  static const std::vector<std::string> c = {"status", "captured", "docked", "time [s]", "final_error [m]", "v_n [m/s]",
                                             "v_t [m/s]", "impulse [N s]", "min_clearance [m]", "frame_rotation [deg]"};
  return c;
}

std::string header(const DockingProblem& p) {
  std::string h = "run";
  for (int i = 1; i <= p.chain.numLinks(); ++i) h += fmt::format(",mass_{0} [kg],inertia_{0} [kg m^2],com_{0}", i);
  for (int j = 1; j < p.chain.numLinks(); ++j) h += fmt::format(",theta0_{} [deg]", j);
  h += ",target_vx [m/s],target_vy [m/s],sampling_time [s],servo_gain_factor,max_torque [N m],noise_seed";
  for (int j = 1; j < p.chain.numLinks(); ++j) h += fmt::format(",encoder_bias_{} [deg]", j);
  h += ",jitter_seed";
  for (const std::string& m : methodNames()) {
    for (const std::string& c : resultColumns()) h += "," + m + "_" + c;
  }
  return h + ",compute_time [s]";
}

std::string runOne(const DockingProblem& nominal, const Trajectory& plan_traj, const Dispersions& disp, std::uint64_t seed,
                   std::size_t r) {
  const auto t0 = std::chrono::steady_clock::now();
  Draw d = drawRun(nominal, disp, seed, r);
  const DockingProblem& p = d.problem;
  std::vector<std::string> c = {std::to_string(r)};
  c.insert(c.end(), d.cells.begin(), d.cells.end());
  // The plan's tracker on the dispersed chain.
  ValidationOptions vo;
  vo.simulator = d.simulator;
  const ValidationResult v = validatePlan(p, plan_traj, vo);
  {
    const bool cap = v.status == DockingStatus::Captured;
    const bool docked = cap && v.min_clearance >= 0.0 && inWindow(p, v.normal_speed);
    c.insert(c.end(), {toString(v.status), cap ? "1" : "0", docked ? "1" : "0", cell(v.time), cell(v.final_error),
                       cap ? cell(v.normal_speed) : "", cap ? cell(v.tangential_speed) : "", cap ? cell(v.impulse) : "",
                       cell(v.min_clearance), cell(v.frame_rotation * kRadToDeg)});
  }
  // The symmetric resolved-rate controller (Eq. 43) from the same dispersed start.
  DockingTask task = dockingTask(p);
  task.initial_frame_angle = 0.0;
  const DockingResult rr = simulateDocking(p.chain, ControllerOptions{}, task, d.simulator);
  {
    const bool cap = rr.status == DockingStatus::Captured;
    const double clearance = traceClearance(p, rr.trace.points, rr.trace.theta);
    const ContactState cs = cap ? contactState(p.chain, p.target, rr.trace.points.back(), rr.trace.v_a.back()) : ContactState{};
    const bool docked = cap && clearance >= 0.0 && jointLimitExcursion(p, rr.trace.theta) <= 1e-9 && inWindow(p, cs.normal_speed);
    c.insert(c.end(), {toString(rr.status), cap ? "1" : "0", docked ? "1" : "0", cell(rr.time), cell(rr.final_error),
                       cap ? cell(cs.normal_speed) : "", cap ? cell(cs.tangential_speed) : "", cap ? cell(cs.impulse) : "",
                       cell(clearance), cell(rr.frame_rotation * kRadToDeg)});
  }
  c.push_back(fmt::format("{:.4f}", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  std::string line;
  for (std::size_t i = 0; i < c.size(); ++i) line += (i ? "," : "") + c[i];
  return line;
}

// ---------------------------------------------------------------------------------------------
// Summaries (from the rows' text, campaign_common.hpp)

Json numOrNull(double v) { return std::isfinite(v) ? Json(roundSig(v)) : Json(nullptr); }

Json percentiles(const std::vector<double>& v) {
  return {{"p5", numOrNull(quantile(v, 0.05))}, {"p50", numOrNull(quantile(v, 0.5))}, {"p95", numOrNull(quantile(v, 0.95))},
          {"min", numOrNull(quantile(v, 0.0))}, {"max", numOrNull(quantile(v, 1.0))}};
}

std::vector<double> column(const CsvTable& t, const std::string& name, const std::string& only_if = "") {
  std::vector<double> out;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (!only_if.empty() && t.text(i, only_if) != "1") continue;
    out.push_back(t.number(i, name));
  }
  return out;
}

Json methodSummary(const CsvTable& t, const std::string& m) {
  std::size_t cap = 0, docked = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    cap += t.text(i, m + "_captured") == "1";
    docked += t.text(i, m + "_docked") == "1";
  }
  const Interval w = wilsonInterval(cap, t.rows()), wd = wilsonInterval(docked, t.rows());
  const double n = static_cast<double>(std::max<std::size_t>(t.rows(), 1));
  std::map<std::string, std::size_t> statuses;
  for (std::size_t i = 0; i < t.rows(); ++i) ++statuses[t.text(i, m + "_status")];
  Json st = Json::object();
  for (const auto& [k, v] : statuses) st[k] = v;
  return {{"captured", cap},
          {"capture_rate", roundSig(static_cast<double>(cap) / n)},
          {"capture_rate_wilson95", {roundSig(w.low), roundSig(w.high)}},
          {"docked", docked},
          {"docked_rate", roundSig(static_cast<double>(docked) / n)},
          {"docked_rate_wilson95", {roundSig(wd.low), roundSig(wd.high)}},
          {"statuses", st},
          {"time", percentiles(column(t, m + "_time", m + "_captured"))},
          {"normal_speed", percentiles(column(t, m + "_v_n", m + "_captured"))},
          {"impulse", percentiles(column(t, m + "_impulse", m + "_captured"))},
          {"min_clearance", percentiles(column(t, m + "_min_clearance"))},
          {"final_error", percentiles(column(t, m + "_final_error"))},
          {"frame_rotation_deg", percentiles(column(t, m + "_frame_rotation"))}};
}

const std::vector<std::string> kColours = {"#e67e22", "#8e44ad"};

std::string histogramSvg(const CsvTable& t, const std::string& col, const std::string& label, const std::string& title) {
  std::vector<std::vector<double>> data;
  double lo = 1e300, hi = -1e300;
  for (const std::string& m : methodNames()) {
    std::vector<double> v = column(t, m + "_" + col, col == "min_clearance" || col == "final_error" ? "" : m + "_captured");
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    for (double x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    data.push_back(std::move(v));
  }
  SvgPlot plot(900, 480, /*equal_aspect=*/false);
  plot.setTitle(title);
  plot.setXLabel(label);
  plot.setYLabel("runs");
  if (lo > hi) {
    plot.setRange(0.0, 1.0, 0.0, 1.0);
    plot.text(Vec2(0.5, 0.5), "no data", 14, "middle");
    return plot.render();
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    lo -= 0.5 * std::max(1e-9, std::abs(lo) * 1e-3);
    hi += 0.5 * std::max(1e-9, std::abs(hi) * 1e-3);
  }
  const int bins = 30;
  const double w = (hi - lo) / bins;
  double peak = 1.0;
  std::vector<std::vector<int>> counts(data.size(), std::vector<int>(bins, 0));
  for (std::size_t k = 0; k < data.size(); ++k) {
    for (double x : data[k]) {
      const int b = std::clamp(static_cast<int>((x - lo) / w), 0, bins - 1);
      peak = std::max(peak, static_cast<double>(++counts[k][static_cast<std::size_t>(b)]));
    }
  }
  plot.setRange(lo, hi, 0.0, 1.35 * peak);
  for (std::size_t k = 0; k < data.size(); ++k) {
    bool first = true;
    for (int b = 0; b < bins; ++b) {
      const int n = counts[k][static_cast<std::size_t>(b)];
      if (n == 0) continue;
      Points2 bar(2, 4);
      const double x0 = lo + b * w, x1 = x0 + w;
      bar << x0, x1, x1, x0, 0.0, 0.0, n, n;
      plot.polygon(bar, Style{kColours[k], 1.0, kColours[k], 0.35, "", 1.0},
                   first ? fmt::format("{} ({} runs)", methodNames()[k], data[k].size()) : "");
      first = false;
    }
  }
  return plot.render();
}

std::string scatterSvg(const CsvTable& t) {
  SvgPlot plot(900, 600, /*equal_aspect=*/false);
  plot.setTitle("contact normal speed vs impulse (captured runs)");
  plot.setXLabel("v_n [m/s]");
  plot.setYLabel("impulse [N s]");
  BoundingBox box;
  std::vector<std::vector<Vec2>> pts(methodNames().size());
  for (std::size_t k = 0; k < methodNames().size(); ++k) {
    const std::string& m = methodNames()[k];
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (t.text(i, m + "_captured") != "1") continue;
      const Vec2 p(t.number(i, m + "_v_n"), t.number(i, m + "_impulse"));
      if (!p.allFinite()) continue;
      pts[k].push_back(p);
      box.add(p);
    }
  }
  if (pts[0].empty() && pts[1].empty()) {
    plot.setRange(0.0, 1.0, 0.0, 1.0);
    plot.text(Vec2(0.5, 0.5), "no captured run", 14, "middle");
    return plot.render();
  }
  box.add(Vec2(0.0, 0.0));
  box.applyWithLegendRoom(plot);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    for (std::size_t i = 0; i < pts[k].size(); ++i) {
      plot.marker(pts[k][i], k == 0 ? "dot" : "diamond", 5, Style{kColours[k], 1.0, kColours[k], 0.6, "", 0.8},
                  i == 0 ? methodNames()[k] : "");
    }
  }
  return plot.render();
}

struct MonteCarloOptions {
  std::string problem;
  int runs = 100;
  std::string dispersions;
  std::uint64_t seed = 1;
  int jobs = 1;
  std::string out;
};

int runMonteCarlo(const MonteCarloOptions& opt, bool json) {
  const bool root = distribution().rank() == 0;
  const DockingProblem nominal = loadProblem(opt.problem);
  const Dispersions disp = opt.dispersions.empty() ? Dispersions{} : loadDispersions(opt.dispersions);
  std::optional<OutputSet> out = campaignOutput(opt.out, "runs.csv");

  // The nominal plan (every rank plans it: deterministic, and no broadcast of a trajectory).
  PlanOptions po;
  po.objective = nominal.planning.objective;
  po.validation.simulator = simulatorOptions(nominal, disp.drive);
  po.compare_resolved_rate = false;
  const PlanResult plan_result = plan(nominal, po);
  if (plan_result.status != PlanStatus::Planned) {
    throw Error(planExitCode(plan_result.status),
                   fmt::format("montecarlo: the nominal plan failed ({}): {}", toString(plan_result.status), plan_result.message));
  }
  const Trajectory& traj = plan_result.optimization->trajectory;
  if (root) {
    progress(fmt::format("symdock montecarlo: nominal {} plan T = {:.4f} s; {} dispersed runs, seed {}, {} job{} x {}",
                         toString(plan_result.objective), traj.duration(), opt.runs, opt.seed, opt.jobs, opt.jobs == 1 ? "" : "s",
                         distribution().name()));
  }
  bool interrupted = false;
  const auto rows = runCampaign("symdock montecarlo", static_cast<std::size_t>(opt.runs), opt.jobs,
                                [&](std::size_t r) { return runOne(nominal, traj, disp, opt.seed, r); }, &interrupted);
  if (!root) return interrupted ? kExitInterrupted : kExitSuccess;

  const std::string head = header(nominal);
  std::vector<std::string> lines;
  for (const auto& [i, line] : rows) lines.push_back(line);
  const CsvTable table(head, lines);
  std::string csv = head + "\n";
  for (const std::string& l : lines) csv += l + "\n";
  Json s;
  s["problem"] = nominal.name;
  s["status"] = interrupted ? "interrupted" : "completed";
  s["runs"] = table.rows();
  s["requested_runs"] = opt.runs;
  s["seed"] = opt.seed;
  s["dispersions"] = dispersionsJson(disp);
  s["nominal_plan"] = {{"objective", toString(plan_result.objective)},
                       {"duration", roundSig(traj.duration())},
                       {"normal_speed", roundSig(plan_result.optimization->contact.normal_speed)},
                       {"impulse", roundSig(plan_result.optimization->contact.impulse)},
                       {"window", {nominal.target.capture_speed_min, nominal.target.capture_speed_max}}};
  Json methods = Json::object();
  for (const std::string& m : methodNames()) methods[m] = methodSummary(table, m);
  s["methods"] = methods;
  s["definitions"] = {{"captured", "|P_T - P_A| below control.capture_tolerance at a sample"},
                      {"docked", "captured, certified clearance of the true chain >= 0, joints within their limits "
                                 "(resolved-rate control), contact normal speed inside target.capture_speed"},
                      {"capture_rate_wilson95", "95 % Wilson score interval of the capture rate"},
                      {"percentiles", "type 7 (linear interpolation); time, normal_speed, impulse over captured runs"}};
  const std::string summary = s.dump(2) + "\n";
  if (out) {
    out->add("runs.csv", csv);
    out->add("summary.json", summary);
    out->add("hist_time.svg", histogramSvg(table, "time", "docking time [s]", nominal.name + ": docking time"));
    out->add("hist_normal_speed.svg", histogramSvg(table, "v_n", "contact normal speed v_n [m/s]", nominal.name + ": contact speed"));
    out->add("hist_impulse.svg", histogramSvg(table, "impulse", "contact impulse [N s]", nominal.name + ": impulse"));
    out->add("hist_clearance.svg",
             histogramSvg(table, "min_clearance", "min clearance of the true chain [m]", nominal.name + ": clearance"));
    out->add("scatter_speed_impulse.svg", scatterSvg(table));
    out->commit();
  }
  if (json) {
    std::cout << summary;
  } else {
    std::cout << fmt::format("symdock montecarlo: {} ({}), {} runs, seed {}\n", nominal.name, opt.problem, table.rows(), opt.seed);
    std::cout << fmt::format("  nominal plan  {} objective, T = {:.4f} s\n", toString(plan_result.objective), traj.duration());
    for (const std::string& m : methodNames()) {
      const Json& j = methods[m];
      auto pv = [](const Json& x) { return x.is_null() ? std::string("-") : fmt::format("{:.4g}", x.get<double>()); };
      std::cout << fmt::format("  {:<13} captured {:.1f} % [{:.1f}, {:.1f}] (95 % Wilson), docked {:.1f} %; time p50 {} s, "
                               "p95 {} s; v_n p50 {} m/s; min clearance {} m\n",
                               m, 100.0 * j["capture_rate"].get<double>(), 100.0 * j["capture_rate_wilson95"][0].get<double>(),
                               100.0 * j["capture_rate_wilson95"][1].get<double>(), 100.0 * j["docked_rate"].get<double>(),
                               pv(j["time"]["p50"]), pv(j["time"]["p95"]), pv(j["normal_speed"]["p50"]), pv(j["min_clearance"]["min"]));
    }
    if (out) std::cout << fmt::format("  output        {}\n", out->dir().string());
  }
  return interrupted ? kExitInterrupted : kExitSuccess;
}

}  // namespace

void addMontecarloCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<MonteCarloOptions>();
  CLI::App* sub = app.add_subcommand(
      "montecarlo", "Monte Carlo campaign: the nominal plan's tracker and resolved-rate control on dispersed true chains");
  sub->add_option("problem", opt->problem, "Problem file (YAML)")->required();
  sub->add_option("--runs", opt->runs, fmt::format("Dispersed runs R in [1, {}]", kMaxRuns))
      ->required()
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxRuns));
  sub->add_option("--dispersions", opt->dispersions, "Dispersion file (YAML; defaults in the README)");
  sub->add_option("--seed", opt->seed, "Seed of the draws (default 1): run r depends only on (seed, r)")->transform(decimalUnsigned());
  sub->add_option("--jobs", opt->jobs, fmt::format("Threads J in [1, {}] (default 1)", kMaxJobs))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxJobs));
  sub->add_option("--out", opt->out,
                  "Write runs.csv, summary.json and the SVG histograms and scatter into this directory");
  sub->add_flag("--json", command.json, "Print summary.json on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runMonteCarlo(*opt, command.json); };
}

}  // namespace symdock::cli
