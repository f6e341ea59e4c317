// Tests of kinematics/inverse_kinematics: angle helpers, the N = 2 closed form against a brute-force
// root count, and the numerical solver (round trips, end angle, limits, reproducibility, failure).
#include "kinematics/inverse_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace symdock;

namespace {

constexpr double kPi = std::numbers::pi;

enum class ChainKind { Homogeneous, Table1, NearlySymmetric };

struct ChainCase {
  ChainKind kind;
  int n_links;
};

std::string caseName(const ChainCase& c) {
  const char* k = c.kind == ChainKind::Homogeneous ? "Homogeneous" : c.kind == ChainKind::Table1 ? "Table1" : "NearlySymmetric";
  return std::string(k) + "_n" + std::to_string(c.n_links);
}

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

ChainModel table1Chain() {
  ChainModel chain;  // paper Table 1 (docs/physics.md §13)
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02},
                 {0.3, 1.011, 0.0232, 0.5, 0.02},
                 {0.3, 1.168, 0.0255, 0.5, 0.02},
                 {0.3, 1.182, 0.0263, 0.573, 0.02}};
  return chain;
}

ChainModel makeChain(const ChainCase& c) {
  ChainModel chain;
  const int n = c.n_links;
  switch (c.kind) {
    case ChainKind::Table1:
      return table1Chain();
    case ChainKind::Homogeneous:
      chain.links.assign(static_cast<std::size_t>(n), Link{0.3, 1.0, 0.0075, 0.5, 0.02});
      return chain;
    case ChainKind::NearlySymmetric: {
      std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(n));
      chain.links.resize(static_cast<std::size_t>(n));
      const int N = n / 2;
      for (int i = 0; i < N; ++i) {
        const Link a{uniform(rng, 0.2, 0.5), uniform(rng, 0.5, 2.0), uniform(rng, 0.005, 0.03),
                     uniform(rng, 0.3, 0.7), 0.02};
        Link b = a;  // mirror, perturbed by up to 2 % (and 0.01 in the CoM ratio)
        b.length *= 1.0 + uniform(rng, -0.02, 0.02);
        b.mass *= 1.0 + uniform(rng, -0.02, 0.02);
        b.inertia *= 1.0 + uniform(rng, -0.02, 0.02);
        b.com_from_a = 1.0 - a.com_from_a + uniform(rng, -0.01, 0.01);
        chain.links[static_cast<std::size_t>(i)] = a;
        chain.links[static_cast<std::size_t>(n - 1 - i)] = b;
      }
      if (n % 2 == 1) {
        chain.links[static_cast<std::size_t>(N)] =
            Link{uniform(rng, 0.2, 0.5), uniform(rng, 0.5, 2.0), 0.01, 0.5 + uniform(rng, -0.005, 0.005), 0.02};
      }
      return chain;
    }
  }
  return chain;
}

VecX randomJoints(std::mt19937_64& rng, int N, double lo = -kPi, double hi = kPi) {
  VecX q(N);
  for (int i = 0; i < N; ++i) q(i) = uniform(rng, lo, hi);
  return q;
}

double phi1(const SymmetricModel& m, const VecX& q) { return m.c.dot(q); }

/// End A directly from phi (Eq. 2), independent of q.
Vec2 endAFromPhi(const SymmetricModel& m, const VecX& phi) {
  Vec2 p(m.l_star, 0.0);
  for (int i = 0; i < m.N; ++i) p += Vec2(m.l(i) * std::cos(phi(i)), m.Ml(i) * std::sin(phi(i)));
  return p;
}

bool contains(const SymmetricModel& m, const std::vector<VecX>& set, const VecX& q, double tol = 1e-6) {
  for (const VecX& s : set) {
    if (jointDistance(m, s, q) <= tol) return true;
  }
  return false;
}

std::vector<ChainCase> allCases() {
  std::vector<ChainCase> cases;
  for (int n : {2, 3, 4, 5, 12, 41}) {
    cases.push_back({ChainKind::Homogeneous, n});
    cases.push_back({ChainKind::NearlySymmetric, n});
  }
  cases.push_back({ChainKind::Table1, 4});
  return cases;
}

std::vector<ChainCase> twoJointCases() {
  return {{ChainKind::Homogeneous, 4}, {ChainKind::Homogeneous, 5}, {ChainKind::Table1, 4},
          {ChainKind::NearlySymmetric, 4}, {ChainKind::NearlySymmetric, 5}};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Angle helpers
// ---------------------------------------------------------------------------------------------

TEST(WrapAngle, RangeAndExactMultiplesOfPi) {
  EXPECT_EQ(wrapAngle(kPi), kPi);
  EXPECT_EQ(wrapAngle(-kPi), kPi);
  EXPECT_EQ(wrapAngle(3.0 * kPi), kPi);
  EXPECT_EQ(wrapAngle(-3.0 * kPi), kPi);
  EXPECT_EQ(wrapAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapAngle(2.0 * kPi + 0.25), 0.25);
  EXPECT_DOUBLE_EQ(wrapAngle(-2.0 * kPi - 0.25), -0.25);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 2000; ++k) {
    const double x = uniform(rng, -1e3, 1e3);
    const double w = wrapAngle(x);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(x), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(x), 1e-12);
  }
}

class AngleHelpers : public ::testing::TestWithParam<int> {};

TEST_P(AngleHelpers, PhiJointsRoundTrip) {
  const int n = GetParam();
  const SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::NearlySymmetric, n}));
  const int N = m.N;
  std::mt19937_64 rng(17 + static_cast<std::uint64_t>(n));
  VecX q(N), phi(N), phi2(N), q2(N);
  for (int trial = 0; trial < 200; ++trial) {
    // phi -> q -> phi reproduces wrap(phi), for phi anywhere (several turns).
    phi = randomJoints(rng, N, -4.0 * kPi, 4.0 * kPi);
    jointsFromPhi(m, phi, q);
    phiFromJoints(m, q, phi2);
    for (int i = 0; i < N; ++i) EXPECT_NEAR(phi2(i), wrapAngle(phi(i)), 1e-12) << "i = " << i;
    // Canonical ranges: q_i in (-pi, pi] for i < N; q_N in (-pi, pi] (odd) or (-2 pi, 2 pi] (even).
    for (int i = 0; i + 1 < N; ++i) {
      EXPECT_GT(q(i), -kPi);
      EXPECT_LE(q(i), kPi);
    }
    const double qmax = (m.parity == Parity::Even) ? 2.0 * kPi : kPi;
    EXPECT_GT(q(N - 1), -qmax);
    EXPECT_LE(q(N - 1), qmax);
    // Same posture, so the same end A (Eq. 2 from phi directly).
    EXPECT_LT((endA(m, q) - endAFromPhi(m, phi)).norm(), 1e-12);

    // q -> phi -> q reduces q into its canonical range without changing the posture.
    q = randomJoints(rng, N, -3.0 * kPi, 3.0 * kPi);
    phiFromJoints(m, q, phi);
    jointsFromPhi(m, phi, q2);
    EXPECT_LT(jointDistance(m, q, q2), 1e-12);
    EXPECT_LT((endA(m, q) - endA(m, q2)).norm(), 1e-12);
  }
  // Canonical q (q_i in (-pi, pi), even q_N in (-2 pi, 2 pi)) round-trips unchanged.
  for (int trial = 0; trial < 50; ++trial) {
    q = randomJoints(rng, N, -3.0, 3.0);
    if (m.parity == Parity::Even) q(N - 1) = uniform(rng, -6.2, 6.2);
    phiFromJoints(m, q, phi);
    jointsFromPhi(m, phi, q2);
    EXPECT_LT((q - q2).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST_P(AngleHelpers, LastJointPeriodDependsOnParity) {
  const int n = GetParam();
  const SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::NearlySymmetric, n}));
  const int N = m.N;
  std::mt19937_64 rng(29 + static_cast<std::uint64_t>(n));
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomJoints(rng, N, -3.0, 3.0);
    VecX q_shift = q;
    q_shift(N - 1) += 2.0 * kPi;
    const Vec2 p = endA(m, q), p_shift = endA(m, q_shift);
    if (m.parity == Parity::Odd) {
      // c_N = 1: a 2 pi shift of q_N is the same posture.
      EXPECT_LT((p - p_shift).norm(), 1e-12);
      EXPECT_LT(jointDistance(m, q, q_shift), 1e-12);
    } else {
      // c_N = 1/2: every phi_i moves by pi, end A goes to (-X, -Y) (l* = 0): a different posture,
      // so wrapping q_N into (-pi, pi] would be wrong.
      EXPECT_LT((p + p_shift).norm(), 1e-12);
      EXPECT_NEAR(jointDistance(m, q, q_shift), 2.0 * kPi, 1e-12);
      VecX q_4pi = q;
      q_4pi(N - 1) += 4.0 * kPi;
      EXPECT_LT(jointDistance(m, q, q_4pi), 1e-12);
      EXPECT_LT((p - endA(m, q_4pi)).norm(), 1e-12);
    }
    // Shifting an inner joint by 2 pi never changes the posture.
    if (N >= 2) {
      VecX q_inner = q;
      q_inner(0) -= 2.0 * kPi;
      EXPECT_LT(jointDistance(m, q, q_inner), 1e-12);
      EXPECT_LT((p - endA(m, q_inner)).norm(), 1e-12);
    }
  }
  if (m.parity == Parity::Even) {
    // phi_N beyond pi/2: q_N = 2 phi_N stays outside (-pi, pi] and keeps the posture.
    VecX phi = VecX::Constant(N, 0.3);
    phi(N - 1) = 0.8 * kPi;
    VecX q(N);
    jointsFromPhi(m, phi, q);
    EXPECT_NEAR(q(N - 1), 1.6 * kPi, 1e-12);
    EXPECT_LT((endA(m, q) - endAFromPhi(m, phi)).norm(), 1e-12);
    phi(N - 1) = -0.8 * kPi;
    jointsFromPhi(m, phi, q);
    EXPECT_NEAR(q(N - 1), -1.6 * kPi, 1e-12);
    EXPECT_LT((endA(m, q) - endAFromPhi(m, phi)).norm(), 1e-12);
  }
}

TEST_P(AngleHelpers, SizeMismatchThrows) {
  const SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::Homogeneous, GetParam()}));
  VecX wrong(m.N + 1), right(m.N);
  EXPECT_THROW(jointsFromPhi(m, wrong, right), std::invalid_argument);
  EXPECT_THROW(phiFromJoints(m, right, wrong), std::invalid_argument);
  EXPECT_THROW((void)jointDistance(m, right, wrong), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Links, AngleHelpers, ::testing::Values(2, 3, 4, 5, 12, 41));

// ---------------------------------------------------------------------------------------------
// N = 2 closed form
// ---------------------------------------------------------------------------------------------

namespace {

/// Brute force: sign changes of the eliminated equation over a dense periodic grid of phi_k.
/// F(phi_k) = ((u - l_k cos phi_k)/l_e)^2 + ((Y - M_k l_k sin phi_k)/(M_e l_e))^2 - 1, e = the
/// eliminated angle (needs M_e > 0); each root phi_k gives exactly one phi_e.
int bruteForceCount(const SymmetricModel& m, const Vec2& target, int e, int samples = 400000) {
  const int k = 1 - e;
  const double u = target.x() - m.l_star, Y = target.y();
  auto F = [&](double p) {
    const double a = (u - m.l(k) * std::cos(p)) / m.l(e);
    const double b = (Y - m.Ml(k) * std::sin(p)) / m.Ml(e);
    return a * a + b * b - 1.0;
  };
  int count = 0;
  const double h = 2.0 * kPi / samples;
  double f_prev = F(-kPi);
  for (int j = 1; j <= samples; ++j) {
    const double f = F(-kPi + j * h);
    if ((f_prev < 0.0) != (f < 0.0)) ++count;
    f_prev = f;
  }
  return count;
}

double residual(const SymmetricModel& m, const VecX& q, const Vec2& target) { return (endA(m, q) - target).norm(); }

/// A target surely outside the workspace: the support point of direction (lambda, 1) (the
/// boundary point of Eqs. 22-25) pushed out along that direction, and its mirror images.
Vec2 outsideTarget(const SymmetricModel& m, double lambda, double push, double sx, double sy) {
  double X = m.l_star, Y = 0.0;
  for (int i = 0; i < m.N; ++i) {
    const double r = std::hypot(m.M(i), lambda);
    X += m.l(i) * lambda / r;
    Y += m.l(i) * m.M(i) * m.M(i) / r;
  }
  const Vec2 nrm = Vec2(lambda, 1.0).normalized();
  const Vec2 p = Vec2(X, Y) + push * nrm;
  return {sx * p.x(), sy * p.y()};
}

}  // namespace

class ClosedFormN2 : public ::testing::TestWithParam<ChainCase> {
 protected:
  void SetUp() override { model_ = makeSymmetricModel(makeChain(GetParam())); }
  SymmetricModel model_;
};

TEST_P(ClosedFormN2, BranchesAreExactCompleteAndContainTheOriginal) {
  const SymmetricModel& m = model_;
  ASSERT_EQ(m.N, 2);
  ASSERT_GE(m.M(0), m.M(1));
  std::mt19937_64 rng(41);
  int total = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const VecX q = randomJoints(rng, 2);
    const Vec2 target = endA(m, q);
    const std::vector<VecX> sols = inverseKinematicsAll(m, target);
    for (const VecX& s : sols) {
      ASSERT_TRUE(s.allFinite());
      EXPECT_LT(residual(m, s, target), 1e-10);
    }
    EXPECT_TRUE(contains(m, sols, q)) << "trial " << trial;
    EXPECT_EQ(static_cast<int>(sols.size()), bruteForceCount(m, target, 0)) << "trial " << trial;
    for (std::size_t i = 0; i + 1 < sols.size(); ++i) {
      EXPECT_TRUE(std::lexicographical_compare(sols[i].begin(), sols[i].end(), sols[i + 1].begin(), sols[i + 1].end()));
      for (std::size_t j = i + 1; j < sols.size(); ++j) EXPECT_GT(jointDistance(m, sols[i], sols[j]), 1e-6);
    }
    total += static_cast<int>(sols.size());
  }
  EXPECT_GE(total, 50);  // at least 2 per reachable target
}

TEST_P(ClosedFormN2, CountMatchesBruteForceOnAGrid) {
  const SymmetricModel& m = model_;
  const double R = m.l(0) + m.l(1), b = m.ellipseB();
  std::vector<int> histogram(5, 0);
  for (int ix = 0; ix <= 8; ++ix) {
    for (int iy = 0; iy <= 6; ++iy) {
      // Irrational-ish offsets keep the grid off the symmetric (tangent) special cases.
      const Vec2 target(m.l_star - 1.05 * R + 2.1 * R * (ix + 0.137) / 8.0, -1.05 * b + 2.1 * b * (iy + 0.291) / 6.0);
      const std::vector<VecX> sols = inverseKinematicsAll(m, target);
      const int brute = bruteForceCount(m, target, 0);
      EXPECT_EQ(static_cast<int>(sols.size()), brute) << "target " << target.transpose();
      for (const VecX& s : sols) EXPECT_LT(residual(m, s, target), 1e-10);
      if (sols.size() < histogram.size()) ++histogram[sols.size()];
    }
  }
  EXPECT_GT(histogram[0], 0);  // the grid covers unreachable, 2- and 4-branch targets
  EXPECT_GT(histogram[2], 0);
  EXPECT_GT(histogram[4], 0);
}

TEST_P(ClosedFormN2, OutsideTheWorkspaceNoSolutions) {
  const SymmetricModel& m = model_;
  const double R = m.l_star + m.l(0) + m.l(1);
  EXPECT_TRUE(inverseKinematicsAll(m, Vec2(R + 0.01, 0.0)).empty());
  EXPECT_TRUE(inverseKinematicsAll(m, Vec2(0.0, m.ellipseB() + 0.01)).empty());
  EXPECT_TRUE(inverseKinematicsAll(m, Vec2(10.0, -7.0)).empty());
  for (double lambda : {0.0, 0.1, 0.5, 1.0, 3.0, 20.0}) {
    for (double sx : {1.0, -1.0}) {
      for (double sy : {1.0, -1.0}) {
        const Vec2 t = outsideTarget(m, lambda, 0.005, sx, sy);
        EXPECT_TRUE(inverseKinematicsAll(m, t).empty()) << "target " << t.transpose();
        EXPECT_EQ(bruteForceCount(m, t, 0), 0);
      }
    }
  }
}

TEST_P(ClosedFormN2, BoundaryTargetHasTheSingleSingularPosture) {
  // The boundary point of Eqs. 22-25 for lambda is reached only by cos phi_i : sin phi_i =
  // lambda : M_i (the support point in direction (lambda, 1)): a double root of the quartic.
  const SymmetricModel& m = model_;
  for (double lambda : {0.0, 0.3, 1.0, 5.0}) {
    VecX phi(2), q(2);
    for (int i = 0; i < 2; ++i) phi(i) = std::atan2(m.M(i), lambda);
    jointsFromPhi(m, phi, q);
    const Vec2 target = endA(m, q);
    const std::vector<VecX> sols = inverseKinematicsAll(m, target);
    ASSERT_EQ(sols.size(), 1u) << "lambda " << lambda;
    EXPECT_LT(jointDistance(m, sols[0], q), 1e-6);
    EXPECT_LT(residual(m, sols[0], target), 1e-10);
  }
}

TEST_P(ClosedFormN2, RootAtInfinityPhi2EqualsPi) {
  // phi_2 = pi is t = tan(phi_2 / 2) = inf: not a root of the quartic, checked separately.
  const SymmetricModel& m = model_;
  for (double p1 : {0.7, -2.0, 3.0, 0.0}) {
    VecX phi(2), q(2);
    phi << p1, kPi;
    jointsFromPhi(m, phi, q);
    const Vec2 target = endA(m, q);
    const std::vector<VecX> sols = inverseKinematicsAll(m, target);
    EXPECT_TRUE(contains(m, sols, q)) << "phi_1 " << p1;
    for (const VecX& s : sols) EXPECT_LT(residual(m, s, target), 1e-10);
  }
}

TEST_P(ClosedFormN2, BranchesIncludeEveryClosedFormBranchInsideTheLimits) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(43);
  IkOptions opt;
  opt.lower = VecX::Constant(2, -2.8);
  opt.upper = VecX::Constant(2, 2.8);
  opt.restarts = 8;
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = randomJoints(rng, 2, -2.5, 2.5);
    const Vec2 target = endA(m, q);
    const std::vector<VecX> all = inverseKinematicsAll(m, target);
    const std::vector<VecX> branches = inverseKinematicsBranches(m, target, opt);
    for (const VecX& s : branches) {
      EXPECT_LT(residual(m, s, target), 1e-10);
      EXPECT_TRUE((s.array() >= opt.lower.array()).all() && (s.array() <= opt.upper.array()).all());
    }
    EXPECT_TRUE(contains(m, branches, q));
    for (const VecX& s : all) {
      // The branch fits the limits iff some period shift of every joint lies in [-2.8, 2.8].
      bool fits = true;
      for (int i = 0; i < 2; ++i) {
        const double P = 2.0 * kPi / m.c(i);
        bool any = false;
        for (int k = -2; k <= 2; ++k) any = any || std::abs(s(i) + k * P) <= 2.8;
        fits = fits && any;
      }
      EXPECT_EQ(contains(m, branches, s), fits) << "branch " << s.transpose();
    }
  }
}

TEST_P(ClosedFormN2, EndAngleFiltersBranches) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(47);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = randomJoints(rng, 2);
    IkOptions opt;
    opt.end_angle = phi1(m, q);
    opt.restarts = 4;
    const std::vector<VecX> branches = inverseKinematicsBranches(m, endA(m, q), opt);
    ASSERT_FALSE(branches.empty());
    EXPECT_TRUE(contains(m, branches, q));
    for (const VecX& s : branches) EXPECT_NEAR(wrapAngle(phi1(m, s) - *opt.end_angle), 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Chains, ClosedFormN2, ::testing::ValuesIn(twoJointCases()),
                         [](const auto& info) { return caseName(info.param); });

TEST(ClosedFormN2Degenerate, RejectsOtherN) {
  for (int n : {2, 3, 6, 7}) {
    const SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::Homogeneous, n}));
    EXPECT_THROW(inverseKinematicsAll(m, Vec2(0.1, 0.1)), std::invalid_argument);
  }
  const SymmetricModel m4 = makeSymmetricModel(makeChain({ChainKind::Homogeneous, 4}));
  EXPECT_THROW(inverseKinematicsAll(m4, Vec2(std::nan(""), 0.1)), std::invalid_argument);
}

/// Round trips q -> endA -> inverseKinematicsAll at 20 random q: every branch finite with a residual
/// below 1e-10, q among them, and as many branches as the brute-force scan of the equation that
/// eliminates angle `eliminated` (0 or 1) finds.
static void expectClosedFormRoundTrips(const SymmetricModel& m, std::uint64_t seed, int eliminated) {
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomJoints(rng, 2);
    const Vec2 target = endA(m, q);
    const std::vector<VecX> sols = inverseKinematicsAll(m, target);
    for (const VecX& s : sols) {
      ASSERT_TRUE(s.allFinite());
      EXPECT_LT(residual(m, s, target), 1e-10);
    }
    EXPECT_TRUE(contains(m, sols, q));
    EXPECT_EQ(static_cast<int>(sols.size()), bruteForceCount(m, target, eliminated)) << "trial " << trial;
  }
}

TEST(ClosedFormN2Degenerate, SecondMassFactorZero) {
  // Even chain, link 2's CoM at its outer end (link 3 mirrored): s_2 = 0, so M_2 = s_2 rho_2 = 0.
  ChainModel chain = makeChain({ChainKind::Homogeneous, 4});
  chain.links[1].com_from_a = 0.0;
  chain.links[2].com_from_a = 1.0;
  const SymmetricModel m = makeSymmetricModel(chain);
  ASSERT_EQ(m.M(1), 0.0);
  expectClosedFormRoundTrips(m, 53, 0);
  EXPECT_TRUE(inverseKinematicsAll(m, Vec2(0.0, m.ellipseB() + 0.01)).empty());
}

TEST(ClosedFormN2Degenerate, FirstMassFactorZeroUsesTheOtherElimination) {
  // Not reachable from a valid chain (M_2 <= M_1), but the solver must not divide by M_1 l_1.
  SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::Homogeneous, 5}));
  m.M(0) = 0.0;
  m.Ml(0) = 0.0;
  ASSERT_GT(m.M(1), 0.0);
  expectClosedFormRoundTrips(m, 59, 1);
}

TEST(ClosedFormN2Degenerate, BothMassFactorsZeroFallsBack) {
  SymmetricModel m = makeSymmetricModel(makeChain({ChainKind::Homogeneous, 4}));
  m.M.setZero();
  m.Ml.setZero();
  // Y_0 = 0 identically: Y != 0 is unreachable, Y = 0 is a continuum (numerical samples).
  EXPECT_TRUE(inverseKinematicsAll(m, Vec2(0.2, 0.1)).empty());
  const std::vector<VecX> sols = inverseKinematicsAll(m, Vec2(0.2, 0.0));
  EXPECT_FALSE(sols.empty());
  for (const VecX& s : sols) {
    ASSERT_TRUE(s.allFinite());
    EXPECT_LT(residual(m, s, Vec2(0.2, 0.0)), 1e-10);
  }
}

// ---------------------------------------------------------------------------------------------
// Numerical solver, any N
// ---------------------------------------------------------------------------------------------

class NumericalIk : public ::testing::TestWithParam<ChainCase> {
 protected:
  void SetUp() override { model_ = makeSymmetricModel(makeChain(GetParam())); }
  SymmetricModel model_;
};

TEST_P(NumericalIk, PositionRoundTrip) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(61 + static_cast<std::uint64_t>(m.n_links));
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomJoints(rng, m.N);
    const Vec2 target = endA(m, q);
    const IkResult r = inverseKinematics(m, target);
    ASSERT_TRUE(r.success) << "trial " << trial << " error " << r.error;
    ASSERT_EQ(r.q.size(), m.N);
    EXPECT_LE(r.error, 1e-10);
    EXPECT_LT((endA(m, r.q) - target).norm(), 1e-9);
    EXPECT_GT(r.iterations, 0);
  }
}

TEST_P(NumericalIk, EndAngleRoundTrip) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(67 + static_cast<std::uint64_t>(m.n_links));
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomJoints(rng, m.N);
    IkOptions opt;
    opt.end_angle = wrapAngle(phi1(m, q));  // the pose of a random q is reachable
    const IkResult r = inverseKinematics(m, endA(m, q), opt);
    ASSERT_TRUE(r.success) << "trial " << trial << " error " << r.error;
    EXPECT_LT((endA(m, r.q) - endA(m, q)).norm(), 1e-9);
    EXPECT_NEAR(wrapAngle(phi1(m, r.q) - *opt.end_angle), 0.0, 1e-9);
  }
}

TEST_P(NumericalIk, JointLimitsRespected) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(71 + static_cast<std::uint64_t>(m.n_links));
  IkOptions opt;
  opt.lower = VecX::Constant(m.N, -1.5);
  opt.upper = VecX::Constant(m.N, 1.5);
  opt.lower(0) = -0.4;  // asymmetric limits on the end joint
  opt.upper(0) = 1.2;
  for (int trial = 0; trial < 20; ++trial) {
    VecX q = randomJoints(rng, m.N, -1.4, 1.4);
    q(0) = uniform(rng, -0.3, 1.1);
    const Vec2 target = endA(m, q);
    for (bool with_angle : {false, true}) {
      IkOptions o = opt;
      if (with_angle) o.end_angle = phi1(m, q);
      const IkResult r = inverseKinematics(m, target, o);
      ASSERT_TRUE(r.success) << "trial " << trial << " angle " << with_angle << " error " << r.error;
      EXPECT_TRUE((r.q.array() >= o.lower.array()).all()) << r.q.transpose();
      EXPECT_TRUE((r.q.array() <= o.upper.array()).all()) << r.q.transpose();
      EXPECT_LT((endA(m, r.q) - target).norm(), 1e-9);
      if (with_angle) {
        EXPECT_NEAR(wrapAngle(phi1(m, r.q) - *o.end_angle), 0.0, 1e-9);
      }
    }
  }
}

TEST_P(NumericalIk, ReproducibleForTheSameSeed) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(73);
  const VecX q = randomJoints(rng, m.N, -1.0, 1.0);
  IkOptions opt;
  opt.lower = VecX::Constant(m.N, -1.2);
  opt.upper = VecX::Constant(m.N, 1.2);
  opt.rng_seed = 12345;
  opt.max_iterations = 30;  // force restarts to matter
  const Vec2 target = endA(m, q);
  const IkResult a = inverseKinematics(m, target, opt);
  const IkResult b = inverseKinematics(m, target, opt);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.error, b.error);
  EXPECT_TRUE(a.q == b.q);
  const std::vector<VecX> ba = inverseKinematicsBranches(m, target, opt, 8);
  const std::vector<VecX> bb = inverseKinematicsBranches(m, target, opt, 8);
  ASSERT_EQ(ba.size(), bb.size());
  for (std::size_t i = 0; i < ba.size(); ++i) EXPECT_TRUE(ba[i] == bb[i]);
}

TEST_P(NumericalIk, FarTargetFailsGracefully) {
  const SymmetricModel& m = model_;
  const double reach = m.l_star + m.l.sum();  // |p_A| <= l* + sum l_i
  for (const Vec2& target : {Vec2(10.0 * reach, 3.0 * reach), Vec2(-5.0 * reach, 0.0), Vec2(0.0, -4.0 * reach)}) {
    IkResult r;
    ASSERT_NO_THROW(r = inverseKinematics(m, target));
    EXPECT_FALSE(r.success);
    ASSERT_EQ(r.q.size(), m.N);
    EXPECT_TRUE(r.q.allFinite());
    // The error is the distance left: at least the distance to the reach disc, at most |target| + reach.
    EXPECT_GE(r.error, target.norm() - reach - 1e-12);
    EXPECT_LE(r.error, target.norm() + reach);
    EXPECT_NEAR(r.error, (endA(m, r.q) - target).norm(), 1e-12);
    const IkOptions opt;
    EXPECT_LE(r.iterations, (opt.restarts + 1) * opt.max_iterations);
    IkOptions none = opt;
    none.restarts = 2;
    EXPECT_TRUE(inverseKinematicsBranches(m, target, none).empty());
  }
}

TEST_P(NumericalIk, BranchesAreDistinctSolutions) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(79 + static_cast<std::uint64_t>(m.n_links));
  const VecX q = randomJoints(rng, m.N);
  const Vec2 target = endA(m, q);
  IkOptions opt;
  opt.restarts = 12;
  const std::vector<VecX> sols = inverseKinematicsBranches(m, target, opt, 6);
  ASSERT_FALSE(sols.empty());
  EXPECT_LE(sols.size(), 6u);
  for (std::size_t i = 0; i < sols.size(); ++i) {
    EXPECT_LT((endA(m, sols[i]) - target).norm(), 1e-9);
    for (std::size_t j = i + 1; j < sols.size(); ++j) EXPECT_GT(jointDistance(m, sols[i], sols[j]), 1e-6);
  }
  if (m.N >= 3) {
    EXPECT_GE(sols.size(), 2u);  // redundant: a continuum of solutions
  }
}

TEST_P(NumericalIk, SeedIsKeptAndPulledTowards) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(83 + static_cast<std::uint64_t>(m.n_links));
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = randomJoints(rng, m.N, -1.2, 1.2);
    IkOptions opt;
    opt.seed = q;  // already a solution: returned as is
    IkResult r = inverseKinematics(m, endA(m, q), opt);
    ASSERT_TRUE(r.success);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_LT(jointDistance(m, r.q, q), 1e-12);
    // A nearby seed gives a nearby solution (minimum-norm steps plus the null-space pull).
    opt.seed = q + 0.03 * randomJoints(rng, m.N, -1.0, 1.0);
    r = inverseKinematics(m, endA(m, q), opt);
    ASSERT_TRUE(r.success);
    EXPECT_LT(jointDistance(m, r.q, opt.seed), 0.3);
  }
}

TEST_P(NumericalIk, InvalidOptionsThrow) {
  const SymmetricModel& m = model_;
  const Vec2 t(0.1, 0.05);
  IkOptions o;
  o.lower = VecX::Zero(m.N + 1);
  o.upper = VecX::Ones(m.N + 1);
  EXPECT_THROW(inverseKinematics(m, t, o), std::invalid_argument);
  o.lower = VecX::Ones(m.N);
  o.upper = VecX::Zero(m.N);
  EXPECT_THROW(inverseKinematics(m, t, o), std::invalid_argument);
  o = IkOptions{};
  o.seed = VecX::Zero(m.N + 2);
  EXPECT_THROW(inverseKinematics(m, t, o), std::invalid_argument);
  o = IkOptions{};
  o.tolerance = 0.0;
  EXPECT_THROW(inverseKinematics(m, t, o), std::invalid_argument);
  o = IkOptions{};
  o.restarts = -1;
  EXPECT_THROW(inverseKinematicsBranches(m, t, o), std::invalid_argument);
  EXPECT_THROW(inverseKinematics(m, Vec2(INFINITY, 0.0)), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Chains, NumericalIk, ::testing::ValuesIn(allCases()),
                         [](const auto& info) { return caseName(info.param); });
