// The C flight tracker's building blocks and its input faults (docs/flight.md), compiled twice:
// test_flight (the double build) and test_flight_float (SDF_REAL=float). The references are the C++
// library: kinematics/symmetric_model.hpp, planner/trajectory.hpp, boost::crc_32_type.
#include "flight_support.hpp"

#include "handoff/flight_icd.hpp"

#include "chains.hpp"

#include <boost/crc.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <cstring>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

using namespace symdock;
using namespace symdock::flight_testing;

namespace {

double maxAbs(const VecX& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

VecX toVec(const sdf_real* v, int n) {
  VecX out(n);
  for (int i = 0; i < n; ++i) out(i) = static_cast<double>(v[i]);
  return out;
}

/// n - 1 full-joint rates of q (the expected command).
VecX full(const SymmetricModel& m, const VecX& q) {
  VecX theta(m.n_links - 1);
  fullJoints(m.n_links, q, theta);
  return theta;
}

}  // namespace

// ----------------------------------------------------------------------------------------- CRC
TEST(FlightCrc, CheckValueOfTheCatalogue) {
  const char* s = "123456789";
  EXPECT_EQ(sdf_crc32(0u, reinterpret_cast<const unsigned char*>(s), 9u), 0xCBF43926u);
  EXPECT_EQ(sdf_crc32(0u, nullptr, 0u), 0u);  // the empty message
}

TEST(FlightCrc, MatchesBoostAndChains) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t len : {1u, 2u, 3u, 7u, 8u, 15u, 16u, 63u, 64u, 255u, 1000u, 4099u}) {
    std::vector<unsigned char> buf(len);
    for (auto& b : buf) b = static_cast<unsigned char>(byte(rng));
    boost::crc_32_type ref;
    ref.process_bytes(buf.data(), buf.size());
    EXPECT_EQ(sdf_crc32(0u, buf.data(), buf.size()), ref.checksum()) << "length " << len;
    const std::size_t cut = len / 3;
    const std::uint32_t part = sdf_crc32(0u, buf.data(), cut);
    EXPECT_EQ(sdf_crc32(part, buf.data() + cut, len - cut), ref.checksum()) << "chained, length " << len;
  }
}

TEST(FlightCrc, PlanSerialisationMatchesTheBridge) {
  const SyntheticCase s = syntheticCase();
  OwnedPlan p(s.data);
  const FlightReal real = kFloat ? FlightReal::Float : FlightReal::Double;
  EXPECT_EQ(sdf_plan_header_crc(&p.plan), flightPlanHeaderCrc(s.data, real));
  EXPECT_EQ(sdf_plan_crc(&p.plan), flightPlanCrc(s.data, real));
  // The two builds' CRCs differ (the data differs in its bytes).
  EXPECT_NE(flightPlanCrc(s.data, FlightReal::Float), flightPlanCrc(s.data, FlightReal::Double));
}

// ------------------------------------------------------------------------- kinematics and J_v
// Random postures on random nearly symmetric chains, N = 1..6 and 50, even and odd.
class FlightKinematics : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(FlightKinematics, ForwardKinematicsJacobianAndSolveMatchTheSymmetricModel) {
  const auto [N, odd] = GetParam();
  const int n = 2 * N + odd;
  const SymmetricModel m = makeSymmetricModel(symdock::testing::randomChain(n, 100 + static_cast<std::uint64_t>(n), 0.02));
  OwnedModel om(m);
  SymmetricData d(m);
  std::mt19937_64 rng(static_cast<std::uint64_t>(n) * 31u);
  std::uniform_real_distribution<double> U(-std::numbers::pi, std::numbers::pi);
  const double l = m.total_length;
  // Rounding of an O(N) sum of terms up to l (positions, J_v), with a safety factor.
  const double tol = 16.0 * (N + 2) * kEps * l;
  std::vector<sdf_real> q(N), jx(N), jy(N), qd(N), theta(n - 1), qs(N);
  for (int trial = 0; trial < 40; ++trial) {
    VecX qv(N), thetav(n - 1);
    for (int j = 0; j < n - 1; ++j) thetav(j) = U(rng);
    for (int j = 0; j < n - 1; ++j) theta[j] = static_cast<sdf_real>(thetav(j));
    symmetricJoints(n, thetav, qv);
    sdf_symmetric_joints(&om.model, theta.data(), qs.data());
    for (int j = 0; j < N; ++j) ASSERT_NEAR(static_cast<double>(qs[j]), qv(j), 4 * kEps * std::numbers::pi);
    for (int j = 0; j < N; ++j) q[j] = static_cast<sdf_real>(qv(j));
    for (int j = 0; j < N; ++j) qv(j) = static_cast<double>(q[j]);  // the reference at the same (rounded) q
    computeJacobian(m, d, qv);
    sdf_real pa[2], c1, s1, pb[2];
    sdf_forward_kinematics(&om.model, q.data(), pa, jx.data(), jy.data(), &c1, &s1);
    sdf_forward_kinematics(&om.model, q.data(), pb, nullptr, nullptr, nullptr, nullptr);
    EXPECT_NEAR(pa[0], d.p_A.x(), tol);
    EXPECT_NEAR(pa[1], d.p_A.y(), tol);
    EXPECT_EQ(pa[0], pb[0]);
    EXPECT_EQ(pa[1], pb[1]);
    EXPECT_NEAR(c1, d.cos_phi(0), 4 * (N + 1) * kEps * 2 * std::numbers::pi);
    EXPECT_NEAR(s1, d.sin_phi(0), 4 * (N + 1) * kEps * 2 * std::numbers::pi);
    for (int i = 0; i < N; ++i) {
      EXPECT_NEAR(jx[i], d.J_v(0, i), tol) << "N " << N << " i " << i;
      EXPECT_NEAR(jy[i], d.J_v(1, i), tol) << "N " << N << " i " << i;
    }
    // sigma_min and the rate solve (undamped, damped, variable damping).
    const double smax = std::sqrt(d.J_v.row(0).squaredNorm() + d.J_v.row(1).squaredNorm());
    const double smin = planarSigmaMin(d.J_v);
    const double got = sdf_sigma_min(N, jx.data(), jy.data());
    // sigma_min^2 = mean - radius loses eps sigma_max^2 absolutely (docs/flight.md §7).
    EXPECT_NEAR(got, smin, 64.0 * (N + 2) * kEps * smax * smax / std::max(smin, std::sqrt(kEps) * smax) + tol);
    const Vec2 v(0.02 * (trial % 3 - 1) + 0.01, -0.015);
    const sdf_real vr[2] = {static_cast<sdf_real>(v.x()), static_cast<sdf_real>(v.y())};
    if (smin < 1e-3 * smax) continue;  // ill-conditioned posture: the solve's error is its condition number's
    for (const double sigma0 : {0.0, 0.5 * smin, 2.0 * smin}) {
      RateSolveOptions o;
      o.method = RateSolveMethod::Auto;
      o.sigma_threshold = sigma0;
      o.damping = sigma0 > 0.0 ? 0.7 * sigma0 : 0.0;
      VecX ref(N);
      solvePlanarRate(d.J_v, v, ref, o);
      sdf_solve_rate(N, jx.data(), jy.data(), vr, static_cast<sdf_real>(sigma0), static_cast<sdf_real>(o.damping), qd.data());
      const double cond = smax / smin;
      EXPECT_LE(maxAbs(toVec(qd.data(), N) - ref), 64.0 * (N + 2) * kEps * cond * cond * maxAbs(ref) + 1e-300)
          << "N " << N << " sigma0 " << sigma0;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SizesAndParities, FlightKinematics,
                         ::testing::Combine(::testing::Values(1, 2, 3, 4, 5, 6, 50), ::testing::Values(0, 1)),
                         [](const auto& info) {
                           return "N" + std::to_string(std::get<0>(info.param)) +
                                  (std::get<1>(info.param) ? "_odd" : "_even");
                         });

TEST(FlightKinematics2, SingularPostureGivesZeroSigmaAndABoundedDampedSolve) {
  const SymmetricModel m = makeSymmetricModel(symdock::testing::table1Chain());
  OwnedModel om(m);
  const sdf_real q[2] = {0, 0};  // all phi = 0: J_X = 0 (docs/physics.md §6)
  sdf_real pa[2], jx[2], jy[2], qd[2];
  sdf_forward_kinematics(&om.model, q, pa, jx, jy, nullptr, nullptr);
  EXPECT_NEAR(sdf_sigma_min(2, jx, jy), 0.0, 1e-6);
  const sdf_real v[2] = {static_cast<sdf_real>(0.01), 0};
  const sdf_real lambda0 = static_cast<sdf_real>(0.048);
  sdf_solve_rate(2, jx, jy, v, lambda0, lambda0, qd);
  // |J^+ v| <= |v| / lambda_0 (docs/physics.md §4).
  EXPECT_LE(std::hypot(static_cast<double>(qd[0]), static_cast<double>(qd[1])), 0.01 / 0.048 * (1 + 1e-5));
  // Undamped at an exactly singular J: the documented zero instead of a division by zero.
  sdf_solve_rate(2, jx, jy, v, 0, 0, qd);
  EXPECT_TRUE(std::isfinite(static_cast<double>(qd[0])) && std::isfinite(static_cast<double>(qd[1])));
}

// --------------------------------------------------------------------------------- trajectory
class FlightTrajectory : public ::testing::TestWithParam<Interpolation> {};

TEST_P(FlightTrajectory, EvaluateMatchesTrajectoryEvaluate) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int N = 6, K = 37;
  VecX times(K);
  MatX q(N, K), qd(N, K), qdd = MatX::Zero(N, K);
  double t = 0.0;
  for (int k = 0; k < K; ++k) {
    times(k) = t;
    t += 0.05 + 0.3 * (U(rng) + 1.0);
    for (int j = 0; j < N; ++j) {
      q(j, k) = 2.0 * U(rng);
      qd(j, k) = 0.5 * U(rng);
    }
  }
  const Trajectory traj(times, q, qd, qdd, GetParam());
  DockingProblem problem = loadProblemNamed("homogeneous_12_link");
  OwnedPlan p(makeFlightPlanData(problem, traj));
  std::vector<double> probes = {-1.0, 0.0, traj.duration(), traj.duration() + 3.0};
  for (int k = 0; k < K; ++k) probes.push_back(times(k));
  for (int i = 0; i < 500; ++i) probes.push_back((U(rng) + 1.0) * 0.5 * traj.duration());
  VecX rq(N), rqd(N), rqdd(N);
  std::vector<sdf_real> cq(N), cqd(N);
  double hmin = 1e9;
  for (int k = 0; k + 1 < K; ++k) hmin = std::min(hmin, times(k + 1) - times(k));
  for (const double tt : probes) {
    traj.evaluate(tt, rq, rqd, rqdd);
    sdf_trajectory_evaluate(&p.plan.trajectory, N, tt, cq.data(), cqd.data());
    // Double: the same operations (1e-14 relative); float: the knots' and the arithmetic's
    // rounding, with the derivative's 1 / h (docs/flight.md §7).
    const double tol_q = kFloat ? 16 * kEps * 4.0 : 1e-14 * 4.0;
    const double tol_qd = kFloat ? 32 * kEps * 4.0 / hmin : 1e-13 / hmin;
    EXPECT_LE(maxAbs(toVec(cq.data(), N) - rq), tol_q) << "t " << tt;
    EXPECT_LE(maxAbs(toVec(cqd.data(), N) - rqd), tol_qd) << "t " << tt;
  }
  // Either output may be omitted.
  sdf_trajectory_evaluate(&p.plan.trajectory, N, 1.0, nullptr, cqd.data());
  sdf_trajectory_evaluate(&p.plan.trajectory, N, 1.0, cq.data(), nullptr);
}

INSTANTIATE_TEST_SUITE_P(Interpolations, FlightTrajectory,
                         ::testing::Values(Interpolation::CubicHermite, Interpolation::Quadratic),
                         [](const auto& info) { return std::string(toString(info.param)) == "cubic-hermite" ? "CubicHermite" : "Quadratic"; });

// ------------------------------------------------------------------------------- sdf_init
class FlightInit : public ::testing::Test {
 protected:
  SyntheticCase s = syntheticCase();
  sdf_tracker tracker{};
};

TEST_F(FlightInit, AcceptsTheGeneratedPlan) {
  OwnedPlan p(s.data);
  EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_OK);
  EXPECT_EQ(tracker.magic, SDF_TRACKER_MAGIC);
  EXPECT_DOUBLE_EQ(tracker.duration, s.trajectory.duration());
}

// A caller built with another configuration (SDF_REAL, SDF_MAX_JOINTS, a layout) is refused before
// the tracker is touched beyond its first field (docs/flight.md §2.1); tests/flight/abi_mismatch.sh
// links such callers for real.
TEST_F(FlightInit, ACallerOfAnotherConfigurationIsRefused) {
  OwnedPlan p(s.data);
  sdf_output out{};
  const uint32_t ts = sizeof(sdf_tracker), is = sizeof(sdf_input), os = sizeof(sdf_output);
  const uint32_t other_real = (SDF_ABI_TAG & 0xFF00FFFFu) | ((sizeof(sdf_real) == 8u ? 4u : 8u) << 16);
  const uint32_t other_joints = (SDF_ABI_TAG & 0xFFFF0000u) | (SDF_MAX_JOINTS + 1u);
  std::memset(&tracker, 0x5A, sizeof tracker);
  sdf_tracker want;
  std::memset(&want, 0x5A, sizeof want);
  want.magic = 0u;
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, other_real, ts, is, os), SDF_ERR_ABI);
  EXPECT_EQ(std::memcmp(&tracker, &want, sizeof want), 0) << "only the magic is written";
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, other_joints, ts, is, os), SDF_ERR_ABI);
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, SDF_ABI_TAG, ts - 8u, is, os), SDF_ERR_ABI);
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, SDF_ABI_TAG, ts, is + 8u, os), SDF_ERR_ABI);
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, SDF_ABI_TAG, ts, is, os - 4u), SDF_ERR_ABI);
  const sdf_input in{};
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_NOT_INITIALISED);
  EXPECT_EQ(sdf_init_abi(&tracker, &p.plan, 0.0, SDF_ABI_TAG, ts, is, os), SDF_OK);
  // The interface structs hold no enum: their layout does not depend on -fshort-enums.
  EXPECT_EQ(sizeof(out.mode), 4u);
  EXPECT_EQ(sizeof(out.status), 4u);
  EXPECT_EQ(sizeof(tracker.mode), 4u);
  EXPECT_EQ(sizeof(tracker.fault), 4u);
}

TEST_F(FlightInit, NullPointers) {
  OwnedPlan p(s.data);
  EXPECT_EQ(sdf_init(nullptr, &p.plan), SDF_ERR_NULL);
  EXPECT_EQ(sdf_init(&tracker, nullptr), SDF_ERR_NULL);
  p.plan.trajectory.knot_q = nullptr;  // the header CRC does not cover pointers; checked before the CRC reads
  EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_ERR_NULL);
}

TEST_F(FlightInit, Schema) {
  OwnedPlan p(s.data);
  p.plan.schema ^= 1u;
  EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_ERR_SCHEMA);
  OwnedPlan p2(s.data);
  p2.plan.real_size = kFloat ? 8u : 4u;  // data of the other build
  EXPECT_EQ(sdf_init(&tracker, &p2.plan), SDF_ERR_SCHEMA);
  EXPECT_NE(tracker.magic, SDF_TRACKER_MAGIC);
}

TEST_F(FlightInit, Sizes) {
  auto expectSize = [&](auto edit) {
    OwnedPlan p(s.data);
    edit(p.plan);
    EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_ERR_SIZE);
  };
  expectSize([](sdf_plan& p) { p.model.n_links = 1; });
  expectSize([](sdf_plan& p) { p.model.n_links = SDF_MAX_LINKS + 1; });
  expectSize([](sdf_plan& p) { p.model.n_joints = 3; });
  expectSize([](sdf_plan& p) { p.model.parity = 1; });
  expectSize([](sdf_plan& p) { p.trajectory.n_knots = 1; });
  expectSize([](sdf_plan& p) { p.trajectory.n_knots = SDF_MAX_KNOTS + 1; });
  expectSize([](sdf_plan& p) { p.trajectory.interpolation = 7; });
}

TEST_F(FlightInit, HeaderCrcThenCrc) {
  OwnedPlan p(s.data);
  p.plan.gains.gain = static_cast<sdf_real>(0.6);  // a scalar changed after sealing
  EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_ERR_HEADER_CRC);
  OwnedPlan p2(s.data);
  p2.plan.trajectory.n_knots = 10;  // a size changed within the maxima: caught before any array is read
  EXPECT_EQ(sdf_init(&tracker, &p2.plan), SDF_ERR_HEADER_CRC);
  OwnedPlan p3(s.data);
  p3.arrays.knot_q[5] += static_cast<sdf_real>(1e-3);  // one array value
  EXPECT_EQ(sdf_init(&tracker, &p3.plan), SDF_ERR_CRC);
  OwnedPlan p4(s.data);
  p4.plan.crc ^= 0x80000000u;
  EXPECT_EQ(sdf_init(&tracker, &p4.plan), SDF_ERR_CRC);
  EXPECT_NE(tracker.magic, SDF_TRACKER_MAGIC);
}

TEST_F(FlightInit, ValuesOutsideTheirRangesWithValidCrcs) {
  auto expectValue = [&](auto edit) {
    OwnedPlan p(s.data);
    edit(p);
    p.reseal();
    EXPECT_EQ(sdf_init(&tracker, &p.plan), SDF_ERR_PLAN_VALUE);
  };
  expectValue([](OwnedPlan& p) { p.plan.gains.gain = 2; });
  expectValue([](OwnedPlan& p) { p.plan.gains.speed = 0; });
  expectValue([](OwnedPlan& p) { p.plan.gains.terminal_ramp = 3; });
  expectValue([](OwnedPlan& p) { p.plan.gains.terminal_ramp = -1; });
  expectValue([](OwnedPlan& p) { p.plan.limits.max_rate = -1; });
  expectValue([](OwnedPlan& p) { p.plan.timing.max_hold = 0.5 * p.plan.timing.sampling_time; });
  expectValue([](OwnedPlan& p) { p.arrays.knot_t[3] = p.arrays.knot_t[2]; });
  expectValue([](OwnedPlan& p) { p.arrays.knot_qd[2] = std::numeric_limits<sdf_real>::quiet_NaN(); });
  expectValue([](OwnedPlan& p) { p.arrays.c[1] = 1; });  // c_N = 1/2 for an even chain
  expectValue([](OwnedPlan& p) { p.arrays.length[0] = 0; });
  expectValue([](OwnedPlan& p) { p.plan.target.v[0] = std::numeric_limits<sdf_real>::infinity(); });
  // A dropout count whose counter would overflow (max_vision_dropout + 1), with valid CRCs.
  expectValue([](OwnedPlan& p) { p.plan.limits.max_vision_dropout = std::numeric_limits<int32_t>::max(); });
  expectValue([](OwnedPlan& p) { p.plan.limits.max_vision_dropout = SDF_MAX_VISION_DROPOUT + 1; });
  // A time tolerance t_eps = 1e-9 (T + extra) above 1e-2 dT: 200 s of extra time at dT = 10 us.
  expectValue([](OwnedPlan& p) {
    p.plan.timing.sampling_time = 1e-5;
    p.plan.timing.extra_time = 200.0;
  });
}

// Every integer field of the plan, as the ICD lists them (docs/flight.md §2.8), refused at
// INT32_MIN, -1 and INT32_MAX (CRCs resealed) with one of the statuses its ICD row names: no
// integer reaches the tracker's arithmetic outside its range.
TEST_F(FlightInit, EveryIntegerFieldOfThePlanIsRangeCheckedAtItsExtremes) {
  using Field = std::function<int32_t&(sdf_plan&)>;
  const std::map<std::string, Field> fields{
      {"sdf_model.n_links", [](sdf_plan& p) -> int32_t& { return p.model.n_links; }},
      {"sdf_model.n_joints", [](sdf_plan& p) -> int32_t& { return p.model.n_joints; }},
      {"sdf_model.parity", [](sdf_plan& p) -> int32_t& { return p.model.parity; }},
      {"sdf_gains.terminal_ramp", [](sdf_plan& p) -> int32_t& { return p.gains.terminal_ramp; }},
      {"sdf_limits.max_vision_dropout", [](sdf_plan& p) -> int32_t& { return p.limits.max_vision_dropout; }},
      {"sdf_trajectory.interpolation", [](sdf_plan& p) -> int32_t& { return p.trajectory.interpolation; }},
      {"sdf_trajectory.n_knots", [](sdf_plan& p) -> int32_t& { return p.trajectory.n_knots; }}};
  const FlightIcd icd = flightIcd();
  std::map<std::string, int> status_value;
  for (const IcdConstant& c : icd.statuses) status_value[c.name] = std::stoi(c.value);
  int checked = 0;
  for (const IcdStruct& st : icd.structs) {
    if (st.name != "sdf_model" && st.name != "sdf_gains" && st.name != "sdf_limits" && st.name != "sdf_trajectory") continue;
    for (const IcdField& f : st.fields) {
      if (f.type != "int32_t") continue;
      const std::string key = st.name + "." + f.name;
      ASSERT_TRUE(fields.count(key)) << key << ": an integer field of the plan without a range test";
      for (const int32_t v : {std::numeric_limits<int32_t>::min(), int32_t{-1}, std::numeric_limits<int32_t>::max()}) {
        OwnedPlan p(s.data);
        fields.at(key)(p.plan) = v;
        // A size field reseals only the header CRC: sdf_plan_crc reads K N values per array, which a
        // plan of other sizes does not have (sdf_init checks the sizes before either CRC).
        if (f.statuses.find("SDF_ERR_SIZE") != std::string::npos) {
          p.plan.header_crc = sdf_plan_header_crc(&p.plan);
        } else {
          p.reseal();
        }
        const sdf_status got = sdf_init(&tracker, &p.plan);
        bool listed = false;
        for (const auto& [name, value] : status_value) {
          listed = listed || (value == got && f.statuses.find(name) != std::string::npos);
        }
        EXPECT_TRUE(listed) << key << " = " << v << ": status " << got << ", the ICD lists " << f.statuses;
        EXPECT_NE(tracker.magic, SDF_TRACKER_MAGIC) << key << " = " << v;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3 * static_cast<int>(fields.size()));
}

// ------------------------------------------------------------------------------- sdf_step
class FlightStep : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK); }
  VecX planQ(double t) const { return s.trajectory.position(std::min(t, s.trajectory.duration())); }
  sdf_input perfect(double t) const { return perfectInput(s, t, planQ(t)); }
  /// Steps the perfect measurements at t = 0, dT, ... up to (excluding) t_stop; returns the last status.
  sdf_status run(double t_stop) {
    sdf_status st = SDF_OK;
    double t = 0.0;
    while (t < t_stop - 1e-12) {
      const sdf_input in = perfect(t);
      st = sdf_step(&tracker, &in, &out);
      if (st != SDF_OK) return st;
      t = out.t_next;
    }
    return st;
  }
  SyntheticCase s = syntheticCase();
  OwnedPlan plan{s.data};
  sdf_tracker tracker{};
  sdf_output out{};
  double dT = s.problem.control.sampling_time;
  double T = s.trajectory.duration();
  double rate_tol = kFloat ? 1e-5 : 1e-12;  // [rad/s] at rates ~0.1 rad/s
};

TEST_F(FlightStep, PerfectMeasurementsCommandThePlanAndCaptureAtT) {
  double t = 0.0;
  int samples = 0;
  std::vector<int> modes;
  while (true) {
    const sdf_input in = perfect(t);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK) << "t " << t;
    EXPECT_EQ(out.status, SDF_OK);
    modes.push_back(out.mode);
    ++samples;
    if (out.mode == SDF_MODE_CAPTURED) break;
    ASSERT_LT(samples, 100);
    // No error: no correction; the command is the plan's rate.
    const VecX want = full(s.model, s.trajectory.velocity(t));
    EXPECT_LE(maxAbs(toVec(out.rate, 3) - want), rate_tol) << "t " << t;
    EXPECT_GT(out.t_next, t);
    EXPECT_LE(out.t_next, T + 1e-12);
    t = out.t_next;
  }
  // T = 10 dT: 10 holds, the last one TERMINAL, capture at the sample at T.
  EXPECT_NEAR(t, T, 1e-12);
  ASSERT_EQ(modes.size(), 11u);
  for (std::size_t i = 0; i + 2 < modes.size(); ++i) EXPECT_EQ(modes[i], SDF_MODE_TRACK);
  EXPECT_EQ(modes[9], SDF_MODE_TERMINAL);
  EXPECT_EQ(modes[10], SDF_MODE_CAPTURED);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out.rate[i], 0);
  // Captured is final: later samples keep it at zero rate.
  sdf_input later = perfect(T + dT);
  EXPECT_EQ(sdf_step(&tracker, &later, &out), SDF_OK);
  EXPECT_EQ(out.mode, SDF_MODE_CAPTURED);
  sdf_real rate[3];
  EXPECT_EQ(sdf_rate(&tracker, T + dT, rate), SDF_OK);
  EXPECT_EQ(rate[0], 0);
}

TEST_F(FlightStep, PastTBeforeTheNextSampleTheRateIsZeroNotTheLastKnotRate) {
  // The terminal hold ends at T; a servo loop that samples sdf_rate later (inside max_hold) before
  // the next sdf_step gets zero rate, never the plan's final joint rate.
  ASSERT_EQ(run(T - 0.5 * dT), SDF_OK);
  ASSERT_EQ(out.mode, SDF_MODE_TERMINAL);
  ASSERT_NEAR(out.t_next, T, 1e-12);
  ASSERT_GT(maxAbs(full(s.model, s.trajectory.velocity(T))), 1e-3);  // the plan arrives moving
  sdf_real rate[3];
  for (const double after : {1e-6, 0.05 * dT, 0.2 * dT}) {
    ASSERT_LE(T + after, tracker.t_k + s.data.max_hold);
    ASSERT_EQ(sdf_rate(&tracker, T + after, rate), SDF_OK) << after;
    for (int j = 0; j < 3; ++j) EXPECT_EQ(rate[j], 0) << after;
  }
  ASSERT_EQ(sdf_rate(&tracker, T, rate), SDF_OK);  // at T itself: the plan's arrival rate
  EXPECT_LE(maxAbs(toVec(rate, 3) - full(s.model, s.trajectory.velocity(T))), rate_tol);
}

TEST_F(FlightStep, CorrectionMovesEndATowardThePlan) {
  // End A 4 mm off the plan along +X (planning frame): e = +X 4 mm... the correction is K J^+ e.
  const Vec2 dp(-0.004, 0.0);
  const sdf_input first = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &first, &out), SDF_OK);
  const sdf_input in = perfectInput(s, 0.4, planQ(0.4), dp);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  SymmetricData d(s.model);
  computeJacobian(s.model, d, planQ(0.4));
  VecX corr(2);
  RateSolveOptions o;
  o.sigma_threshold = o.damping = s.data.feedback_sigma0;
  solvePlanarRate(d.J_v, Vec2(-dp * (s.data.gain / dT)), corr, o);
  const VecX want = full(s.model, s.trajectory.velocity(0.4) + corr);
  EXPECT_LE(maxAbs(toVec(out.rate, 3) - want), kFloat ? 1e-4 * maxAbs(corr) + rate_tol : 1e-11);
  // J_v corr = K e: end A moves back toward the plan.
  const Vec2 v = d.J_v * corr;
  EXPECT_NEAR(v.x(), 0.004 * s.data.gain / dT, 1e-9 + 1e-3 * 0.005);
}

TEST_F(FlightStep, RateIsContinuousWithinEveryHoldAndRampsToThePlanAtT) {
  // terminal_ramp 1: the correction ramps to zero at T.
  plan.plan.gains.terminal_ramp = 1;
  plan.reseal();
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  // A correction in every hold (end A 3 mm off), then the rate on a fine grid of each hold.
  double t = 0.0;
  const Vec2 dp(0.002, -0.003);
  while (true) {
    const sdf_input in = perfectInput(s, t, planQ(t), t > 0 ? dp : Vec2::Zero());
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    if (out.mode == SDF_MODE_FEEDBACK || out.mode == SDF_MODE_CAPTURED) break;
    sdf_real r0[3], r[3], prev[3];
    ASSERT_EQ(sdf_rate(&tracker, t, r0), SDF_OK);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(r0[j], out.rate[j]) << "sdf_rate(t_k) is the step's output";
    const int M = 400;
    const double h = out.t_next - t;
    double jump = 0.0;
    std::memcpy(prev, r0, sizeof prev);
    for (int i = 1; i <= M; ++i) {
      ASSERT_EQ(sdf_rate(&tracker, t + h * i / M, r), SDF_OK);
      for (int j = 0; j < 3; ++j) jump = std::max(jump, std::abs(static_cast<double>(r[j] - prev[j])));
      std::memcpy(prev, r, sizeof prev);
    }
    // Lipschitz: |qddot_plan| <= 0.2 rad/s^2 here, the ramp 2 |corr| / h; corr <= ~0.2 rad/s.
    EXPECT_LE(jump, (0.2 + 2 * 0.2 / h) * h / M + 8 * kEps) << "hold at " << t;
    if (out.mode == SDF_MODE_TERMINAL) {
      // The correction has ramped to zero at T: the plan's own arrival rate.
      const VecX want = full(s.model, s.trajectory.velocity(T));
      EXPECT_LE(maxAbs(toVec(prev, 3) - want), rate_tol);
      EXPECT_NEAR(out.t_next, T, 1e-12);
    }
    t = out.t_next;
  }
}

// terminal_ramp 2 (the default, docs/flight.md §3.3): the encoders are 30 mrad off the plan and end A
// 2 mm off it at every sample. The rate the ramp ends on at T gives end A, at the posture predicted
// for T, the plan's arrival velocity; over the terminal hold the arrival correction adds no
// displacement (the integral of the rate is the feed-forward's plus h corr).
TEST_F(FlightStep, TheTerminalRampEndsOnThePlannedArrivalVelocity) {
  ASSERT_EQ(plan.plan.gains.terminal_ramp, 2);
  const Vec2 off(0.002, 0.0);
  double t = 0.0;
  SymmetricData d(s.model);
  while (true) {
    VecX q = planQ(t);
    q(0) += 0.03;  // encoders off the plan: the predicted posture is not the plan's
    const sdf_input in = perfectInput(s, t, q, off);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK) << "t " << t;
    if (out.mode != SDF_MODE_TERMINAL) {
      ASSERT_EQ(out.mode, SDF_MODE_TRACK);
      t = out.t_next;
      continue;
    }
    const double h = T - t;
    // The held correction of this sample (its value is checked by CorrectionIsJPlusKe).
    VecX corr(2);
    for (int j = 0; j < 2; ++j) corr(j) = static_cast<double>(tracker.holds[tracker.active].corr[j]);
    const VecX q_pred = s.trajectory.position(T) + (q - planQ(t)) + h * corr;
    sdf_real r[3];
    ASSERT_EQ(sdf_rate(&tracker, T, r), SDF_OK);
    VecX rate_T(2);
    rate_T << static_cast<double>(r[0]), static_cast<double>(r[1]);
    computeJacobian(s.model, d, q_pred);
    const Vec2 v_pred = d.J_v * rate_T;
    computeJacobian(s.model, d, s.trajectory.position(T));
    const Vec2 v_want = d.J_v * s.trajectory.velocity(T);
    const double tol = kFloat ? 2e-5 : 1e-10;
    EXPECT_NEAR(v_pred.x(), v_want.x(), tol);
    EXPECT_NEAR(v_pred.y(), v_want.y(), tol);
    EXPECT_GT((rate_T - s.trajectory.velocity(T)).norm(), 1e-4) << "a correction that matters";
    // Displacement over the hold: the feed-forward's plus h corr (Simpson on a fine grid).
    const int M = 2000;
    VecX integral = VecX::Zero(2);
    for (int i = 0; i <= M; ++i) {
      const double ti = t + h * i / M;
      ASSERT_EQ(sdf_rate(&tracker, ti, r), SDF_OK);
      const double wgt = (i == 0 || i == M) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      for (int j = 0; j < 2; ++j) integral(j) += wgt * static_cast<double>(r[j]) * h / (3.0 * M);
    }
    const VecX want = s.trajectory.position(T) - planQ(t) + h * corr;
    EXPECT_LE(maxAbs(integral - want), kFloat ? 1e-5 : 1e-9);
    break;
  }
}

// Without vision at the terminal sample the hold is the feed-forward alone (no correction, no
// arrival correction). With the encoders on the plan, terminal_ramp 1 and 2 agree.
TEST_F(FlightStep, TheArrivalCorrectionNeedsVisionAndIsZeroOnThePlan) {
  double t = 0.0;
  while (true) {
    sdf_input in = perfect(t);
    const bool terminal = t + dT >= T - 1e-9;
    if (terminal) in.valid = SDF_VALID_ENCODERS;
    const sdf_status st = sdf_step(&tracker, &in, &out);
    if (terminal) {
      ASSERT_EQ(st, SDF_WARN_VISION_DROPOUT);
      ASSERT_EQ(out.mode, SDF_MODE_TERMINAL);
      for (int j = 0; j < SDF_MAX_JOINTS; ++j) EXPECT_EQ(tracker.holds[tracker.active].arrival[j], 0);
      sdf_real r[3];
      ASSERT_EQ(sdf_rate(&tracker, T, r), SDF_OK);
      EXPECT_LE(maxAbs(toVec(r, 3) - full(s.model, s.trajectory.velocity(T))), rate_tol);
      break;
    }
    ASSERT_EQ(st, SDF_OK);
    t = out.t_next;
  }
  // Perfect measurements: the predicted posture is the plan's, so the arrival correction vanishes
  // (to rounding).
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  ASSERT_EQ(run(T), SDF_OK);
  ASSERT_EQ(out.mode, SDF_MODE_TERMINAL);
  for (int j = 0; j < 2; ++j) EXPECT_LE(std::abs(static_cast<double>(tracker.holds[tracker.active].arrival[j])), kFloat ? 1e-5 : 1e-12);
}

TEST_F(FlightStep, EncoderFaultsEnterALatchedSafeHold) {
  const sdf_real bad[] = {std::numeric_limits<sdf_real>::quiet_NaN(), std::numeric_limits<sdf_real>::infinity(),
                          -std::numeric_limits<sdf_real>::infinity(), static_cast<sdf_real>(s.data.encoder_max + 0.01),
                          static_cast<sdf_real>(s.data.encoder_min - 0.01)};
  for (int variant = 0; variant < 6; ++variant) {
    ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
    sdf_input in = perfect(0.0);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    in = perfect(dT);
    if (variant < 5) {
      in.theta[1] = bad[variant];
    } else {
      in.valid &= ~SDF_VALID_ENCODERS;
    }
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_ENCODER) << "variant " << variant;
    EXPECT_EQ(out.status, SDF_ERR_ENCODER);
    EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(out.rate[j], 0);
    EXPECT_EQ(tracker.fault, SDF_ERR_ENCODER);
    // Latched: good input does not leave the safe hold; sdf_rate commands zero.
    in = perfect(2 * dT);
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_SAFE_HOLD);
    EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
    sdf_real r[3] = {1, 1, 1};
    EXPECT_EQ(sdf_rate(&tracker, 2 * dT, r), SDF_ERR_SAFE_HOLD);
    EXPECT_EQ(r[0], 0);
    EXPECT_EQ(r[2], 0);
  }
}

TEST_F(FlightStep, VisionDropoutKeepsTheFeedForwardThenSafeHold) {
  ASSERT_EQ(s.data.max_vision_dropout, 2);
  sdf_input in = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  // Two samples without vision: the feed-forward alone, mode unchanged, status WARN.
  for (int k = 1; k <= 2; ++k) {
    in = perfectInput(s, k * dT, planQ(k * dT), Vec2(0.003, 0.0));  // an error it must not see
    if (k == 1) {
      in.valid &= ~SDF_VALID_VISION;
    } else {
      in.target_rel[0] = std::numeric_limits<sdf_real>::quiet_NaN();  // flagged valid, but garbage
    }
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_WARN_VISION_DROPOUT) << k;
    EXPECT_EQ(out.mode, SDF_MODE_TRACK);
    EXPECT_LE(maxAbs(toVec(out.rate, 3) - full(s.model, s.trajectory.velocity(k * dT))), rate_tol);
  }
  // Vision back: the count restarts.
  in = perfect(3 * dT);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  for (int k = 4; k <= 5; ++k) {
    in = perfect(k * dT);
    in.target_rel[1] = static_cast<sdf_real>(10.0 * s.data.max_target_range);  // out of range
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_WARN_VISION_DROPOUT) << k;
  }
  // The third in a row: vision lost, safe hold.
  in = perfect(6 * dT);
  in.valid = SDF_VALID_ENCODERS;
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_VISION_LOST);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  EXPECT_EQ(out.rate[0], 0);
}

TEST_F(FlightStep, VisionDropoutAfterTWaitsAtZeroRate) {
  ASSERT_EQ(run(T), SDF_OK);
  sdf_input in = perfectInput(s, T, planQ(T), Vec2(0.02, 0.0));  // 2 cm short: feedback
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  ASSERT_EQ(out.mode, SDF_MODE_FEEDBACK);
  EXPECT_GT(maxAbs(toVec(out.rate, 3)), 0.0);
  in = perfectInput(s, T + dT, planQ(T), Vec2(0.02, 0.0));
  in.valid = SDF_VALID_ENCODERS;
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_WARN_VISION_DROPOUT);
  EXPECT_EQ(out.mode, SDF_MODE_FEEDBACK);
  EXPECT_EQ(maxAbs(toVec(out.rate, 3)), 0.0);
}

TEST_F(FlightStep, TimeFaults) {
  sdf_input in = perfect(0.0);
  // First sample: before the plan, far after it, not a number.
  in.t = -0.1;
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_BACKWARDS);
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  in.t = 2.0 * s.data.max_hold;
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_JUMP);
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  in.t = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_INVALID);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  // Later samples: backwards, repeated, a jump past the hold.
  for (const double t2 : {0.3, 0.4, 0.4 + s.data.max_hold + 0.01}) {
    ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
    in = perfect(0.0);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    in = perfect(0.4);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    in = perfect(t2);
    const sdf_status want = t2 <= 0.4 ? SDF_ERR_TIME_BACKWARDS : SDF_ERR_TIME_JUMP;
    EXPECT_EQ(sdf_step(&tracker, &in, &out), want) << t2;
    EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
    EXPECT_EQ(tracker.fault, want);
    EXPECT_EQ(out.rate[1], 0);
  }
}

// The resume (docs/flight.md §4.1): a tracker re-initialised at a sample's time commands what the
// tracker flown from 0 commands there, bit for bit, at that sample, the next ones and in between.
TEST_F(FlightStep, ResumeAtASampleCommandsWhatTheUninterruptedFlightDoes) {
  // Measurements off the plan, so that the correction is not zero.
  auto measured = [&](double t) {
    sdf_input in = perfect(t);
    in.theta[0] = static_cast<sdf_real>(in.theta[0] + 0.01);
    return in;
  };
  std::vector<double> times;
  for (double t = 0.0; times.size() < 6; ) {
    const sdf_input in = measured(t);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    times.push_back(t);
    t = out.t_next;
  }
  sdf_tracker a{}, b{};
  sdf_output oa{}, ob{};
  ASSERT_EQ(sdf_init(&a, &plan.plan), SDF_OK);
  const double t_resume = times[3];
  ASSERT_EQ(sdf_init_at(&b, &plan.plan, t_resume), SDF_OK);
  EXPECT_EQ(b.t_start, t_resume);
  for (const double t : times) {
    const sdf_input in = measured(t);
    ASSERT_EQ(sdf_step(&a, &in, &oa), SDF_OK);
    if (t < t_resume) continue;
    ASSERT_EQ(sdf_step(&b, &in, &ob), SDF_OK) << t;
    EXPECT_EQ(ob.mode, oa.mode);
    EXPECT_EQ(ob.t_next, oa.t_next);
    EXPECT_EQ(std::memcmp(ob.rate, oa.rate, sizeof oa.rate), 0) << "t " << t;
    EXPECT_GT(maxAbs(toVec(oa.rate, 3) - full(s.model, s.trajectory.velocity(t))), 1e-4);  // a correction
    sdf_real ra[3], rb[3];
    const double tm = t + 0.5 * (oa.t_next - t);
    ASSERT_EQ(sdf_rate(&a, tm, ra), SDF_OK);
    ASSERT_EQ(sdf_rate(&b, tm, rb), SDF_OK);
    EXPECT_EQ(std::memcmp(ra, rb, sizeof ra), 0);
  }
}

TEST_F(FlightStep, ResumeTimesAreChecked) {
  const double t_end = T + s.data.extra_time;
  for (const double bad : {-1e-9, t_end, t_end + 1.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(sdf_init_at(&tracker, &plan.plan, bad), SDF_ERR_TIME_RANGE) << bad;
    const sdf_input in = perfect(0.0);
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_NOT_INITIALISED);
  }
  // The first sample after a resume at t0: not before t0, not later than t0 + max_hold.
  const double t0 = 3.0 * dT;
  sdf_input in = perfect(t0 - 1e-3);
  ASSERT_EQ(sdf_init_at(&tracker, &plan.plan, t0), SDF_OK);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_BACKWARDS);
  in = perfect(t0 + s.data.max_hold + 1e-3);
  ASSERT_EQ(sdf_init_at(&tracker, &plan.plan, t0), SDF_OK);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_JUMP);
  in = perfect(t0 + 0.5 * dT);
  ASSERT_EQ(sdf_init_at(&tracker, &plan.plan, t0), SDF_OK);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  // sdf_init is the resume at 0.
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  EXPECT_EQ(tracker.t_start, 0.0);
}

TEST_F(FlightStep, AFaultMidPlanIsResumedAndTheFlightCapturesAtT) {
  // A clock fault: the sample after 0.4 s comes a whole max_hold late, the tracker latches its safe
  // hold; re-initialised at the next sample it flies on and captures at T.
  sdf_input in = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  double t = out.t_next + s.data.max_hold + 0.1;
  in = perfect(t);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_TIME_JUMP);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  in = perfect(t);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_SAFE_HOLD);  // latched
  ASSERT_EQ(sdf_init_at(&tracker, &plan.plan, t), SDF_OK);
  int samples = 0;
  while (out.mode != SDF_MODE_CAPTURED && samples++ < 100) {
    in = perfect(t);
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK) << t;
    t = out.t_next;
  }
  EXPECT_EQ(out.mode, SDF_MODE_CAPTURED);
  EXPECT_NEAR(in.t, T, 1e-12);
}

TEST_F(FlightStep, RateOutsideItsHoldAndBeforeTheFirstSample) {
  sdf_real r[3] = {1, 1, 1};
  EXPECT_EQ(sdf_rate(&tracker, 0.0, r), SDF_ERR_NO_SAMPLE);
  EXPECT_EQ(r[0], 0);
  const sdf_input in = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  EXPECT_EQ(sdf_rate(&tracker, 0.2, r), SDF_OK);
  EXPECT_EQ(sdf_rate(&tracker, s.data.max_hold, r), SDF_OK);  // a late next sample: still commanded
  r[1] = 1;
  EXPECT_EQ(sdf_rate(&tracker, s.data.max_hold + 0.01, r), SDF_ERR_TIME_RANGE);
  EXPECT_EQ(r[1], 0);
  EXPECT_EQ(sdf_rate(&tracker, -0.01, r), SDF_ERR_TIME_RANGE);
  EXPECT_EQ(sdf_rate(&tracker, std::numeric_limits<double>::quiet_NaN(), r), SDF_ERR_TIME_RANGE);
  EXPECT_EQ(sdf_rate(nullptr, 0.1, r), SDF_ERR_NULL);
  EXPECT_EQ(sdf_rate(&tracker, 0.1, nullptr), SDF_ERR_NULL);
}

// sdf_rate in an interrupt (docs/flight.md §4.2). An sdf_rate that preempts sdf_step sees the
// tracker as sdf_step left it at the preemption point: the fields set before the sample, the
// active hold, and anything in what sdf_step writes before it publishes the new hold (the other
// hold, the workspace, t_k, t_next, the counters). Filling all of that with NaN bytes must not
// change sdf_rate's command by one bit; after the publication it is the new hold's command; and
// sdf_step never writes the hold that an sdf_rate it preempts is reading.
TEST_F(FlightStep, RateInAnInterruptSeesTheOldHoldOrTheNewOneNeverAMixture) {
  auto scribble = [](sdf_tracker& tr, int keep) {
    std::memset(&tr.holds[keep == 1 ? 0 : 1], 0xFF, sizeof(sdf_hold));
    for (sdf_real* ws : {tr.ws_q, tr.ws_qp, tr.ws_jx, tr.ws_jy, tr.ws_qT, tr.ws_qdT})
      std::memset(ws, 0xFF, sizeof(sdf_real) * SDF_MAX_JOINTS);
    std::memset(&tr.t_k, 0xFF, sizeof tr.t_k);
    std::memset(&tr.t_next, 0xFF, sizeof tr.t_next);
    tr.started = tr.vision_missing = tr.fault = -1;
  };
  auto rateAt = [](const sdf_tracker& tr, double t, sdf_real r[3]) { return sdf_rate(&tr, t, r); };
  int published = 0, checked_old = 0;
  double t = 0.0;
  for (int k = 0; k < 100 && out.mode != SDF_MODE_CAPTURED; ++k) {
    sdf_input in = perfect(t);
    in.theta[0] = static_cast<sdf_real>(in.theta[0] + 0.01);  // off the plan: a correction
    if (k == 4) in.valid = SDF_VALID_ENCODERS;                 // one sample without vision
    const sdf_tracker before = tracker;
    const sdf_status st = sdf_step(&tracker, &in, &out);
    ASSERT_TRUE(st == SDF_OK || st == SDF_WARN_VISION_DROPOUT) << st;
    const sdf_tracker after = tracker;
    // The hold being read before the sample is untouched by it.
    EXPECT_EQ(std::memcmp(&after.holds[before.active], &before.holds[before.active], sizeof(sdf_hold)), 0) << t;
    if (k > 0) {  // preempted anywhere before the publication: the old hold's command, bit for bit
      sdf_tracker torn = before;
      scribble(torn, before.active);
      for (const double tr_t : {t, before.holds[before.active].t_k + 0.5 * (t - before.holds[before.active].t_k)}) {
        sdf_real want[3], got[3];
        const sdf_status sw = rateAt(before, tr_t, want), sg = rateAt(torn, tr_t, got);
        EXPECT_EQ(sg, sw) << tr_t;
        EXPECT_EQ(std::memcmp(got, want, sizeof want), 0) << tr_t;
        ++checked_old;
      }
    }
    if (after.mode != SDF_MODE_CAPTURED) {  // published; preempted before the mode's store
      EXPECT_NE(after.active, before.active);
      ++published;
      sdf_tracker torn = after;
      torn.mode = before.mode;
      scribble(torn, after.active);
      for (const double tr_t : {t, t + 0.5 * (out.t_next - t)}) {
        sdf_real want[3], got[3];
        ASSERT_EQ(rateAt(after, tr_t, want), SDF_OK);
        ASSERT_EQ(rateAt(torn, tr_t, got), SDF_OK);
        EXPECT_EQ(std::memcmp(got, want, sizeof want), 0) << tr_t;
      }
      if (k == 0) {  // before the first sample's publication there is no command
        sdf_tracker fresh = before;
        scribble(fresh, before.active);
        sdf_real r[3];
        EXPECT_EQ(rateAt(fresh, t, r), SDF_ERR_NO_SAMPLE);
      }
    }
    t = out.t_next;
  }
  EXPECT_EQ(out.mode, SDF_MODE_CAPTURED);
  EXPECT_GE(published, 10);
  EXPECT_GE(checked_old, 20);
}

TEST_F(FlightStep, NullAndUninitialised) {
  const sdf_input in = perfect(0.0);
  EXPECT_EQ(sdf_step(&tracker, &in, nullptr), SDF_ERR_NULL);
  EXPECT_EQ(sdf_step(nullptr, &in, &out), SDF_ERR_NULL);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  EXPECT_EQ(sdf_step(&tracker, nullptr, &out), SDF_ERR_NULL);
  sdf_tracker fresh{};
  EXPECT_EQ(sdf_step(&fresh, &in, &out), SDF_ERR_NOT_INITIALISED);
  sdf_real r[3];
  EXPECT_EQ(sdf_rate(&fresh, 0.0, r), SDF_ERR_NOT_INITIALISED);
  // A failed sdf_init leaves the tracker uninitialised.
  OwnedPlan bad(s.data);
  bad.plan.crc ^= 1u;
  EXPECT_EQ(sdf_init(&tracker, &bad.plan), SDF_ERR_CRC);
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_NOT_INITIALISED);
}

TEST_F(FlightStep, TimeoutAfterTheExtraTime) {
  ASSERT_EQ(run(T), SDF_OK);
  // A target that stays 3 cm away (it is measured relative to wherever the plan's posture is).
  double t = T;
  sdf_status st = SDF_OK;
  int samples = 0;
  while (st == SDF_OK && samples < 1000) {
    const sdf_input in = perfectInput(s, t, planQ(T), Vec2(0.03, 0.0));
    st = sdf_step(&tracker, &in, &out);
    if (st == SDF_OK) {
      EXPECT_EQ(out.mode, SDF_MODE_FEEDBACK);
      t = out.t_next;
    }
    ++samples;
  }
  EXPECT_EQ(st, SDF_ERR_TIMEOUT);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  EXPECT_NEAR(t, T + s.data.extra_time, 1e-9);
}

TEST_F(FlightStep, SingularGuardAfterT) {
  ASSERT_EQ(run(T), SDF_OK);
  // At T the encoders report a fold posture (q = 0: all phi = 0, J_X = 0).
  const sdf_input in = perfectInput(s, T, VecX::Zero(2), Vec2(0.0, 0.02));
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_SINGULAR);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  EXPECT_EQ(out.rate[0], 0);
}

TEST_F(FlightStep, SingularPostureBeforeTIsDampedNotGuarded) {
  sdf_input in = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  in = perfectInput(s, 0.4, VecX::Zero(2), Vec2(0.003, 0.003));
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  EXPECT_EQ(out.mode, SDF_MODE_TRACK);
  EXPECT_LT(out.sigma_min, 1e-3);
  EXPECT_TRUE(std::isfinite(static_cast<double>(out.rate[0])));
}

TEST_F(FlightStep, NonFiniteCommandIsANumericFault) {
  // A camera range the plan admits, whose correction overflows the real type.
  plan.plan.limits.max_target_range = std::numeric_limits<sdf_real>::max();
  plan.reseal();
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  sdf_input in = perfect(0.0);
  in.target_rel[0] = std::numeric_limits<sdf_real>::max() / 2;
  EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_NUMERIC);
  EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
  EXPECT_EQ(out.rate[0], 0);
}

// Knots closer than the real type can divide by: sdf_init accepts the plan (its times increase).
// In double the first sample's command (at a knot) is finite and a servo call inside the tiny
// interval is a numeric fault with zero rate instead of a NaN command (a fuzz_flight finding, kept
// in tests/fuzz/regressions_flight/); in float the first sample's own command overflows already,
// and the step latches the safe hold.
TEST_F(FlightStep, RateBetweenKnotsTooCloseIsANumericFault) {
  std::vector<double> t(s.data.knot_t.data(), s.data.knot_t.data() + s.data.knot_t.size());
  t[1] = 5.4e-312;  // subnormal
  plan.plan.trajectory.knot_t = t.data();
  plan.reseal();
  ASSERT_EQ(sdf_init(&tracker, &plan.plan), SDF_OK);
  const sdf_input in = perfect(0.0);
  sdf_real r[3] = {1, 1, 1};
  if (kFloat) {
    EXPECT_EQ(sdf_step(&tracker, &in, &out), SDF_ERR_NUMERIC);
    EXPECT_EQ(out.mode, SDF_MODE_SAFE_HOLD);
    EXPECT_EQ(sdf_rate(&tracker, 4.7e-313, r), SDF_ERR_SAFE_HOLD);
  } else {
    ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
    EXPECT_EQ(sdf_rate(&tracker, 4.7e-313, r), SDF_ERR_NUMERIC);
  }
  EXPECT_EQ(r[0], 0);
  EXPECT_EQ(r[1], 0);
  EXPECT_EQ(r[2], 0);
}

TEST_F(FlightStep, RateLimitScalesUniformly) {
  // A 10 cm error asks for far more than max_rate: the command is scaled down, direction kept.
  sdf_input in = perfect(0.0);
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  in = perfectInput(s, 0.4, planQ(0.4), Vec2(0.1, 0.1));
  ASSERT_EQ(sdf_step(&tracker, &in, &out), SDF_OK);
  const VecX r = toVec(out.rate, 3);
  EXPECT_NEAR(maxAbs(r), s.data.max_rate, 8 * kEps);
  EXPECT_EQ(r(0), r(2));  // mirrored joints
}

TEST(FlightStatus, EveryStatusIsDistinctAndNamed) {
  std::vector<int> all;
  for (int s = SDF_OK; s <= SDF_ERR_ABI; ++s) {
    EXPECT_STRNE(flightStatusName(s), "unknown") << s;
    all.push_back(s);
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());
  EXPECT_EQ(SDF_OK, 0);
}

TEST(FlightHelpers, ExportedHelpersCheckTheirArguments) {
  // sdf_crc32 with no data leaves the CRC as it is; sdf_trajectory_evaluate writes zeros for an
  // invalid trajectory or time, and nothing for a joint count it cannot hold.
  EXPECT_EQ(sdf_crc32(0x1234u, nullptr, 99), 0x1234u);
  sdf_real q[3] = {1, 2, 3}, qd[3] = {4, 5, 6};
  sdf_trajectory_evaluate(nullptr, 3, 0.5, q, qd);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(q[j], 0) << j;
  for (int j = 0; j < 3; ++j) EXPECT_EQ(qd[j], 0) << j;
  const SyntheticCase s = syntheticCase();
  OwnedPlan p(s.data);
  sdf_trajectory bad = p.plan.trajectory;
  bad.n_knots = 1;
  q[0] = 7;
  sdf_trajectory_evaluate(&bad, 2, 0.5, q, nullptr);
  EXPECT_EQ(q[0], 0);
  q[0] = 7;
  sdf_trajectory_evaluate(&p.plan.trajectory, 2, std::numeric_limits<double>::quiet_NaN(), q, nullptr);
  EXPECT_EQ(q[0], 0);
  q[0] = 7;
  sdf_trajectory_evaluate(&p.plan.trajectory, 0, 0.5, q, nullptr);
  EXPECT_EQ(q[0], 7);  // n = 0: nothing written
  sdf_trajectory_evaluate(&p.plan.trajectory, 2, 0.5, q, qd);
  EXPECT_NEAR(static_cast<double>(q[0]), s.trajectory.position(0.5)(0), kFloat ? 1e-6 : 1e-14);
}
