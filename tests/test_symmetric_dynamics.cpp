// Inverse dynamics of symmetric motion (dynamics/symmetric_dynamics.hpp): the affine angle map, the
// torques against the forward dynamics of the true chain, mirror symmetry, zero net torque, and the
// exact derivatives against central finite differences.
#include "dynamics/multibody.hpp"
#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/symmetric_model.hpp"

#include "chains.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <tuple>

namespace symdock {
namespace {

using testing::Dist;
using testing::distName;
using testing::makeChain;

struct State {
  VecX q, qd, qdd;
};

State randomState(int N, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  State s{VecX(N), VecX(N), VecX(N)};
  for (int i = 0; i < N; ++i) {
    s.q(i) = 1.2 * U(rng);
    s.qd(i) = 0.5 * U(rng);
    s.qdd(i) = 0.8 * U(rng);
  }
  return s;
}

class SymmetricDynamicsTest : public ::testing::TestWithParam<std::tuple<int, Dist>> {
 protected:
  SymmetricDynamicsTest()
      : model_(makeSymmetricModel(makeChain(std::get<0>(GetParam()), std::get<1>(GetParam()), 7))), dyn_(model_) {}
  SymmetricModel model_;
  SymmetricDynamics dyn_;
};

// psi = pi 1 + S_q q reproduces the full chain of the symmetric model: the joint positions of the
// symmetric chain at psi (CoM at the origin) are fullChainPoints(q) in the reference frame.
TEST_P(SymmetricDynamicsTest, AngleMapReproducesTheFullChain) {
  const int n = dyn_.n;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const State s = randomState(dyn_.N, seed);
    SymmetricDynamicsData d(dyn_);
    symmetricAngles(dyn_, d, s.q, s.qd, s.qdd);
    Points2 from_psi(2, n + 1), expected(2, n + 1);
    jointPositions(dyn_.chain.chain, d.psi, from_psi);
    fullChainPoints(model_, s.q, expected);
    EXPECT_LT((from_psi - expected).cwiseAbs().maxCoeff(), 1e-12) << "seed " << seed;
    VecX theta(n - 1), theta_expected(n - 1);
    jointAngles(d.psi, theta);
    fullJoints(n, s.q, theta_expected);
    for (int j = 0; j < n - 1; ++j) EXPECT_NEAR(std::remainder(theta(j) - theta_expected(j), 2 * M_PI), 0.0, 1e-12);
  }
}

// The torques fed to the true forward dynamics (H psiddot = Q(tau) - c) reproduce the commanded
// symmetric acceleration; the net torque sum_k Q_k (= dL/dt) vanishes; mirrored joints carry the
// same torque.
TEST_P(SymmetricDynamicsTest, TorquesReproduceTheMotionOnTheTrueDynamics) {
  const int n = dyn_.n, N = dyn_.N;
  FloatingData fd(dyn_.chain);
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    const State s = randomState(N, seed);
    SymmetricDynamicsData d(dyn_);
    VecX tau(N);
    const double residual = symmetricTorques(dyn_, d, s.q, s.qd, s.qdd, tau);
    const double scale = 1.0 + d.tau_full.cwiseAbs().maxCoeff();
    EXPECT_LT(std::abs(residual), 1e-12 * scale) << "seed " << seed;
    for (int j = 1; j <= n - 1; ++j) EXPECT_NEAR(d.tau_full(j - 1), d.tau_full(n - j - 1), 1e-12 * scale) << j;
    EXPECT_EQ(tau, d.tau_full.head(N));
    VecX psidd(n);
    forwardDynamics(dyn_.chain, fd, d.psi, d.psid, d.tau_full, psidd);
    EXPECT_LT((psidd - dyn_.S_q * s.qdd).cwiseAbs().maxCoeff(), 1e-9) << "seed " << seed;
  }
}

// At rest the torques are H-linear in qddot; with qddot = 0 they are the velocity-product terms.
TEST_P(SymmetricDynamicsTest, TorquesAreLinearInAcceleration) {
  const int N = dyn_.N;
  const State s = randomState(N, 21);
  SymmetricDynamicsData d(dyn_);
  VecX t1(N), t2(N), t0(N);
  symmetricTorques(dyn_, d, s.q, s.qd, s.qdd, t1);
  symmetricTorques(dyn_, d, s.q, s.qd, 2.0 * s.qdd, t2);
  symmetricTorques(dyn_, d, s.q, s.qd, VecX::Zero(N), t0);
  EXPECT_LT((t2 - t1 - (t1 - t0)).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + t1.cwiseAbs().maxCoeff()));
}

TEST_P(SymmetricDynamicsTest, DerivativesMatchFiniteDifferences) {
  const int N = dyn_.N;
  const State s = randomState(N, 31);
  SymmetricDynamicsData d(dyn_);
  VecX tau(N), tp(N), tm(N);
  MatX A(N, N), B(N, N), C(N, N);
  symmetricTorqueDerivatives(dyn_, d, s.q, s.qd, s.qdd, tau, A, B, C);
  const double h = 1e-6;
  const MatX* blocks[3] = {&A, &B, &C};
  for (int which = 0; which < 3; ++which) {
    for (int i = 0; i < N; ++i) {
      State p = s, m = s;
      VecX& vp = which == 0 ? p.q : which == 1 ? p.qd : p.qdd;
      VecX& vm = which == 0 ? m.q : which == 1 ? m.qd : m.qdd;
      vp(i) += h;
      vm(i) -= h;
      symmetricTorques(dyn_, d, p.q, p.qd, p.qdd, tp);
      symmetricTorques(dyn_, d, m.q, m.qd, m.qdd, tm);
      const VecX fd = (tp - tm) / (2.0 * h);
      const double scale = 1.0 + blocks[which]->cwiseAbs().maxCoeff();
      EXPECT_LT((fd - blocks[which]->col(i)).cwiseAbs().maxCoeff(), 1e-6 * scale) << "block " << which << " col " << i;
    }
  }
  VecX tau2(N);
  symmetricTorques(dyn_, d, s.q, s.qd, s.qdd, tau2);
  EXPECT_EQ(tau, tau2);
}

std::string name(const ::testing::TestParamInfo<std::tuple<int, Dist>>& info) {
  return std::string(distName(std::get<1>(info.param))) + "_n" + std::to_string(std::get<0>(info.param));
}

INSTANTIATE_TEST_SUITE_P(Chains, SymmetricDynamicsTest,
                         ::testing::Combine(::testing::Values(2, 3, 4, 5, 12, 13, 41),
                                            ::testing::Values(Dist::Homogeneous, Dist::Table1, Dist::Random)),
                         name);

// Power balance: with no external forces, the joint torques' power sum_j tau_j thetadot_j equals
// dT/dt, T = 1/2 psidot^T H psidot (kinetic energy of the true chain, docs/physics.md §7), along the motion
// q(t) = q + qdot t + qddot t^2 / 2 (dT/dt by central differences).
TEST_P(SymmetricDynamicsTest, PowerBalance) {
  const int n = dyn_.n, N = dyn_.N;
  const State s = randomState(N, 41);
  SymmetricDynamicsData d(dyn_);
  FloatingData fd(dyn_.chain);
  VecX tau(N), thetadot(n - 1);
  symmetricTorques(dyn_, d, s.q, s.qd, s.qdd, tau);
  fullJoints(n, s.qd, thetadot);
  const double power = d.tau_full.dot(thetadot);
  auto energy = [&](double t) {
    const VecX qt = s.q + s.qd * t + 0.5 * s.qdd * t * t, qdt = s.qd + s.qdd * t;
    SymmetricDynamicsData e(dyn_);
    symmetricAngles(dyn_, e, qt, qdt, s.qdd);
    return kineticEnergy(dyn_.chain, fd, e.psi, e.psid);
  };
  const double h = 1e-5;
  EXPECT_NEAR(power, (energy(h) - energy(-h)) / (2 * h), 1e-7 * (1.0 + std::abs(power)));
}

}  // namespace
}  // namespace symdock
