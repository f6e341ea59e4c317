// Problem files: loading, unit conversion, the shipped problems and every validation rule.
#include "dynamics/multibody.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"
#include "size_problems.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <ostream>
#include <set>
#include <string>
#include <vector>

namespace symdock {
namespace {

const std::string kDir = SYMDOCK_PROBLEMS_DIR;

// A small valid problem; the rule tests change one thing in it.
const std::string kValid = R"(name: inline
structure:
  links:
    - {length: 0.3, mass: 1.2, inertia: 0.027, com_from_a: 0.41, radius: 0.02}
    - {length: 0.3, mass: 1.0, inertia: 0.023, com_from_a: 0.5}
    - {length: 0.3, mass: 1.1, inertia: 0.025, com_from_a: 0.5}
    - {length: 0.3, mass: 1.2, inertia: 0.026, com_from_a: 0.57}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
    max_torque: 2.0
    servo: {mode: rate, kp: 50, kd: 1}
initial:
  joints_deg: [-120, 120, -120]
  base_attitude_deg: 0
target:
  position: [0.55, 0.0]
  velocity: [0, 0]
  docking_axis_deg: 0
  axis_tolerance_deg: 5
  capture_speed: [0.005, 0.03]
  max_tangential_speed: 0.005
  mass: inf
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 120
  noise: {std: 0.0, seed: 1}
obstacles:
  - {circle: {center: [0.0, 0.8], radius: 0.1}}
  - {polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}
planning: {objective: time, time_limit: 60, clearance: 0.01}
)";

const std::string kLinks =
    "  links:\n"
    "    - {length: 0.3, mass: 1.2, inertia: 0.027, com_from_a: 0.41, radius: 0.02}\n"
    "    - {length: 0.3, mass: 1.0, inertia: 0.023, com_from_a: 0.5}\n"
    "    - {length: 0.3, mass: 1.1, inertia: 0.025, com_from_a: 0.5}\n"
    "    - {length: 0.3, mass: 1.2, inertia: 0.026, com_from_a: 0.57}\n";
const std::string kObstacles =
    "obstacles:\n"
    "  - {circle: {center: [0.0, 0.8], radius: 0.1}}\n"
    "  - {polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}\n";

/// kValid with one occurrence of `from` replaced by `to` (the test fails if `from` is not unique).
std::string edit(const std::string& from, const std::string& to, const std::string& base = kValid) {
  const std::size_t pos = base.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  EXPECT_EQ(base.find(from, pos + 1), std::string::npos) << "not unique: " << from;
  if (pos == std::string::npos) return base;
  std::string s = base;
  s.replace(pos, from.size(), to);
  return s;
}

/// Asserts that parsing fails on `field` with a one-line message "<source>: <field>: ...".
ProblemError expectError(const std::string& yaml, const std::string& field) {
  const std::string source = "inline.yaml";
  try {
    parseProblem(yaml, source);
  } catch (const ProblemError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_EQ(e.file(), source);
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(source + ": " + field + ": ", 0), 0u) << what;
    EXPECT_FALSE(e.reason().empty());
    return e;
  }
  ADD_FAILURE() << "no ProblemError for field " << field;
  return ProblemError("", "", "");
}

void expectValidateError(const DockingProblem& p, const std::string& field) {
  try {
    validate(p);
    ADD_FAILURE() << "validate() accepted a problem with a bad " << field;
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

double dockingMeasure(const SymmetricModel& model, const Vec2& t) {
  const double x = (std::abs(t.x()) - model.l_star) / model.ellipseA();
  const double y = t.y() / model.ellipseB();
  return 1.0 - x * x - y * y;
}

double pointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}
double segmentSegment(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s) {
  auto cr = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  if (cr(p, q, r) * cr(p, q, s) < 0.0 && cr(r, s, p) * cr(r, s, q) < 0.0) return 0.0;
  return std::min({pointSegment(p, r, s), pointSegment(q, r, s), pointSegment(r, p, q), pointSegment(s, p, q)});
}

// ---------------------------------------------------------------------------------------------
// Shipped problems
// ---------------------------------------------------------------------------------------------

TEST(ProblemFiles, MatunagaFourLinkIsTable1) {
  const DockingProblem p = loadProblem(kDir + "/matunaga_four_link.yaml");
  EXPECT_EQ(p.name, "matunaga_four_link");
  EXPECT_EQ(p.source, kDir + "/matunaga_four_link.yaml");
  ASSERT_EQ(p.chain.numLinks(), 4);
  const double m[] = {1.235, 1.011, 1.168, 1.182};
  const double I[] = {0.0272, 0.0232, 0.0255, 0.0263};
  const double a[] = {0.410, 0.500, 0.500, 0.573};  // Table 1: 0.427 from the outer end for link 4
  for (int i = 0; i < 4; ++i) {
    const Link& k = p.chain.links[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(k.length, 0.300);
    EXPECT_DOUBLE_EQ(k.mass, m[i]);
    EXPECT_DOUBLE_EQ(k.inertia, I[i]);
    EXPECT_DOUBLE_EQ(k.com_from_a, a[i]);
    EXPECT_DOUBLE_EQ(k.radius, 0.02);
  }
  EXPECT_NEAR(p.joints.limit_min, -170.0 * kDegToRad, 1e-15);
  EXPECT_NEAR(p.joints.limit_max, 170.0 * kDegToRad, 1e-15);
  EXPECT_DOUBLE_EQ(p.joints.max_rate, 0.5);
  EXPECT_DOUBLE_EQ(p.joints.max_accel, 0.2);
  ASSERT_EQ(p.initial.joints.size(), 3);
  EXPECT_NEAR(p.initial.joints(0), -2.0 * std::numbers::pi / 3.0, 1e-15);
  EXPECT_NEAR(p.initial.joints(1), 2.0 * std::numbers::pi / 3.0, 1e-15);
  EXPECT_NEAR(p.initial.joints(2), -2.0 * std::numbers::pi / 3.0, 1e-15);
  EXPECT_EQ(p.target.position, Vec2(0.55, 0.0));
  EXPECT_DOUBLE_EQ(p.control.sampling_time, 0.4);
  EXPECT_DOUBLE_EQ(p.control.speed, 0.03);
  EXPECT_DOUBLE_EQ(p.control.capture_tolerance, 0.005);

  // docs/physics.md §13: the symmetric model of Table 1.
  const SymmetricModel model = makeSymmetricModel(p.chain);
  EXPECT_NEAR(model.m(0), 1.2085, 1e-12);
  EXPECT_NEAR(model.m(1), 1.0895, 1e-12);
  EXPECT_NEAR(model.s(0), 0.4185, 1e-12);
  EXPECT_NEAR(model.s(1), 0.5, 1e-12);
  EXPECT_NEAR(model.M(0), 0.694194, 1e-6);
  EXPECT_NEAR(model.M(1), 0.237054, 1e-6);
  EXPECT_NEAR(model.ellipseA(), 0.6, 1e-12);
  EXPECT_NEAR(model.ellipseB(), 0.279374, 1e-6);
  EXPECT_NEAR(dockingMeasure(model, p.target.position), 1.0 - (0.55 / 0.6) * (0.55 / 0.6), 1e-12);
}

TEST(ProblemFiles, DefaultsOfOptionalFields) {
  // The Table 1 file gives only the required fields.
  const DockingProblem p = loadProblem(kDir + "/matunaga_four_link.yaml");
  EXPECT_FALSE(p.joints.max_torque.has_value());
  EXPECT_EQ(p.joints.servo.mode, ServoSpec::Mode::Rate);
  EXPECT_FALSE(p.joints.servo.kp.has_value());
  EXPECT_FALSE(p.joints.servo.kd.has_value());
  EXPECT_EQ(p.initial.base_attitude, 0.0);
  EXPECT_EQ(p.target.velocity, Vec2::Zero());
  EXPECT_FALSE(p.target.docking_axis.has_value());
  EXPECT_NEAR(p.target.axis_tolerance, 5.0 * kDegToRad, 1e-15);
  EXPECT_EQ(p.target.capture_speed_min, 0.0);
  EXPECT_EQ(p.target.capture_speed_max, 0.03);
  EXPECT_EQ(p.target.max_tangential_speed, 0.005);
  EXPECT_TRUE(std::isinf(p.target.mass));
  EXPECT_EQ(p.control.time_limit, 120.0);
  EXPECT_EQ(p.control.noise.std, 0.0);
  EXPECT_EQ(p.control.noise.seed, 1u);
  EXPECT_TRUE(p.obstacles.empty());
  EXPECT_EQ(p.planning.objective, PlanningSpec::Objective::Time);
  EXPECT_EQ(p.planning.time_limit, 60.0);
  EXPECT_EQ(p.planning.clearance, 0.01);
}

struct ShippedCase {
  const char* file;
  int links;
};

void PrintTo(const ShippedCase& c, std::ostream* os) { *os << c.file; }

class ShippedProblem : public ::testing::TestWithParam<ShippedCase> {};

TEST_P(ShippedProblem, LoadsWithAPlausibleInitialPostureAndATargetInsideTheEllipse) {
  const ShippedCase c = GetParam();
  const DockingProblem p = loadProblem(kDir + "/" + c.file);
  ASSERT_EQ(p.chain.numLinks(), c.links);
  ASSERT_EQ(p.initial.joints.size(), c.links - 1);
  const int n = c.links;
  for (int j = 0; j < n - 1; ++j) {  // symmetric posture theta_{n-j} = theta_j
    EXPECT_DOUBLE_EQ(p.initial.joints(j), p.initial.joints(n - 2 - j)) << "joint " << j + 1;
    EXPECT_GE(p.initial.joints(j), p.joints.limit_min);
    EXPECT_LE(p.initial.joints(j), p.joints.limit_max);
  }
  const SymmetricModel model = makeSymmetricModel(p.chain);
  // Nearly symmetric; Table 1 itself is the least symmetric (links 2 and 3 differ by 14 % in mass).
  EXPECT_LT(model.asymmetry.length, 1e-12);
  EXPECT_LT(model.asymmetry.mass, 0.15);
  EXPECT_LT(model.asymmetry.inertia, 0.10);
  EXPECT_LT(model.asymmetry.com, 0.02);
  VecX q(model.N);
  symmetricJoints(n, p.initial.joints, q);
  const Vec2 pA = endA(model, q);
  EXPECT_GT(pA.x(), 0.0) << "end A must start at X > 0 in the reference frame";
  const double D = dockingMeasure(model, p.target.position);
  EXPECT_GT(D, 0.0) << "target outside the docking ellipse";
  EXPECT_LT(D, 1.0);
  EXPECT_GT((p.target.position - pA).norm(), 10.0 * p.control.capture_tolerance) << "nothing to do";

  // No two non-adjacent capsules of the initial posture touch.
  Points2 P;
  fullChainPoints(model, q, P);
  ASSERT_EQ(P.cols(), n + 1);
  for (int i = 0; i < n; ++i) {
    for (int k = i + 2; k < n; ++k) {
      const double r = p.chain.links[static_cast<std::size_t>(i)].radius + p.chain.links[static_cast<std::size_t>(k)].radius;
      EXPECT_GT(segmentSegment(P.col(i), P.col(i + 1), P.col(k), P.col(k + 1)), r)
          << "links " << i + 1 << " and " << k + 1 << " intersect";
    }
  }
  // The symmetric model's end A agrees with the true chain's, seen in its measured reference frame.
  VecX psi(n);
  absoluteAngles(0.3, p.initial.joints, psi);
  Points2 W;
  jointPositions(p.chain, psi, W);
  const Vec2 pA_true = measuredFrame(p.chain, W).toFrame(W.col(0));
  EXPECT_NEAR((pA_true - pA).norm(), 0.0, 2e-3) << pA_true.transpose();  // asymmetry offsets it by ~1 mm

  // Obstacles: clear of the initial posture.
  for (const Obstacle& o : p.obstacles) {
    for (int i = 0; i < n; ++i) {
      const double r = p.chain.links[static_cast<std::size_t>(i)].radius + p.planning.clearance;
      if (o.kind == Obstacle::Kind::Circle) {
        EXPECT_GT(pointSegment(o.circle.center, P.col(i), P.col(i + 1)), o.circle.radius + r);
      } else {
        const auto& v = o.polygon.vertices;
        for (std::size_t e = 0; e < v.size(); ++e) {
          EXPECT_GT(segmentSegment(v[e], v[(e + 1) % v.size()], P.col(i), P.col(i + 1)), r);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Files, ShippedProblem,
                         ::testing::Values(ShippedCase{"matunaga_four_link.yaml", 4},
                                           ShippedCase{"five_link_odd.yaml", 5},
                                           ShippedCase{"homogeneous_12_link.yaml", 12},
                                           ShippedCase{"chain_41_link.yaml", 41},
                                           ShippedCase{"obstacles_12_link.yaml", 12},
                                           ShippedCase{"blocked_four_link.yaml", 4}),
                         [](const auto& info) {
                           std::string s = info.param.file;
                           return s.substr(0, s.find('.'));
                         });

TEST(ProblemFiles, FiveLinkOddIsNearlySymmetricWithAShortMiddleLink) {
  const DockingProblem p = loadProblem(kDir + "/five_link_odd.yaml");
  const SymmetricModel model = makeSymmetricModel(p.chain);
  EXPECT_EQ(model.parity, Parity::Odd);
  EXPECT_EQ(model.N, 2);
  EXPECT_LT(p.chain.links[2].length, p.chain.links[1].length);
  EXPECT_GT(model.asymmetry.mass, 0.01);  // a few percent, as built
  EXPECT_LT(model.asymmetry.mass, 0.05);
  EXPECT_LT(model.asymmetry.inertia, 0.05);
  EXPECT_LT(model.asymmetry.com, 0.02);
  EXPECT_NEAR(model.l_star, 0.075, 1e-15);
  ASSERT_TRUE(p.joints.max_torque.has_value());
  EXPECT_DOUBLE_EQ(*p.joints.max_torque, 2.0);
  EXPECT_DOUBLE_EQ(*p.joints.servo.kp, 50.0);
  EXPECT_DOUBLE_EQ(p.target.capture_speed_min, 0.005);
}

TEST(ProblemFiles, HomogeneousAndLongChains) {
  const DockingProblem h = loadProblem(kDir + "/homogeneous_12_link.yaml");
  const SymmetricModel mh = makeSymmetricModel(h.chain);
  EXPECT_EQ(mh.parity, Parity::Even);
  EXPECT_EQ(mh.N, 6);
  EXPECT_EQ(mh.asymmetry.mass, 0.0);
  EXPECT_EQ(mh.asymmetry.com, 0.0);
  EXPECT_NEAR(h.chain.links[0].inertia, 1.0 * 0.25 * 0.25 / 12.0, 1e-7);

  const DockingProblem c = loadProblem(kDir + "/chain_41_link.yaml");
  const SymmetricModel mc = makeSymmetricModel(c.chain);
  EXPECT_EQ(mc.parity, Parity::Odd);
  EXPECT_EQ(mc.N, 20);
  EXPECT_GT(mc.asymmetry.mass, 0.0);
  EXPECT_NEAR(c.chain.totalLength(), 4.1, 1e-12);
}

TEST(ProblemFiles, ObstaclesAreStoredCounterClockwise) {
  const DockingProblem p = loadProblem(kDir + "/obstacles_12_link.yaml");
  ASSERT_EQ(p.obstacles.size(), 2u);
  EXPECT_EQ(p.obstacles[0].kind, Obstacle::Kind::Circle);
  EXPECT_EQ(p.obstacles[0].circle.center, Vec2(1.15, -0.20));
  EXPECT_DOUBLE_EQ(p.obstacles[0].circle.radius, 0.08);
  ASSERT_EQ(p.obstacles[1].kind, Obstacle::Kind::Polygon);
  const auto& v = p.obstacles[1].polygon.vertices;
  ASSERT_EQ(v.size(), 4u);
  double area2 = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[(k + 1) % v.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area2, 2.0 * 0.2 * 0.2, 1e-12);  // positive: counter-clockwise
  EXPECT_EQ(p.planning.objective, PlanningSpec::Objective::Impact);
  EXPECT_NEAR(*p.target.docking_axis, 0.0, 0.0);
  EXPECT_NEAR(p.target.axis_tolerance, 10.0 * kDegToRad, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Inline YAML: conversions and accepted spellings
// ---------------------------------------------------------------------------------------------

TEST(ProblemParse, InlineValidProblemAndUnitConversion) {
  const std::string yaml =
      edit("base_attitude_deg: 0", "base_attitude_deg: 90",
           edit("docking_axis_deg: 0", "docking_axis_deg: -45", edit("axis_tolerance_deg: 5", "axis_tolerance_deg: 90")));
  const DockingProblem p = parseProblem(yaml, "inline.yaml");
  EXPECT_EQ(p.source, "inline.yaml");
  EXPECT_NEAR(p.initial.base_attitude, std::numbers::pi / 2.0, 1e-15);
  EXPECT_NEAR(*p.target.docking_axis, -std::numbers::pi / 4.0, 1e-15);
  EXPECT_NEAR(p.target.axis_tolerance, std::numbers::pi / 2.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.chain.links[1].radius, 0.0);  // default
  EXPECT_DOUBLE_EQ(*p.joints.servo.kd, 1.0);
  EXPECT_TRUE(std::isinf(p.target.mass));
  // Clockwise triangle in the text, counter-clockwise in memory.
  const auto& v = p.obstacles[1].polygon.vertices;
  ASSERT_EQ(v.size(), 3u);
  EXPECT_GT((v[1] - v[0]).x() * (v[2] - v[0]).y() - (v[1] - v[0]).y() * (v[2] - v[0]).x(), 0.0);
  EXPECT_NO_THROW(validate(p));
}

TEST(ProblemParse, OptionalSpellings) {
  for (const char* inf : {"inf", ".inf", "+.inf", "Inf", ".INF"}) {
    EXPECT_TRUE(std::isinf(parseProblem(edit("mass: inf", std::string("mass: ") + inf), "x").target.mass)) << inf;
  }
  EXPECT_DOUBLE_EQ(parseProblem(edit("mass: inf", "mass: 250"), "x").target.mass, 250.0);
  const DockingProblem p = parseProblem(
      edit("mode: rate", "mode: position",
           edit("objective: time", "objective: impact", edit("seed: 1", "seed: 18446744073709551615"))),
      "x");
  EXPECT_EQ(p.joints.servo.mode, ServoSpec::Mode::Position);
  EXPECT_EQ(p.planning.objective, PlanningSpec::Objective::Impact);
  EXPECT_EQ(p.control.noise.seed, std::numeric_limits<std::uint64_t>::max());
  // An empty optional section is the same as an absent one.
  EXPECT_TRUE(parseProblem(edit(kObstacles, "obstacles:\n"), "x").obstacles.empty());
}

// ---------------------------------------------------------------------------------------------
// One test per rule
// ---------------------------------------------------------------------------------------------

TEST(ProblemRules, MissingRequiredField) {
  const ProblemError e = expectError(edit("  speed: 0.03\n", ""), "control.speed");
  EXPECT_EQ(e.reason(), "missing required field");
  expectError(edit("name: inline\n", ""), "name");
  expectError(edit("  position: [0.55, 0.0]\n", ""), "target.position");
  expectError(edit("mass: 1.0, ", ""), "structure.links[1].mass");
  expectError(edit("    max_accel: 0.2\n", ""), "structure.joints.max_accel");
  expectError(edit("{circle: {center: [0.0, 0.8], radius: 0.1}}", "{circle: {radius: 0.1}}"),
              "obstacles[0].circle.center");
}

TEST(ProblemRules, MissingSection) {
  const std::string no_initial = edit("initial:\n  joints_deg: [-120, 120, -120]\n  base_attitude_deg: 0\n", "");
  expectError(no_initial, "initial");
  expectError(edit("max_rate: 0.5", "max_rate:"), "structure.joints.max_rate");  // null = missing
}

TEST(ProblemRules, UnknownKeyWithFullPath) {
  const ProblemError e =
      expectError(edit("com_from_a: 0.5}\n    - {length: 0.3, mass: 1.1",
                       "com_from_a: 0.5, colour: red}\n    - {length: 0.3, mass: 1.1"),
                  "structure.links[1].colour");
  EXPECT_EQ(e.reason().rfind("unknown key", 0), 0u);
  EXPECT_NE(e.reason().find("line 5"), std::string::npos) << e.reason();
  expectError(kValid + "extra: 1\n", "extra");
  expectError(edit("kd: 1}", "kd: 1, ki: 3}"), "structure.joints.servo.ki");
  expectError(edit("seed: 1}", "seed: 1, mean: 0}"), "control.noise.mean");
  expectError(edit("{circle: {center", "{square: {center"), "obstacles[0].square");
  expectError(edit("clearance: 0.01}", "clearance: 0.01, solver: ipopt}"), "planning.solver");
}

TEST(ProblemRules, DuplicateKey) { expectError(edit("  speed: 0.03\n", "  speed: 0.03\n  speed: 0.04\n"), "control.speed"); }

TEST(ProblemRules, WrongTypeStringForNumber) {
  const ProblemError e = expectError(edit("mass: 1.2, inertia: 0.027", "mass: heavy, inertia: 0.027"),
                                     "structure.links[0].mass");
  EXPECT_NE(e.reason().find("expected a number"), std::string::npos);
  expectError(edit("mass: 1.2, inertia: 0.027", "mass: \"1.2\", inertia: 0.027"), "structure.links[0].mass");
  expectError(edit("mass: 1.2, inertia: 0.027", "mass: !!str 1.2, inertia: 0.027"), "structure.links[0].mass");
  EXPECT_NO_THROW(parseProblem(edit("mass: 1.2, inertia: 0.027", "mass: !!float 1.2, inertia: 0.027"), "x"));
  expectError(edit("max_rate: 0.5", "max_rate: true"), "structure.joints.max_rate");
  expectError(edit("max_rate: 0.5", "max_rate: 0.5rad"), "structure.joints.max_rate");
  expectError(edit("joints_deg: [-120, 120, -120]", "joints_deg: [-120, up, -120]"), "initial.joints_deg[1]");
  expectError(edit("name: inline", "name: [a, b]"), "name");
}

TEST(ProblemRules, WrongTypeScalarForList) {
  expectError(edit("joints_deg: [-120, 120, -120]", "joints_deg: -120"), "initial.joints_deg");
  expectError(edit("position: [0.55, 0.0]", "position: 0.55"), "target.position");
  expectError(edit(kLinks, "  links: 4\n"), "structure.links");
  expectError(edit("noise: {std: 0.0, seed: 1}", "noise: 0.0"), "control.noise");
  expectError(edit("speed: 0.03", "speed: [0.03]"), "control.speed");
}

TEST(ProblemRules, WrongListLength) {
  expectError(edit("position: [0.55, 0.0]", "position: [0.55, 0.0, 0.0]"), "target.position");
  expectError(edit("limits_deg: [-170, 170]", "limits_deg: [170]"), "structure.joints.limits_deg");
}

TEST(ProblemRules, NegativeMass) {
  const ProblemError e = expectError(edit("mass: 1.1", "mass: -1"), "structure.links[2].mass");
  EXPECT_NE(e.reason().find("> 0"), std::string::npos);
}

TEST(ProblemRules, ZeroLength) {
  expectError(edit("{length: 0.3, mass: 1.2, inertia: 0.027", "{length: 0, mass: 1.2, inertia: 0.027"),
              "structure.links[0].length");
}

TEST(ProblemRules, ZeroInertia) { expectError(edit("inertia: 0.025", "inertia: 0"), "structure.links[2].inertia"); }

TEST(ProblemRules, ComFromAOutOfRange) {
  expectError(edit("com_from_a: 0.57", "com_from_a: 1.2"), "structure.links[3].com_from_a");
  expectError(edit("com_from_a: 0.41", "com_from_a: -0.1"), "structure.links[0].com_from_a");
}

TEST(ProblemRules, NegativeRadius) { expectError(edit("radius: 0.02", "radius: -0.01"), "structure.links[0].radius"); }

TEST(ProblemRules, TooFewLinks) {
  const std::string one_link = edit(
      "    - {length: 0.3, mass: 1.0, inertia: 0.023, com_from_a: 0.5}\n"
      "    - {length: 0.3, mass: 1.1, inertia: 0.025, com_from_a: 0.5}\n"
      "    - {length: 0.3, mass: 1.2, inertia: 0.026, com_from_a: 0.57}\n",
      "");
  expectError(edit("joints_deg: [-120, 120, -120]", "joints_deg: []", one_link), "structure.links");
  expectError(edit(kLinks, "  links: []\n"), "structure.links");
}

TEST(ProblemRules, WrongJointCount) {
  const ProblemError e = expectError(edit("joints_deg: [-120, 120, -120]", "joints_deg: [-120, 120]"),
                                     "initial.joints_deg");
  EXPECT_NE(e.reason().find("expected 3"), std::string::npos) << e.reason();
}

TEST(ProblemRules, JointOutsideLimits) {
  expectError(edit("joints_deg: [-120, 120, -120]", "joints_deg: [-120, 175, -120]"), "initial.joints_deg[1]");
  // Exactly at a limit is inside.
  EXPECT_NO_THROW(parseProblem(edit("joints_deg: [-120, 120, -120]", "joints_deg: [-170, 170, -120]"), "x"));
}

TEST(ProblemRules, LimitsMinNotBelowMax) {
  expectError(edit("limits_deg: [-170, 170]", "limits_deg: [170, -170]"), "structure.joints.limits_deg");
  expectError(edit("limits_deg: [-170, 170]", "limits_deg: [10, 10]"), "structure.joints.limits_deg");
}

TEST(ProblemRules, LimitsWithin180) {
  expectError(edit("limits_deg: [-170, 170]", "limits_deg: [-170, 190]"), "structure.joints.limits_deg[1]");
  expectError(edit("limits_deg: [-170, 170]", "limits_deg: [-181, 170]"), "structure.joints.limits_deg[0]");
  EXPECT_NO_THROW(parseProblem(edit("limits_deg: [-170, 170]", "limits_deg: [-180, 180]"), "x"));
}

TEST(ProblemRules, NonFiniteNumber) {
  const ProblemError e = expectError(edit("{length: 0.3, mass: 1.2, inertia: 0.027", "{length: .nan, mass: 1.2, inertia: 0.027"),
                                     "structure.links[0].length");
  EXPECT_NE(e.reason().find("finite"), std::string::npos) << e.reason();
  expectError(edit("speed: 0.03", "speed: .inf"), "control.speed");
  expectError(edit("position: [0.55, 0.0]", "position: [nan, 0.0]"), "target.position[0]");
  expectError(edit("base_attitude_deg: 0", "base_attitude_deg: -inf"), "initial.base_attitude_deg");
  expectError(edit("clearance: 0.01", "clearance: 1e999"), "planning.clearance");
  expectError(edit("[-0.7, -0.3]", "[-0.7, .inf]"), "obstacles[1].polygon[2][1]");
}

TEST(ProblemRules, JointRatesAndServo) {
  expectError(edit("max_rate: 0.5", "max_rate: 0"), "structure.joints.max_rate");
  expectError(edit("max_accel: 0.2", "max_accel: -0.2"), "structure.joints.max_accel");
  expectError(edit("max_torque: 2.0", "max_torque: 0"), "structure.joints.max_torque");
  expectError(edit("kp: 50", "kp: -5"), "structure.joints.servo.kp");
  expectError(edit("kd: 1", "kd: 0"), "structure.joints.servo.kd");
  const ProblemError e = expectError(edit("mode: rate", "mode: torque"), "structure.joints.servo.mode");
  EXPECT_NE(e.reason().find("rate, position"), std::string::npos);
}

TEST(ProblemRules, BadObjectiveEnum) {
  const ProblemError e = expectError(edit("objective: time", "objective: fastest"), "planning.objective");
  EXPECT_NE(e.reason().find("time, impact"), std::string::npos) << e.reason();
  expectError(edit("objective: time", "objective: Time"), "planning.objective");  // exact spelling
}

TEST(ProblemRules, PlanningValues) {
  expectError(edit("time_limit: 60", "time_limit: 0"), "planning.time_limit");
  expectError(edit("clearance: 0.01", "clearance: -0.01"), "planning.clearance");
}

TEST(ProblemRules, NonConvexPolygon) {
  const std::string yaml = edit("{polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}",
                                "{polygon: [[0, 0], [1, 0], [1, 1], [0.5, 0.2], [0, 1]]}");
  const ProblemError e = expectError(yaml, "obstacles[1].polygon");
  EXPECT_NE(e.reason().find("convex"), std::string::npos) << e.reason();
  EXPECT_NE(e.reason().find("vertex 3"), std::string::npos) << e.reason();
  // Clockwise in the file: the message still counts the file's vertices.
  const ProblemError cw = expectError(edit("{polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}",
                                           "{polygon: [[0, 1], [0.5, 0.2], [1, 1], [1, 0], [0, 0]]}"),
                                      "obstacles[1].polygon");
  EXPECT_NE(cw.reason().find("vertex 1"), std::string::npos) << cw.reason();
  // A pentagram turns the same way at every vertex but winds twice.
  expectError(edit("{polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}",
                   "{polygon: [[1, 0], [-0.809, 0.588], [0.309, -0.951], [0.309, 0.951], [-0.809, -0.588]]}"),
              "obstacles[1].polygon");
}

TEST(ProblemRules, DegeneratePolygon) {
  const std::string tri = "{polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}";
  expectError(edit(tri, "{polygon: [[0, 0], [1, 0], [2, 0]]}"), "obstacles[1].polygon");
  expectError(edit(tri, "{polygon: [[0, 0], [1, 0], [1, 0], [0, 1]]}"), "obstacles[1].polygon");
  expectError(edit(tri, "{polygon: [[0, 0], [1, 0]]}"), "obstacles[1].polygon");
  expectError(edit(tri, "{polygon: [[0, 0], [1, 0], [2, 0], [1, 1]]}"), "obstacles[1].polygon");  // collinear
  expectError(edit(tri, "{polygon: [[0, 0], [1, 0, 3], [1, 1]]}"), "obstacles[1].polygon[1]");
}

TEST(ProblemRules, ObstacleKind) {
  const std::string circle = "{circle: {center: [0.0, 0.8], radius: 0.1}}";
  expectError(edit(circle, "{circle: {center: [0.0, 0.8], radius: 0.1}, polygon: [[0, 0], [1, 0], [0, 1]]}"),
              "obstacles[0]");
  expectError(edit(circle, "{}"), "obstacles[0]");
  expectError(edit(circle, "[0.0, 0.8, 0.1]"), "obstacles[0]");
  expectError(edit(kObstacles, "obstacles: {a: 1}\n"), "obstacles");
}

TEST(ProblemRules, BadObstacleRadius) {
  expectError(edit("radius: 0.1}}", "radius: 0}}"), "obstacles[0].circle.radius");
  expectError(edit("radius: 0.1}}", "radius: -1}}"), "obstacles[0].circle.radius");
  expectError(edit("center: [0.0, 0.8]", "center: [0.0]"), "obstacles[0].circle.center");
}

TEST(ProblemRules, BadCaptureWindow) {
  expectError(edit("capture_speed: [0.005, 0.03]", "capture_speed: [0.03, 0.005]"), "target.capture_speed");
  expectError(edit("capture_speed: [0.005, 0.03]", "capture_speed: [0.01, 0.01]"), "target.capture_speed");
  expectError(edit("capture_speed: [0.005, 0.03]", "capture_speed: [-0.005, 0.03]"), "target.capture_speed[0]");
  expectError(edit("capture_speed: [0.005, 0.03]", "capture_speed: [0.005, .inf]"), "target.capture_speed[1]");
  EXPECT_NO_THROW(parseProblem(edit("capture_speed: [0.005, 0.03]", "capture_speed: [0, 0.03]"), "x"));
}

TEST(ProblemRules, TargetValues) {
  expectError(edit("axis_tolerance_deg: 5", "axis_tolerance_deg: 0"), "target.axis_tolerance_deg");
  expectError(edit("axis_tolerance_deg: 5", "axis_tolerance_deg: 95"), "target.axis_tolerance_deg");
  expectError(edit("max_tangential_speed: 0.005", "max_tangential_speed: -0.001"), "target.max_tangential_speed");
  expectError(edit("mass: inf", "mass: 0"), "target.mass");
  expectError(edit("mass: inf", "mass: -inf"), "target.mass");
  expectError(edit("mass: inf", "mass: .nan"), "target.mass");
  expectError(edit("velocity: [0, 0]", "velocity: [0, .nan]"), "target.velocity[1]");
  expectError(edit("docking_axis_deg: 0", "docking_axis_deg: .inf"), "target.docking_axis_deg");
}

TEST(ProblemRules, ControlValues) {
  expectError(edit("sampling_time: 0.4", "sampling_time: 0"), "control.sampling_time");
  expectError(edit("capture_tolerance: 0.005", "capture_tolerance: -0.005"), "control.capture_tolerance");
  expectError(edit("  time_limit: 120", "  time_limit: 0"), "control.time_limit");
}

TEST(ProblemRules, NegativeNoiseStd) { expectError(edit("std: 0.0", "std: -0.1"), "control.noise.std"); }

TEST(ProblemRules, BadNoiseSeed) {
  expectError(edit("seed: 1", "seed: -1"), "control.noise.seed");
  expectError(edit("seed: 1", "seed: 1.5"), "control.noise.seed");
  expectError(edit("seed: 1", "seed: 18446744073709551616"), "control.noise.seed");
  expectError(edit("seed: 1", "seed: \"7\""), "control.noise.seed");
}

TEST(ProblemRules, EmptyName) { expectError(edit("name: inline", "name: \"\""), "name"); }

TEST(ProblemRules, NameIsACsvCell) {  // a cell of results.csv and runs.csv: no comma, quote or line break
  expectError(edit("name: inline", "name: \"a,b\""), "name");
  expectError(edit("name: inline", "name: 'say \"hi\"'"), "name");
  expectError(edit("name: inline", "name: \"a\\nb\""), "name");
  EXPECT_NO_THROW(parseProblem(edit("name: inline", "name: \"a b-c_d (1)\""), "x"));
}

TEST(ProblemRules, YamlSyntaxError) {
  const ProblemError e = expectError(edit("position: [0.55, 0.0]", "position: [0.55, 0.0"), "yaml");
  EXPECT_NE(e.reason().find("line "), std::string::npos) << e.reason();
  EXPECT_NE(e.reason().find("column "), std::string::npos) << e.reason();
  expectError("name: a\n  bad indentation: [\n", "yaml");
}

TEST(ProblemRules, DocumentShape) {
  expectError("", "yaml");
  expectError("# only a comment\n", "yaml");
  expectError("- a\n- b\n", "yaml");
  expectError(kValid + "---\nname: second\n", "yaml");
  expectError(kValid + "---\n", "yaml");
}

TEST(ProblemRules, InputsThatHangYamlCppLoadAll) {
  // yaml-cpp 0.7's LoadAll never returns on these (tests/fuzz/regressions/): the loader must not use it.
  for (const char* text : {",z", ",", ",\n", "\n,\n    "}) expectError(text, "yaml");
}

TEST(ProblemRules, UnreadableFile) {
  const std::string path = kDir + "/does_not_exist.yaml";
  try {
    loadProblem(path);
    ADD_FAILURE() << "loaded a missing file";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "<file>");
    EXPECT_EQ(e.file(), path);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": <file>: ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  try {
    loadProblem(kDir);
    ADD_FAILURE() << "loaded a directory";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "<file>");
    EXPECT_NE(e.reason().find("directory"), std::string::npos);
  }
}

TEST(ProblemRules, FileErrorsNameTheFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "symdock_test_problem_bad.yaml";
  {
    std::ofstream out(path);
    out << edit("mass: 1.1", "mass: -1");
  }
  try {
    loadProblem(path.string());
    ADD_FAILURE() << "accepted a negative mass";
  } catch (const ProblemError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), "structure.links[2].mass");
    EXPECT_EQ(what.rfind(path.string() + ": structure.links[2].mass: ", 0), 0u) << what;
    EXPECT_NE(what.find("line 6"), std::string::npos) << what;  // where the value is
  }
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------------------------------------
// validate() on problems built in code: the same rules, the same paths
// ---------------------------------------------------------------------------------------------

TEST(ProblemValidate, ProblemBuiltInCode) {
  const DockingProblem good = loadProblem(kDir + "/matunaga_four_link.yaml");
  EXPECT_NO_THROW(validate(good));

  DockingProblem p = good;
  p.chain.links[2].mass = -1.0;
  expectValidateError(p, "structure.links[2].mass");
  p = good;
  p.chain.links[1].com_from_a = std::numeric_limits<double>::quiet_NaN();
  expectValidateError(p, "structure.links[1].com_from_a");
  p = good;
  p.initial.joints.resize(2);
  expectValidateError(p, "initial.joints_deg");
  p = good;
  p.initial.joints(2) = 3.0;
  expectValidateError(p, "initial.joints_deg[2]");
  p = good;
  p.joints.limit_max = 3.2;  // > pi
  expectValidateError(p, "structure.joints.limits_deg[1]");
  p = good;
  p.joints.limit_max = std::numbers::pi;  // exactly 180 deg is allowed
  p.joints.limit_min = -std::numbers::pi;
  EXPECT_NO_THROW(validate(p));
  p = good;
  p.control.noise.std = -1.0;
  expectValidateError(p, "control.noise.std");
  p = good;
  p.target.capture_speed_min = 0.05;
  expectValidateError(p, "target.capture_speed");
  p = good;
  p.name.clear();
  expectValidateError(p, "name");

  Obstacle square;
  square.kind = Obstacle::Kind::Polygon;
  square.polygon.vertices = {Vec2(0, 0), Vec2(0, 1), Vec2(1, 1), Vec2(1, 0)};  // clockwise
  p = good;
  p.obstacles.push_back(square);
  expectValidateError(p, "obstacles[0].polygon");
  std::reverse(p.obstacles[0].polygon.vertices.begin(), p.obstacles[0].polygon.vertices.end());
  EXPECT_NO_THROW(validate(p));
  Obstacle circle;
  circle.circle.radius = 0.0;
  p.obstacles.push_back(circle);
  expectValidateError(p, "obstacles[1].circle.radius");
}

TEST(ProblemValidate, MessagesNameTheSourceOrAPlaceholder) {
  DockingProblem p = loadProblem(kDir + "/matunaga_four_link.yaml");
  p.control.speed = 0.0;
  try {
    validate(p);
    ADD_FAILURE();
  } catch (const ProblemError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(kDir + "/matunaga_four_link.yaml: control.speed: ", 0), 0u) << e.what();
  }
  p.source.clear();
  try {
    validate(p);
    ADD_FAILURE();
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.file(), "<problem>");
    EXPECT_EQ(std::string(e.what()), "<problem>: control.speed: must be > 0, got 0");
  }
}

// ---------------------------------------------------------------------------------------------
// Plausible ranges (problem.hpp, namespace plausible): each limit passes, just outside fails
// ---------------------------------------------------------------------------------------------

DockingProblem inlineProblem() { return parseProblem(kValid, "inline.yaml"); }
/// The same without servo gains: their range scales with the chain's inertia (tested separately).
DockingProblem inlineProblemDefaultServo() {
  DockingProblem p = inlineProblem();
  p.joints.servo.kp.reset();
  p.joints.servo.kd.reset();
  return p;
}

/// A value slightly beyond a limit: away from zero for an upper limit, towards it for a lower one.
double above(double v) { return v + 0.01 * std::abs(v); }
double below(double v) { return v - 0.01 * std::abs(v); }

enum class Limits { Both, MaxOnly };

/// Applies `set` to a copy of `base` with each end of `range` (accepted) and just beyond it
/// (rejected on `field`). MaxOnly: range.min is only a valid value, not a limit. A lower limit 0 is
/// the sign rule's, tested with the other rules above.
template <class Setter>
void expectRange(const DockingProblem& base, const Range& range, const std::string& field, Setter set,
                 Limits limits = Limits::Both) {
  for (const double ok : {range.min, range.max}) {
    DockingProblem p = base;
    set(p, ok);
    EXPECT_NO_THROW(validate(p)) << field << " = " << ok;
  }
  std::vector<double> bad = {above(range.max)};
  if (limits == Limits::Both && range.min != 0.0) bad.push_back(below(range.min));
  for (const double v : bad) {
    DockingProblem p = base;
    set(p, v);
    expectValidateError(p, field);
  }
}

/// Link i with length l, mass m, a rod's inertia m l^2 / 12 and no capsule radius.
void setLink(DockingProblem& p, std::size_t i, double l, double m) {
  Link& k = p.chain.links[i];
  k.length = l;
  k.mass = m;
  k.inertia = m * l * l / 12.0;
  k.radius = 0.0;
}

TEST(ProblemRanges, TheShippedProblemsAreWellInside) {
  for (const char* f : {"matunaga_four_link.yaml", "five_link_odd.yaml", "homogeneous_12_link.yaml", "chain_41_link.yaml",
                        "obstacles_12_link.yaml", "blocked_four_link.yaml"}) {
    EXPECT_NO_THROW(loadProblem(kDir + "/" + f)) << f;
  }
}

TEST(ProblemRanges, NumberOfLinksHasNoUpperLimit) {
  // The ranges reject implausible physics, not size: a 1,001-link chain parses and validates
  // (each command bounds its own cost, docs/commands.md "Budgets").
  const DockingProblem file = parseProblem(testing::chainProblemYaml(1001), "chain_1001.yaml");
  EXPECT_EQ(file.chain.numLinks(), 1001);
  EXPECT_EQ(file.initial.joints.size(), 1000);
  EXPECT_NEAR(file.chain.totalLength(), 50.05, 1e-9);
  EXPECT_NEAR(file.initial.joints(999), -0.24 * kDegToRad, 1e-15);
  EXPECT_NO_THROW(validate(file));
  // The same in memory, with the inline problem's joints, servo and obstacles; the total bend
  // stays 1 rad as for the shorter chains.
  DockingProblem p = inlineProblemDefaultServo();
  p.chain.links.assign(1001, Link{0.3, 1.0, 0.0075, 0.5, 0.0});
  p.initial.joints = VecX::Constant(1000, 0.001);
  EXPECT_NO_THROW(validate(p));
  // The lower end is structural: a chain needs a joint.
  p.chain.links.assign(static_cast<std::size_t>(plausible::kMinLinks - 1), Link{0.3, 1.0, 0.0075, 0.5, 0.0});
  p.initial.joints = VecX(0);
  expectValidateError(p, "structure.links");
}

TEST(ProblemRanges, LinkLengthAndMass) {
  const DockingProblem base = inlineProblemDefaultServo();
  expectRange(base, plausible::kLinkLength, "structure.links[1].length", [](DockingProblem& p, double l) {
    setLink(p, 1, l, 1.0);
  });
  // Every link at once (the mass ratio stays 1; the target stays within 100 L).
  expectRange(base, plausible::kLinkMass, "structure.links[0].mass", [](DockingProblem& p, double m) {
    for (std::size_t i = 0; i < 4; ++i) setLink(p, i, 0.3, m);
  });
  const ProblemError e = expectError(edit("{length: 0.3, mass: 1.0", "{length: 2000, mass: 1.0"), "structure.links[1].length");
  EXPECT_NE(e.reason().find("[0.001, 1000] m"), std::string::npos) << e.reason();
}

TEST(ProblemRanges, MassRatio) {
  const DockingProblem base = inlineProblemDefaultServo();
  const Range ratio{0.0, plausible::kMaxMassRatio};  // heaviest / lightest
  for (const double r : {ratio.max, above(ratio.max)}) {
    DockingProblem p = base;
    for (std::size_t i = 0; i < 4; ++i) setLink(p, i, 0.3, 1.0);
    setLink(p, 2, 0.3, r);
    if (r <= ratio.max) {
      EXPECT_NO_THROW(validate(p));
    } else {
      expectValidateError(p, "structure.links[2].mass");
    }
  }
}

TEST(ProblemRanges, InertiaAndRadiusRelativeToTheLink) {
  const DockingProblem base = inlineProblem();
  const Link& k = base.chain.links[2];
  const double ml2 = k.mass * k.length * k.length;
  expectRange(base, Range{plausible::kInertiaRatio.min * ml2, plausible::kInertiaRatio.max * ml2},
              "structure.links[2].inertia", [](DockingProblem& p, double I) { p.chain.links[2].inertia = I; });
  expectRange(base, Range{0.0, plausible::kRadiusRatio.max * k.length}, "structure.links[2].radius",
              [](DockingProblem& p, double r) { p.chain.links[2].radius = r; });
}

TEST(ProblemRanges, JointRatesAccelerationsTorques) {
  const DockingProblem base = inlineProblem();
  expectRange(base, plausible::kJointRate, "structure.joints.max_rate",
              [](DockingProblem& p, double v) { p.joints.max_rate = v; });
  expectRange(base, plausible::kJointAccel, "structure.joints.max_accel",
              [](DockingProblem& p, double v) { p.joints.max_accel = v; });
  expectRange(base, plausible::kJointTorque, "structure.joints.max_torque",
              [](DockingProblem& p, double v) { p.joints.max_torque = v; });
  expectError(edit("max_rate: 0.5", "max_rate: 1e300"), "structure.joints.max_rate");
}

TEST(ProblemRanges, ServoGainsAsTimeConstants) {
  const DockingProblem base = inlineProblem();
  // The inertia scale is the dynamics' (trace of H).
  const double J = servoInertiaScale(base.chain);
  EXPECT_NEAR(J, FloatingChain(base.chain).inertia_scale, 1e-12 * J);
  const DockingProblem chain41 = loadProblem(kDir + "/chain_41_link.yaml");
  EXPECT_NEAR(servoInertiaScale(chain41.chain), FloatingChain(chain41.chain).inertia_scale,
              1e-12 * FloatingChain(chain41.chain).inertia_scale);
  const Range tau = plausible::kServoTimeConstant;
  expectRange(base, Range{J / tau.max, J / tau.min}, "structure.joints.servo.kp",
              [](DockingProblem& p, double v) { p.joints.servo.kp = v; });
  expectRange(base, Range{2.0 * J / tau.max, 2.0 * J / tau.min}, "structure.joints.servo.kd",
              [](DockingProblem& p, double v) { p.joints.servo.kd = v; });
  DockingProblem position = base;
  position.joints.servo.mode = ServoSpec::Mode::Position;
  expectRange(position, Range{J / (tau.max * tau.max), J / (tau.min * tau.min)}, "structure.joints.servo.kp",
              [](DockingProblem& p, double v) { p.joints.servo.kp = v; });
  const ProblemError e = expectError(edit("kp: 50", "kp: 1e12"), "structure.joints.servo.kp");
  EXPECT_NE(e.reason().find("time constant"), std::string::npos) << e.reason();
}

TEST(ProblemRanges, Attitudes) {
  const DockingProblem base = inlineProblem();
  const Range turn{plausible::kAttitudeDeg.min * kDegToRad, plausible::kAttitudeDeg.max * kDegToRad};
  expectRange(base, turn, "initial.base_attitude_deg", [](DockingProblem& p, double v) { p.initial.base_attitude = v; });
  expectRange(base, turn, "target.docking_axis_deg", [](DockingProblem& p, double v) { p.target.docking_axis = v; });
  expectError(edit("docking_axis_deg: 0", "docking_axis_deg: 1e300"), "target.docking_axis_deg");
  EXPECT_NO_THROW(parseProblem(edit("base_attitude_deg: 0", "base_attitude_deg: -360"), "x"));
}

TEST(ProblemRanges, PositionsWithinAHundredStructureLengths) {
  const DockingProblem base = inlineProblem();
  const double far = plausible::kMaxPositionLengths * base.chain.totalLength();
  const Range span{-far, far};
  expectRange(base, span, "target.position[0]", [](DockingProblem& p, double v) { p.target.position.x() = v; });
  expectRange(base, span, "target.position[1]", [](DockingProblem& p, double v) { p.target.position.y() = v; });
  expectRange(base, span, "obstacles[0].circle.center[1]",
              [](DockingProblem& p, double v) { p.obstacles[0].circle.center.y() = v; });
  expectRange(
      base, Range{0.1, far}, "obstacles[0].circle.radius",
      [](DockingProblem& p, double v) { p.obstacles[0].circle.radius = v; }, Limits::MaxOnly);
  expectRange(
      base, Range{0.0, far}, "obstacles[1].polygon[2][0]",
      [](DockingProblem& p, double v) {
        p.obstacles[1].polygon.vertices = {Vec2(-0.9, -0.5), Vec2(-0.7, -0.5), Vec2(v, -0.3)};  // counter-clockwise
      },
      Limits::MaxOnly);
  // The issue's example: a target at (1e300, 0).
  const ProblemError e = expectError(edit("position: [0.55, 0.0]", "position: [1e300, 0.0]"), "target.position[0]");
  EXPECT_NE(e.reason().find("total length"), std::string::npos) << e.reason();
  expectError(edit("center: [0.0, 0.8]", "center: [0.0, -1e6]"), "obstacles[0].circle.center[1]");
}

TEST(ProblemRanges, Speeds) {
  const DockingProblem base = inlineProblem();
  const Range speed{0.0, plausible::kMaxSpeed};
  expectRange(base, plausible::kControlSpeed, "control.speed", [](DockingProblem& p, double v) { p.control.speed = v; });
  expectRange(
      base, Range{0.04, plausible::kMaxSpeed}, "target.capture_speed[1]",
      [](DockingProblem& p, double v) { p.target.capture_speed_max = v; }, Limits::MaxOnly);
  expectRange(base, speed, "target.max_tangential_speed",
              [](DockingProblem& p, double v) { p.target.max_tangential_speed = v; });
  DockingProblem p = base;
  p.target.capture_speed_min = above(plausible::kMaxSpeed);
  expectValidateError(p, "target.capture_speed[0]");
  // |velocity| <= kMaxSpeed: (6, 8) m/s is exactly 10 m/s.
  p = base;
  p.target.velocity = Vec2(6.0, 8.0);
  EXPECT_NO_THROW(validate(p));
  p.target.velocity = Vec2(6.0, 8.01);
  expectValidateError(p, "target.velocity");
  expectError(edit("speed: 0.03", "speed: 1e-300"), "control.speed");
}

TEST(ProblemRanges, TargetMass) {
  const DockingProblem base = inlineProblem();
  expectRange(base, plausible::kTargetMass, "target.mass", [](DockingProblem& p, double v) { p.target.mass = v; });
  EXPECT_NO_THROW(parseProblem(edit("mass: inf", "mass: .inf"), "x"));
}

TEST(ProblemRanges, SamplingAndTimeLimits) {
  const DockingProblem base = inlineProblem();  // time_limit 120 s: at most 1.2e5 samples at 1 ms
  expectRange(base, plausible::kSamplingTime, "control.sampling_time",
              [](DockingProblem& p, double v) { p.control.sampling_time = v; });
  expectRange(
      base, Range{1e-9, plausible::kMaxSamples * 0.4}, "control.time_limit",
      [](DockingProblem& p, double v) { p.control.time_limit = v; }, Limits::MaxOnly);
  // The issue's examples: 1e308 s (an overflowing step) and 1e-300 s (a loop of 1e302 samples).
  expectError(edit("sampling_time: 0.4", "sampling_time: 1e308"), "control.sampling_time");
  expectError(edit("sampling_time: 0.4", "sampling_time: 1e-300"), "control.sampling_time");
  const ProblemError e = expectError(edit("  time_limit: 120", "  time_limit: 1e7"), "control.time_limit");
  EXPECT_NE(e.reason().find("samples"), std::string::npos) << e.reason();
  // Longer chains: the same kMaxSamples samples (the cost of a long flight is the command's budget).
  const DockingProblem chain41 = loadProblem(kDir + "/chain_41_link.yaml");
  expectRange(
      chain41, Range{1.0, plausible::kMaxSamples * chain41.control.sampling_time}, "control.time_limit",
      [](DockingProblem& p, double v) { p.control.time_limit = v; }, Limits::MaxOnly);
  expectRange(
      chain41, Range{1.0, plausible::kMaxSamples * 0.001}, "planning.time_limit",
      [](DockingProblem& p, double v) {
        p.planning.time_limit = v;
        p.control.sampling_time = 0.001;  // 1e6 samples of 1 ms: 1000 s < 3600 s
      },
      Limits::MaxOnly);
}

TEST(ProblemRanges, PlanningTimeLimit) {
  const DockingProblem base = inlineProblem();
  expectRange(base, plausible::kPlanningTimeLimit, "planning.time_limit",
              [](DockingProblem& p, double v) { p.planning.time_limit = v; });
  DockingProblem fast = base;  // 1 kHz sampling: at most 1e6 samples = 1000 s of validation flight
  fast.control.sampling_time = plausible::kSamplingTime.min;
  expectRange(fast, Range{plausible::kPlanningTimeLimit.min, plausible::kMaxSamples * plausible::kSamplingTime.min},
              "planning.time_limit", [](DockingProblem& p, double v) { p.planning.time_limit = v; });
  expectError(edit("time_limit: 60", "time_limit: 0.005"), "planning.time_limit");
}

TEST(ProblemRanges, TolerancesNoiseClearanceRelativeToTheStructure) {
  const DockingProblem base = inlineProblem();
  const double L = base.chain.totalLength();
  expectRange(base, Range{plausible::kMinCaptureTolerance, L}, "control.capture_tolerance",
              [](DockingProblem& p, double v) { p.control.capture_tolerance = v; });
  expectRange(base, Range{0.0, L}, "control.noise.std", [](DockingProblem& p, double v) { p.control.noise.std = v; });
  expectRange(base, Range{0.0, L}, "planning.clearance", [](DockingProblem& p, double v) { p.planning.clearance = v; });
}

TEST(ProblemRanges, ObstacleAndVertexCounts) {
  const DockingProblem base = inlineProblem();
  Obstacle far;
  far.circle.center = Vec2(50.0, 50.0);
  far.circle.radius = 0.1;
  for (const std::size_t n : {plausible::kMaxObstacles, plausible::kMaxObstacles + 1}) {
    DockingProblem p = base;
    p.obstacles.assign(n, far);
    if (n <= plausible::kMaxObstacles) {
      EXPECT_NO_THROW(validate(p));
    } else {
      expectValidateError(p, "obstacles");
    }
  }
  for (const std::size_t m : {plausible::kMaxPolygonVertices, plausible::kMaxPolygonVertices + 1}) {
    DockingProblem p = base;
    std::vector<Vec2>& v = p.obstacles[1].polygon.vertices;
    v.clear();
    for (std::size_t k = 0; k < m; ++k) {
      const double a = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(m);
      v.push_back(Vec2(-5.0 + std::cos(a), std::sin(a)));
    }
    if (m <= plausible::kMaxPolygonVertices) {
      EXPECT_NO_THROW(validate(p));
    } else {
      expectValidateError(p, "obstacles[1].polygon");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Deadline (problems/deadline.hpp): the budgets of the commands
// ---------------------------------------------------------------------------------------------

TEST(Deadline, NoneNeverExpires) {
  const Deadline none;
  EXPECT_FALSE(none.limited());
  EXPECT_FALSE(none.expired());
  EXPECT_TRUE(std::isinf(none.remaining()));
  EXPECT_EQ(none.cap(5.0), 5.0);
  EXPECT_FALSE(Deadline(std::numeric_limits<double>::infinity()).limited());
}

TEST(Deadline, RejectsANonPositiveBudget) {
  for (const double s : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(Deadline{s}, std::invalid_argument) << s;
  }
}

TEST(Deadline, ExpiresAndCapsTheStageLimits) {
  const Deadline tiny(1e-9);
  while (!tiny.expired()) {
  }
  EXPECT_EQ(tiny.remaining(), 0.0);
  EXPECT_EQ(tiny.cap(5.0), 1e-9);  // a capped limit stays a valid (> 0) option
  const Deadline long_one(1e6);
  EXPECT_FALSE(long_one.expired());
  EXPECT_EQ(long_one.cap(5.0), 5.0);
  EXPECT_LE(long_one.cap(1e7), 1e6);
  EXPECT_GT(long_one.cap(1e7), 1e6 - 60.0);
}

TEST(Deadline, BudgetErrorNamesTheBudgetAndTheStage) {
  const Deadline d(0.25);
  const BudgetError e = budgetError(d, "the validation flight", 10.4);
  EXPECT_EQ(e.code(), kExitBudget);
  EXPECT_EQ(static_cast<int>(kExitBudget), 17);
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("the time budget of 0.25 s ended during the validation flight at t = 10.400 s, after ", 0), 0u)
      << what;
  EXPECT_EQ(what.find('\n'), std::string::npos);
  EXPECT_EQ(std::string(budgetError(d, "sampling").what()).rfind("the time budget of 0.25 s ended during sampling, after ", 0),
            0u);
}

TEST(Deadline, AStopFlagEndsItAsAnInterruptNotAsTheBudget) {
  std::atomic<bool> stop{false};
  const Deadline watched(&stop), budget(1e6, &stop);
  EXPECT_TRUE(watched.watched());
  EXPECT_FALSE(watched.limited());
  EXPECT_FALSE(watched.expired());
  EXPECT_FALSE(budget.expired());
  EXPECT_FALSE(Deadline().watched());
  stop.store(true);
  for (const Deadline* d : {&watched, &budget}) {
    EXPECT_TRUE(d->expired());
    EXPECT_TRUE(d->stopped());
    try {
      throwExpired(*d, "the validation flight", 10.4);
      FAIL() << "throwExpired returned";
    } catch (const InterruptedError& e) {
      EXPECT_EQ(e.code(), kExitInterrupted);
      EXPECT_EQ(std::string(e.what()).rfind("interrupted during the validation flight at t = 10.400 s, after ", 0), 0u)
          << e.what();
    }
  }
  // Without the flag, an expired budget is a BudgetError.
  const Deadline tiny(1e-9);
  while (!tiny.expired()) {
  }
  EXPECT_FALSE(tiny.stopped());
  EXPECT_THROW(throwExpired(tiny, "sampling"), BudgetError);
}

TEST(ExitCodes, TheTableIsInOrderWithOneNameEachAndTheKnownPythonClasses) {
  std::set<std::string> names;
  std::map<int, std::string> classes;
  for (const ExitCodeInfo& e : kExitCodes) {
    EXPECT_TRUE(names.insert(e.name).second) << e.name;
    EXPECT_NE(std::string(e.description), "") << e.code;
    EXPECT_EQ(std::string(e.description).find('\n'), std::string::npos);
    if (*e.python_class) classes[e.code] = e.python_class;
  }
  EXPECT_EQ(std::size(kExitCodes), static_cast<std::size_t>(kExitModule) + 1);  // 0 .. the last code
  // The Python module's classes (a contract, docs/python.md "Errors").
  const std::map<int, std::string> python = {{1, "InternalError"},   {2, "UsageError"},   {3, "ProblemError"},
                                             {4, "OutputError"},     {11, "SolverError"}, {12, "CorruptError"},
                                             {13, "LimitsError"},    {14, "ReplayError"}, {15, "InterruptedError"},
                                             {16, "ResumeError"},    {17, "BudgetError"}};
  EXPECT_EQ(classes, python);
  EXPECT_EQ(InterruptedError("x").code(), kExitInterrupted);
}

}  // namespace
}  // namespace symdock
