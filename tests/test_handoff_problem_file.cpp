// The problem serialiser (handoff/problem_file.hpp): every shipped problem, and one that sets every
// optional field, read back from problemYaml() is the same problem field for field (bit for bit);
// the text is a fixed point; problemJson() names the fields as docs/file-formats.md "Problem
// files" does, in the file's units.
#include "handoff/problem_file.hpp"

#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

/// Bit for bit, NaN-free: what a loaded problem holds.
void expectSameProblem(const DockingProblem& a, const DockingProblem& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source, b.source);
  ASSERT_EQ(a.chain.links.size(), b.chain.links.size());
  for (std::size_t i = 0; i < a.chain.links.size(); ++i) {
    const Link &x = a.chain.links[i], &y = b.chain.links[i];
    EXPECT_EQ(x.length, y.length) << i;
    EXPECT_EQ(x.mass, y.mass) << i;
    EXPECT_EQ(x.inertia, y.inertia) << i;
    EXPECT_EQ(x.com_from_a, y.com_from_a) << i;
    EXPECT_EQ(x.radius, y.radius) << i;
  }
  EXPECT_EQ(a.joints.limit_min, b.joints.limit_min);
  EXPECT_EQ(a.joints.limit_max, b.joints.limit_max);
  EXPECT_EQ(a.joints.max_rate, b.joints.max_rate);
  EXPECT_EQ(a.joints.max_accel, b.joints.max_accel);
  EXPECT_EQ(a.joints.max_torque, b.joints.max_torque);
  EXPECT_EQ(a.joints.servo.mode, b.joints.servo.mode);
  EXPECT_EQ(a.joints.servo.kp, b.joints.servo.kp);
  EXPECT_EQ(a.joints.servo.kd, b.joints.servo.kd);
  EXPECT_EQ(a.initial.joints, b.initial.joints);
  EXPECT_EQ(a.initial.base_attitude, b.initial.base_attitude);
  EXPECT_EQ(a.target.position, b.target.position);
  EXPECT_EQ(a.target.velocity, b.target.velocity);
  EXPECT_EQ(a.target.docking_axis, b.target.docking_axis);
  EXPECT_EQ(a.target.axis_tolerance, b.target.axis_tolerance);
  EXPECT_EQ(a.target.capture_speed_min, b.target.capture_speed_min);
  EXPECT_EQ(a.target.capture_speed_max, b.target.capture_speed_max);
  EXPECT_EQ(a.target.max_tangential_speed, b.target.max_tangential_speed);
  EXPECT_EQ(a.target.mass, b.target.mass);
  EXPECT_EQ(a.control.sampling_time, b.control.sampling_time);
  EXPECT_EQ(a.control.speed, b.control.speed);
  EXPECT_EQ(a.control.capture_tolerance, b.control.capture_tolerance);
  EXPECT_EQ(a.control.time_limit, b.control.time_limit);
  EXPECT_EQ(a.control.noise.std, b.control.noise.std);
  EXPECT_EQ(a.control.noise.seed, b.control.noise.seed);
  EXPECT_EQ(a.control.encoder_bias, b.control.encoder_bias);
  EXPECT_EQ(a.control.sampling_jitter.half_width, b.control.sampling_jitter.half_width);
  EXPECT_EQ(a.control.sampling_jitter.seed, b.control.sampling_jitter.seed);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    const Obstacle &x = a.obstacles[i], &y = b.obstacles[i];
    EXPECT_EQ(x.kind, y.kind) << i;
    EXPECT_EQ(x.circle.center, y.circle.center) << i;
    EXPECT_EQ(x.circle.radius, y.circle.radius) << i;
    EXPECT_EQ(x.polygon.vertices, y.polygon.vertices) << i;
  }
  EXPECT_EQ(a.planning.objective, b.planning.objective);
  EXPECT_EQ(a.planning.time_limit, b.planning.time_limit);
  EXPECT_EQ(a.planning.clearance, b.planning.clearance);
  ASSERT_EQ(a.planning.robust.has_value(), b.planning.robust.has_value());
  if (a.planning.robust) {
    EXPECT_EQ(a.planning.robust->docked, b.planning.robust->docked);
    EXPECT_EQ(a.planning.robust->confidence, b.planning.robust->confidence);
    EXPECT_EQ(a.planning.robust->seed, b.planning.robust->seed);
    EXPECT_EQ(a.planning.robust->dispersions_yaml, b.planning.robust->dispersions_yaml);
    EXPECT_EQ(a.planning.robust->dispersions_file, b.planning.robust->dispersions_file);
  }
}

/// Serialised and read back, then serialised again: the same problem and the same text.
void expectRoundTrip(const DockingProblem& p) {
  const std::string yaml = problemYaml(p);
  const DockingProblem back = parseProblem(yaml, p.source);
  expectSameProblem(back, p);
  EXPECT_EQ(problemYaml(back), yaml);
  EXPECT_EQ(problemJson(back), problemJson(p));
}

std::vector<fs::path> shippedProblems() {
  std::vector<fs::path> files;
  for (const fs::path dir : {fs::path(SYMDOCK_PROBLEMS_DIR), fs::path(SYMDOCK_PROBLEMS_DIR) / "suite"}) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// A problem that sets every optional field (a clockwise polygon, one encoder bias for all joints,
/// inline dispersions).
const char* kEveryField = R"(name: "every: field"
structure:
  links:
    - {length: 0.3, mass: 1.235, inertia: 0.0272, com_from_a: 0.41, radius: 0.02}
    - {length: 0.3, mass: 1.011, inertia: 0.0232, com_from_a: 0.5}
    - {length: 0.3, mass: 1.168, inertia: 0.0255, com_from_a: 0.5, radius: 0.02}
    - {length: 0.3, mass: 1.182, inertia: 0.0263, com_from_a: 0.573, radius: 0.02}
  joints:
    limits_deg: [-170, 170.5]
    max_rate: 0.5
    max_accel: 0.2
    max_torque: 2.0
    servo: {mode: position, kp: 20, kd: 2}
initial:
  joints_deg: [-120.3, 119.9, -120.1]
  base_attitude_deg: 12.7
target:
  position: [0.55, 0.01]
  velocity: [0.001, -0.0005]
  docking_axis_deg: 33.3
  axis_tolerance_deg: 7.5
  capture_speed: [0.005, 0.03]
  max_tangential_speed: 0.004
  mass: 150
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 90
  noise: {std: 0.0002, seed: 7}
  encoder_bias_deg: 0.05
  sampling_jitter: {half_width: 0.05, seed: 3}
obstacles:
  - {circle: {center: [0.3, 0.4], radius: 0.1}}
  - {polygon: [[0.5, -0.3], [0.6, -0.2], [0.6, -0.3]]}
planning:
  objective: impact
  time_limit: 45
  clearance: 0.015
  robust:
    docked: 0.99
    confidence: 0.9
    seed: 18446744073709551615
    dispersions:
      target_velocity: {distribution: gaussian, sigma: 0.001}
      link_mass: {distribution: uniform, half_width: 0.02, relative: true}
)";

TEST(ProblemFile, EveryShippedProblemReadsBackTheSame) {
  const std::vector<fs::path> files = shippedProblems();
  ASSERT_GE(files.size(), 8u + 29u);  // problems/*.yaml and suite/*.yaml (docs/file-formats.md)
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    expectRoundTrip(loadProblem(f.string()));
  }
}

TEST(ProblemFile, EveryOptionalFieldReadsBackTheSame) {
  const DockingProblem p = parseProblem(kEveryField, "every.yaml");
  ASSERT_TRUE(p.planning.robust);
  ASSERT_FALSE(p.planning.robust->dispersions_yaml.empty());
  expectRoundTrip(p);
  // A dispersion file's name, the default robust fields (robust: null), no target mass (inf).
  DockingProblem q = p;
  q.planning.robust = RobustSpec{};
  q.planning.robust->dispersions_file = "dispersions/wide.yaml";
  q.target.mass = std::numeric_limits<double>::infinity();
  q.joints.servo = ServoSpec{};
  expectRoundTrip(q);
  EXPECT_NE(problemYaml(q).find("\n  mass: inf\n"), std::string::npos);
  EXPECT_NE(problemYaml(q).find("  robust: {docked: 0.997, confidence: 0.95, seed: 1, dispersions: dispersions/wide.yaml}\n"), std::string::npos);
  EXPECT_EQ(problemYaml(q).find("kp"), std::string::npos);  // unset fields are left out
}

TEST(ProblemFile, TheYamlIsTheFilesLayout) {
  const DockingProblem p = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml");
  EXPECT_EQ(problemYaml(p), R"(name: matunaga_four_link
structure:
  links:
    - {length: 0.3, mass: 1.235, inertia: 0.0272, com_from_a: 0.41, radius: 0.02}
    - {length: 0.3, mass: 1.011, inertia: 0.0232, com_from_a: 0.5, radius: 0.02}
    - {length: 0.3, mass: 1.168, inertia: 0.0255, com_from_a: 0.5, radius: 0.02}
    - {length: 0.3, mass: 1.182, inertia: 0.0263, com_from_a: 0.573, radius: 0.02}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
    servo: {mode: rate}
initial:
  joints_deg: [-120, 120, -120]
  base_attitude_deg: 0
target:
  position: [0.55, 0]
  velocity: [0, 0]
  axis_tolerance_deg: 5
  capture_speed: [0, 0.03]
  max_tangential_speed: 0.005
  mass: inf
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 120
  noise: {std: 0, seed: 1}
  sampling_jitter: {half_width: 0, seed: 1}
planning:
  objective: time
  time_limit: 60
  clearance: 0.01
)");
}

/// Every key path of a JSON object ("a.b", list items as "a[]"), in order, not below `stop`.
void keyPaths(const Json& j, const std::string& path, const std::string& stop, std::vector<std::string>& out) {
  if (path == stop) return;
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const std::string p = path.empty() ? k : path + "." + k;
      out.push_back(p);
      keyPaths(v, p, stop, out);
    }
  } else if (j.is_array()) {
    for (const Json& v : j) keyPaths(v, path + "[]", stop, out);
  }
}

TEST(ProblemFile, TheJsonHasTheDocumentedFieldsInTheFilesUnits) {
  const DockingProblem p = parseProblem(kEveryField, "every.yaml");
  const Json j = problemJson(p);
  std::vector<std::string> paths;
  keyPaths(j, "", "planning.robust.dispersions", paths);
  std::sort(paths.begin(), paths.end());
  paths.erase(std::unique(paths.begin(), paths.end()), paths.end());  // the list items repeat their keys
  // docs/file-formats.md "Problem files", "Every field".
  std::vector<std::string> documented = {
      "name", "structure", "structure.links", "structure.links[].length", "structure.links[].mass",
      "structure.links[].inertia", "structure.links[].com_from_a", "structure.links[].radius", "structure.joints",
      "structure.joints.limits_deg", "structure.joints.max_rate", "structure.joints.max_accel",
      "structure.joints.max_torque", "structure.joints.servo", "structure.joints.servo.mode", "structure.joints.servo.kp",
      "structure.joints.servo.kd", "initial", "initial.joints_deg", "initial.base_attitude_deg", "target",
      "target.position", "target.velocity", "target.docking_axis_deg", "target.axis_tolerance_deg",
      "target.capture_speed", "target.max_tangential_speed", "target.mass", "control", "control.sampling_time",
      "control.speed", "control.capture_tolerance", "control.time_limit", "control.noise", "control.noise.std",
      "control.noise.seed", "control.encoder_bias_deg", "control.sampling_jitter", "control.sampling_jitter.half_width",
      "control.sampling_jitter.seed", "obstacles", "obstacles[].circle", "obstacles[].circle.center",
      "obstacles[].circle.radius", "obstacles[].polygon", "planning", "planning.objective", "planning.time_limit",
      "planning.clearance", "planning.robust", "planning.robust.docked", "planning.robust.confidence",
      "planning.robust.seed", "planning.robust.dispersions"};
  std::sort(documented.begin(), documented.end());
  EXPECT_EQ(paths, documented);

  // The file's units: degrees for _deg fields (exactly the file's numbers), SI otherwise.
  EXPECT_EQ(j["structure"]["joints"]["limits_deg"], Json::array({-170.0, 170.5}));
  EXPECT_EQ(j["initial"]["joints_deg"], Json::array({-120.3, 119.9, -120.1}));
  EXPECT_EQ(j["initial"]["base_attitude_deg"], 12.7);
  EXPECT_EQ(j["target"]["docking_axis_deg"], 33.3);
  EXPECT_EQ(j["target"]["axis_tolerance_deg"], 7.5);
  EXPECT_EQ(j["control"]["encoder_bias_deg"], Json::array({0.05, 0.05, 0.05}));
  EXPECT_EQ(j["structure"]["joints"]["servo"], Json({{"mode", "position"}, {"kp", 20.0}, {"kd", 2.0}}));
  EXPECT_EQ(j["structure"]["links"][1]["radius"], 0.0);  // the default
  EXPECT_EQ(j["target"]["capture_speed"], Json::array({0.005, 0.03}));
  EXPECT_EQ(j["planning"]["robust"]["seed"].get<std::uint64_t>(), 18446744073709551615u);
  EXPECT_EQ(j["planning"]["robust"]["dispersions"]["target_velocity"], Json({{"distribution", "gaussian"}, {"sigma", 0.001}}));
  EXPECT_EQ(j["planning"]["robust"]["dispersions"]["link_mass"]["relative"], true);
  // The loader's counter-clockwise order of the clockwise polygon.
  EXPECT_EQ(j["obstacles"][1]["polygon"], Json::parse("[[0.6, -0.3], [0.6, -0.2], [0.5, -0.3]]"));
  // Unset fields are null; no bias is [].
  const Json t = problemJson(loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml"));
  EXPECT_TRUE(t["structure"]["joints"]["max_torque"].is_null());
  EXPECT_TRUE(t["target"]["docking_axis_deg"].is_null());
  EXPECT_TRUE(t["planning"]["robust"].is_null());
  EXPECT_EQ(t["control"]["encoder_bias_deg"], Json::array());
  EXPECT_TRUE(std::isinf(t["target"]["mass"].get<double>()));
}

}  // namespace
