// Symmetric model (docs/physics.md §2-§4, paper Eqs. 1-17): Table 1 numbers, forward kinematics against an
// explicit full-chain CoM computation, Jacobians against finite differences, rate solves.
#include "kinematics/symmetric_model.hpp"

#include "chains.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <numbers>
#include <random>

using namespace symdock;
using symdock::testing::homogeneousChain;
using symdock::testing::randomChain;
using symdock::testing::table1Chain;

TEST(SymmetricModel, Table1MatchesSpecSection8) {
  const SymmetricModel m = makeSymmetricModel(table1Chain());
  EXPECT_EQ(m.n_links, 4);
  EXPECT_EQ(m.N, 2);
  EXPECT_EQ(m.parity, Parity::Even);
  EXPECT_NEAR(m.m(0), 1.2085, 1e-12);
  EXPECT_NEAR(m.m(1), 1.0895, 1e-12);
  EXPECT_NEAR(m.s(0), 0.4185, 1e-12);
  EXPECT_NEAR(m.s(1), 0.5, 1e-12);
  EXPECT_NEAR(m.M(0), 0.694194, 5e-7);
  EXPECT_NEAR(m.M(1), 0.237054, 5e-7);
  EXPECT_NEAR(m.ellipseA(), 0.6, 1e-12);
  EXPECT_NEAR(m.ellipseB(), 0.279374, 5e-7);
  EXPECT_NEAR(m.total_mass, 4.596, 1e-12);
  EXPECT_NEAR(m.rho.sum(), 1.0, 1e-12);  // half of sum rho_i = 2
  EXPECT_DOUBLE_EQ(m.l_star, 0.0);
  EXPECT_DOUBLE_EQ(m.c(0), 1.0);
  EXPECT_DOUBLE_EQ(m.c(1), 0.5);
  // Asymmetry: links 2/3 differ most in mass (1.011 vs 1.168) and inertia (0.0232 vs 0.0255).
  EXPECT_NEAR(m.asymmetry.mass, 0.157 / 1.0895, 1e-12);
  EXPECT_NEAR(m.asymmetry.inertia, 0.0023 / 0.02435, 1e-12);
  EXPECT_NEAR(m.asymmetry.com, 0.017, 1e-12);
  EXPECT_DOUBLE_EQ(m.asymmetry.length, 0.0);
}

TEST(SymmetricModel, PaperInitialPostureIsAW) {
  const SymmetricModel m = makeSymmetricModel(table1Chain());
  const Eigen::Vector2d q(-120.0 * kDegToRad, 120.0 * kDegToRad);
  SymmetricData d(m);
  forwardKinematics(m, d, q);
  EXPECT_NEAR(d.phi(1), std::numbers::pi / 3.0, 1e-15);
  EXPECT_NEAR(d.phi(0), -std::numbers::pi / 3.0, 1e-15);
  // X_0 = 0.3 cos(-60) + 0.3 cos(60) = 0.3; Y_0 = 0.3 sin(60) (M_2 - M_1)
  EXPECT_NEAR(d.p_A.x(), 0.3, 1e-15);
  EXPECT_NEAR(d.p_A.y(), 0.3 * std::sqrt(3.0) / 2.0 * (m.M(1) - m.M(0)), 1e-15);
}

TEST(SymmetricModel, RejectsInvalidChains) {
  ChainModel c = table1Chain();
  c.links[2].mass = -1.0;
  EXPECT_THROW(makeSymmetricModel(c), std::invalid_argument);
  c = table1Chain();
  c.links[0].com_from_a = 1.5;
  EXPECT_THROW(makeSymmetricModel(c), std::invalid_argument);
  c.links.resize(1);
  EXPECT_THROW(makeSymmetricModel(c), std::invalid_argument);
}

TEST(SymmetricModel, SizeChecksNameTheArgument) {
  const SymmetricModel m = makeSymmetricModel(table1Chain());
  SymmetricData d(m);
  const VecX q3 = VecX::Zero(3);
  try {
    forwardKinematics(m, d, q3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected size 2, got 3"), std::string::npos) << e.what();
  }
}

struct ChainCase {
  std::string name;
  ChainModel chain;
};

class SymmetricChainTest : public ::testing::TestWithParam<ChainCase> {};

static VecX randomJoints(int N, std::mt19937_64& rng, double range = 2.5) {
  std::uniform_real_distribution<double> U(-range, range);
  VecX q(N);
  for (int i = 0; i < N; ++i) q(i) = U(rng);
  return q;
}

// docs/physics.md §3: Eq. 2 against the explicit CoM computation of the exactly symmetric full chain.
TEST_P(SymmetricChainTest, ForwardKinematicsMatchesFullChainCentreOfMass) {
  const SymmetricModel m = makeSymmetricModel(GetParam().chain);
  const ChainModel sym = m.symmetricChain();
  std::mt19937_64 rng(7);
  SymmetricData d(m);
  for (int trial = 0; trial < 50; ++trial) {
    const VecX q = randomJoints(m.N, rng);
    VecX psi(m.n_links);
    postureAngles(m, q, psi);
    Points2 P;
    jointPositions(sym, psi, P);  // CoM at the origin by construction
    EXPECT_LT(centreOfMass(sym, P).norm(), 1e-14);
    forwardKinematics(m, d, q);
    EXPECT_LT((P.col(0) - d.p_A).norm(), 1e-13 * m.total_length) << "trial " << trial;
    EXPECT_LT((endA(m, q) - d.p_A).norm(), 1e-15 * m.total_length);
    // End B mirrors end A; the measured frame of a symmetric posture is the reference frame.
    EXPECT_LT((P.col(m.n_links) - Vec2(-d.p_A.x(), d.p_A.y())).norm(), 1e-13 * m.total_length);
    const ReferenceFrame f = measuredFrame(sym, P);
    if (m.parity == Parity::Odd || std::cos(d.phi(m.N - 1)) > 0.0) {
      EXPECT_NEAR(std::remainder(f.angle, 2.0 * std::numbers::pi), 0.0, 1e-12);
    }
    Points2 full;
    fullChainPoints(m, q, full);
    EXPECT_LT((full - P).cwiseAbs().maxCoeff(), 1e-13 * m.total_length);
  }
}

// Eqs. 10-11 against central finite differences of Eq. 2 (step 1e-6, error O(h^2)).
TEST_P(SymmetricChainTest, JacobianMatchesFiniteDifferences) {
  const SymmetricModel m = makeSymmetricModel(GetParam().chain);
  std::mt19937_64 rng(11);
  SymmetricData d(m);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomJoints(m.N, rng);
    computeJacobian(m, d, q);
    for (int j = 0; j < m.N; ++j) {
      VecX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const Vec2 fd = (endA(m, qp) - endA(m, qm)) / (2.0 * h);
      EXPECT_LT((fd - d.J_v.col(j)).norm(), 1e-8 * m.total_length) << "column " << j;
    }
    // J_phi: phi_1 = sum c_j q_j exactly.
    PoseJacobian Jp;
    poseJacobian(m, d, Jp);
    EXPECT_EQ(Jp.rows(), 3);
    EXPECT_LT((Jp.row(2).transpose() - m.c).norm(), 0.0 + 1e-300);
    EXPECT_NEAR(d.phi(0), m.c.dot(q), 1e-12);
  }
}

// Eq. 35 corrected (inner product) against the determinant of J J^T.
TEST_P(SymmetricChainTest, DeterminantIsGramDeterminant) {
  const SymmetricModel m = makeSymmetricModel(GetParam().chain);
  std::mt19937_64 rng(13);
  SymmetricData d(m);
  for (int trial = 0; trial < 20; ++trial) {
    computeJacobian(m, d, randomJoints(m.N, rng));
    const Mat2 G = d.J_v * d.J_v.transpose();
    EXPECT_NEAR(jacobianDeterminant(d), G.determinant(), 1e-12 * G.squaredNorm() + 1e-300);
    if (m.N == 2) {  // the signed det J_v: its square is det(J J^T), its value the square matrix's
      const double s = squareJacobianDeterminant(d);
      EXPECT_NEAR(s * s, G.determinant(), 1e-12 * G.squaredNorm() + 1e-300);
      EXPECT_NEAR(s, Mat2(d.J_v).determinant(), 1e-14 * d.J_v.squaredNorm());
    } else {
      EXPECT_THROW(squareJacobianDeterminant(d), std::invalid_argument);
    }
  }
}

TEST_P(SymmetricChainTest, RateSolveReproducesTheVelocity) {
  const SymmetricModel m = makeSymmetricModel(GetParam().chain);
  std::mt19937_64 rng(17);
  SymmetricData d(m);
  VecX qdot(m.N);
  for (int trial = 0; trial < 20; ++trial) {
    computeJacobian(m, d, randomJoints(m.N, rng));
    const Vec2 v(0.03 * std::cos(trial), 0.03 * std::sin(trial));
    for (RateSolveMethod method : {RateSolveMethod::Auto, RateSolveMethod::PseudoInverse}) {
      RateSolveOptions opt;
      opt.method = method;
      const RateSolveInfo info = solveRate(d, v, qdot, opt);
      if (info.sigma_min < 1e-6) continue;  // a random posture this close to singular: skip
      if (method == RateSolveMethod::PseudoInverse) {
        EXPECT_EQ(info.lambda, 0.0);
      }
      if (m.N == 1) {  // least squares: the residual is orthogonal to J_v
        EXPECT_NEAR((d.J_v * qdot - v).dot(d.J_v.col(0)), 0.0, 1e-14);
        continue;
      }
      // qdot = J^T (J J^T + lambda^2 I)^{-1} v: minimum norm, exact when undamped.
      const Eigen::Vector2d w =
          (d.J_v * d.J_v.transpose() + info.lambda * info.lambda * Mat2::Identity()).ldlt().solve(v);
      EXPECT_LT((qdot - d.J_v.transpose() * w).norm(), 1e-8 * qdot.norm());
      if (info.lambda == 0.0) {
        EXPECT_LT((d.J_v * qdot - v).norm(), 1e-10 * v.norm() * (1.0 + info.sigma_max / info.sigma_min));
      }
    }
    if (m.N == 2) {
      RateSolveOptions opt;
      opt.method = RateSolveMethod::Exact;
      solveRate(d, v, qdot, opt);
      EXPECT_LT((d.J_v * qdot - v).norm(), 1e-12);
    } else {
      RateSolveOptions opt;
      opt.method = RateSolveMethod::Exact;
      EXPECT_THROW(solveRate(d, v, qdot, opt), std::invalid_argument);
    }
  }
}

// Damped least squares stays bounded at an exact singularity (all links stretched: J_X = 0).
TEST_P(SymmetricChainTest, DampedSolveIsBoundedAtSingularity) {
  const SymmetricModel m = makeSymmetricModel(GetParam().chain);
  if (m.N == 1) GTEST_SKIP() << "N = 1: J_v (2 x 1) has rank 1 everywhere it is non-zero";
  SymmetricData d(m);
  computeJacobian(m, d, VecX::Zero(m.N));
  EXPECT_NEAR(jacobianDeterminant(d), 0.0, 1e-300);
  VecX qdot(m.N);
  RateSolveOptions opt;  // Auto: damped below the threshold
  const RateSolveInfo info = solveRate(d, Vec2(0.03, 0.0), qdot, opt);
  EXPECT_GT(info.lambda, 0.0);
  EXPECT_TRUE(qdot.allFinite());
  EXPECT_LE(qdot.norm(), 0.03 / (2.0 * opt.damping) + 1e-12);  // |J^T (JJ^T + l^2)^-1 v| <= |v| / 2l
  opt.method = RateSolveMethod::PseudoInverse;
  EXPECT_THROW(solveRate(d, Vec2(0.03, 0.0), qdot, opt), std::domain_error);
}

TEST_P(SymmetricChainTest, JointMirroringRoundTrips) {
  const int n = GetParam().chain.numLinks();
  const int N = halfCount(n);
  std::mt19937_64 rng(19);
  const VecX q = randomJoints(N, rng);
  VecX theta(n - 1), back(N);
  fullJoints(n, q, theta);
  for (int j = 1; j < n; ++j) EXPECT_EQ(theta(j - 1), theta(n - j - 1));
  symmetricJoints(n, theta, back);
  EXPECT_LT((back - q).norm(), 1e-15);
  // Averaging: an asymmetric theta maps to the mean of mirrored joints.
  VecX theta2 = theta;
  theta2(0) += 0.2;
  symmetricJoints(n, theta2, back);
  EXPECT_NEAR(back(0), q(0) + (n == 2 ? 0.2 : 0.1), 1e-15);
}

// The measured frame follows a rigid rotation of the posture (docs/physics.md §2, reference frame).
TEST_P(SymmetricChainTest, MeasuredFrameFollowsRigidRotation) {
  const ChainModel& chain = GetParam().chain;
  const SymmetricModel m = makeSymmetricModel(chain);
  std::mt19937_64 rng(23);
  VecX q = randomJoints(m.N, rng, 1.2);
  VecX psi(m.n_links);
  postureAngles(m, q, psi);
  Points2 P0, P1;
  jointPositions(chain, psi, P0);
  const double rot = 0.7;
  jointPositions(chain, (psi.array() + rot).matrix(), P1);
  const ReferenceFrame f0 = measuredFrame(chain, P0), f1 = measuredFrame(chain, P1);
  EXPECT_NEAR(std::remainder(f1.angle - f0.angle - rot, 2.0 * std::numbers::pi), 0.0, 1e-12);
  EXPECT_LT((f0.toWorld(f0.toFrame(P0.col(0))) - P0.col(0)).norm(), 1e-14);
}

static std::vector<ChainCase> cases() {
  std::vector<ChainCase> v;
  v.push_back({"table1", table1Chain()});
  for (int n : {2, 3, 4, 5, 12, 41}) {
    v.push_back({"homogeneous" + std::to_string(n), homogeneousChain(n)});
    v.push_back({"random" + std::to_string(n), randomChain(n, 100 + static_cast<std::uint64_t>(n), 0.0)});
    v.push_back({"asym" + std::to_string(n), randomChain(n, 200 + static_cast<std::uint64_t>(n), 0.05)});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Chains, SymmetricChainTest, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name; });
