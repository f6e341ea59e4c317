// The sample table's time grid and columns (handoff/sample_table.hpp) and the limit check with its
// relative tolerance (handoff/limits.hpp).
#include "handoff_fixtures.hpp"

#include "handoff/limits.hpp"
#include "handoff/sample_table.hpp"

#include "kinematics/chain.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace symdock;

namespace {

struct Table1 : ::testing::Test {
  std::string bytes = readBytes(fx::table1Path(), kExitProblem);
  DockingProblem problem = parseProblem(bytes, fx::table1Path());
};

TEST_F(Table1, GridStartsAtZeroKeepsThePeriodAndEndsAtT) {
  for (const double T : {1.234, 1.0, 1.0 + 1e-12, 0.05}) {
    const PlanData data = fx::smoothPlan(problem, bytes, T);
    const SampleTable tab = sampleTable(problem, data, 50.0);
    const int rows = static_cast<int>(std::ceil(T * 50.0 - 1e-9)) + 1;
    ASSERT_EQ(tab.rows(), rows) << T;
    EXPECT_EQ(tab.cols(), 17);  // t + 3 joints x 4 + end A (2) + base attitude and rate
    EXPECT_EQ(tab.at(0, 0), 0.0);
    for (int r = 0; r + 1 < rows; ++r) EXPECT_EQ(tab.at(r, 0), r / 50.0) << T << " row " << r;
    EXPECT_EQ(tab.at(rows - 1, 0), T);  // the last sample at T exactly, at most one period after the one before
    EXPECT_GT(tab.at(rows - 1, 0) - tab.at(rows - 2, 0), 0.0);
    EXPECT_LE(tab.at(rows - 1, 0) - tab.at(rows - 2, 0), 1.0 / 50.0 * (1 + 1e-9));
  }
  // 10 Hz over T = 1: 11 rows, none repeated at T.
  const SampleTable ten = sampleTable(problem, fx::smoothPlan(problem, bytes, 1.0), 10.0);
  EXPECT_EQ(ten.rows(), 11);
  EXPECT_EQ(ten.at(10, 0), 1.0);
  EXPECT_EQ(ten.at(9, 0), 0.9);
}

TEST_F(Table1, ColumnsAreTheFullJointsTheirTorquesAndTheFlight) {
  const double T = 2.0;
  const PlanData data = fx::smoothPlan(problem, bytes, T);
  const SampleTable tab = sampleTable(problem, data, 50.0);
  const std::vector<Column> cols = tableColumns(3);
  ASSERT_EQ(tab.columns.size(), cols.size());
  EXPECT_EQ(tab.columns[1].name, "theta_1");
  EXPECT_EQ(tab.columns[4].unit, "rad/s");
  EXPECT_EQ(tab.columns[tab.colTorque(0)].name, "tau_1");
  EXPECT_EQ(tab.columns[tab.colEndA()].name, "end_a_x");
  EXPECT_EQ(tab.columns[tab.colBase() + 1].name, "base_rate");
  EXPECT_EQ(jointNames(2), (std::vector<std::string>{"joint_1", "joint_2"}));
  // Row 0 is the initial posture at rest; the mirrored joints are expanded (theta_3 = theta_1).
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(tab.at(0, tab.colTheta(j)), problem.initial.joints(j), 1e-12);
    EXPECT_EQ(tab.at(0, tab.colRate(j)), 0.0);
  }
  for (int r = 0; r < tab.rows(); ++r) EXPECT_EQ(tab.at(r, tab.colTheta(0)), tab.at(r, tab.colTheta(2)));
  // The smoothstep's rate at T/2 is 1.5 d / T on every joint.
  const int mid = tab.rows() / 2;
  ASSERT_EQ(tab.at(mid, 0), 1.0);
  EXPECT_NEAR(std::abs(tab.at(mid, tab.colRate(0))), 1.5 * 0.2 / T, 1e-12);
  // End A and psi_1 are the trace's (here the model's own plus the linear offset).
  const Vec2 offset(1e-4 * T, -2e-4 * T);
  EXPECT_NEAR(tab.at(tab.rows() - 1, tab.colEndA()), data.trace_end_a.back().x(), 1e-12);
  EXPECT_NEAR(tab.at(tab.rows() - 1, tab.colEndA() + 1), data.trace_end_a.back().y(), 1e-12);
  EXPECT_NEAR(tab.at(tab.rows() - 1, tab.colBase()), data.trace_base_attitude.back(), 1e-12);
  EXPECT_NEAR(tab.at(0, tab.colBase() + 1), 1e-3, 1e-12);  // at rest: the offset's slope only
  EXPECT_EQ(tab.crc(), crc32Doubles(tab.data));
}

TEST_F(Table1, AnotherChainsPlanIsAProblemError) {
  const PlanData data = fx::smoothPlan(problem, bytes, 1.0);
  const DockingProblem twelve = loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/homogeneous_12_link.yaml");
  try {
    (void)sampleTable(twelve, data, 50.0);  // N = 6 symmetric joints, the plan has 2
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitProblem);
  }
}

/// One row of one joint: t, theta, thetadot, thetaddot, tau, end A, base.
SampleTable oneJoint(double t, double theta, double rate, double accel, double tau) {
  SampleTable tab = emptyTable(1);
  tab.data = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, t, theta, rate, accel, tau, 0.0, 0.0, 0.0, 0.0};
  return tab;
}

TEST(HandoffLimits, JustInsideAndJustBeyondTheTolerance) {
  Limits l;
  l.position_min = -1.0;
  l.position_max = 2.0;
  l.rate = 0.5;
  l.accel = 0.2;
  l.torque = 3.0;
  const double in = 1 + 0.5 * kLimitTolerance, out = 1 + 2 * kLimitTolerance;
  EXPECT_FALSE(checkLimits(oneJoint(0.02, 2.0 * in, -0.5 * in, 0.2 * in, -3.0 * in), l));
  EXPECT_FALSE(checkLimits(oneJoint(0.02, -1.0 * in, 0.5, -0.2, 3.0), l));

  const auto rate = checkLimits(oneJoint(0.02, 0.0, -0.5 * out, 0.0, 0.0), l);
  ASSERT_TRUE(rate);
  EXPECT_NE(rate->find("joint_1 rate |thetadot| (max_rate) = 0.500000001 rad/s at t = 0.02 s"), std::string::npos) << *rate;
  EXPECT_NE(rate->find("beyond the limit 0.5 rad/s by 2e-09 relative"), std::string::npos) << *rate;
  EXPECT_NE(rate->find("1 sample value(s) beyond limits"), std::string::npos) << *rate;

  const auto low = checkLimits(oneJoint(0.02, -1.0 * out, 0.0, 0.0, 0.0), l);
  ASSERT_TRUE(low);
  EXPECT_NE(low->find("position (min limit)"), std::string::npos) << *low;
  const auto torque = checkLimits(oneJoint(0.02, 0.0, 0.0, 0.0, 3.0 * out), l);
  ASSERT_TRUE(torque);
  EXPECT_NE(torque->find("torque |tau| (max_torque)"), std::string::npos) << *torque;
  // Without a torque limit the torque is not checked; the worst of several violations is named.
  l.torque.reset();
  EXPECT_FALSE(checkLimits(oneJoint(0.02, 0.0, 0.0, 0.0, 1e9), l));
  const auto worst = checkLimits(oneJoint(0.02, 2.0 * out, 0.0, 0.2 * 1.5, 0.0), l);
  ASSERT_TRUE(worst);
  EXPECT_NE(worst->find("acceleration |thetaddot| (max_accel)"), std::string::npos) << *worst;
  EXPECT_NE(worst->find("2 sample value(s) beyond limits"), std::string::npos) << *worst;
}

TEST(HandoffLimits, JsonRoundTripAndMalformedIsCorrupt) {
  Limits l;
  l.position_min = -2.0;
  l.position_max = 2.0;
  l.rate = 0.5;
  l.accel = 0.2;
  const Json j = limitsJson(l);
  EXPECT_EQ(j.dump(), R"({"position":[-2.0,2.0],"rate":0.5,"acceleration":0.2,"torque":null,"relative_tolerance":1e-09})");
  const Limits back = limitsFromJson(j);
  EXPECT_EQ(back.position_min, -2.0);
  EXPECT_EQ(back.accel, 0.2);
  EXPECT_FALSE(back.torque);
  l.torque = 4.0;
  EXPECT_EQ(limitsFromJson(limitsJson(l)).torque, 4.0);
  EXPECT_THROW((void)limitsFromJson(Json{{"rate", 1.0}}), CorruptError);
  EXPECT_THROW((void)limitsFromJson(Json("x")), CorruptError);
}

TEST(HandoffLimits, OfTheProblem) {
  const DockingProblem p = loadProblem(fx::table1Path());
  const Limits l = limitsOf(p);
  EXPECT_EQ(l.rate, p.joints.max_rate);
  EXPECT_EQ(l.accel, p.joints.max_accel);
  EXPECT_EQ(l.position_min, p.joints.limit_min);
  EXPECT_EQ(l.position_max, p.joints.limit_max);
}

}  // namespace
