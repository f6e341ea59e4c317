// Tests of the free-floating multibody dynamics and the simulator (docs/physics.md §7).
#include "dynamics/multibody.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"

#include <gtest/gtest.h>

#include <optional>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

using namespace symdock;

namespace {

constexpr double kPi = std::numbers::pi;

ChainModel table1() {
  ChainModel chain;
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02}, {0.3, 1.011, 0.0232, 0.5, 0.02},
                 {0.3, 1.168, 0.0255, 0.5, 0.02}, {0.3, 1.182, 0.0263, 0.573, 0.02}};
  return chain;
}

ChainModel randomChain(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> len(0.2, 0.5), mass(0.5, 2.0), inertia(0.005, 0.05), com(0.3, 0.7);
  ChainModel chain;
  for (int i = 0; i < n; ++i) chain.links.push_back({len(gen), mass(gen), inertia(gen), com(gen), 0.0});
  return chain;
}

struct ChainCase {
  std::string name;
  ChainModel chain;
  bool symmetric;
};

ChainCase makeCase(const std::string& kind, int n) {
  if (kind == "table1") return {"table1", table1(), false};
  if (kind == "table1sym") return {"table1sym", makeSymmetricModel(table1()).symmetricChain(), true};
  const ChainModel raw = randomChain(n, 1000u + static_cast<unsigned>(n));
  if (kind == "sym") return {"sym" + std::to_string(n), makeSymmetricModel(raw).symmetricChain(), true};
  return {"asym" + std::to_string(n), raw, false};
}

struct CaseParam {
  std::string kind;
  int n;
};

std::string caseName(const testing::TestParamInfo<CaseParam>& info) {
  return info.param.kind == "table1" || info.param.kind == "table1sym" ? info.param.kind
                                                                      : info.param.kind + std::to_string(info.param.n);
}

/// A symmetric "W/M" zig-zag posture q0 (the paper's (-120, 120, -120) deg for four links).
VecX zigzagQ(int N) {
  VecX q(N);
  for (int i = 0; i < N; ++i) q(i) = (i % 2 == 0 ? -1.0 : 1.0) * 120.0 * kDegToRad;
  return q;
}

VecX initialTheta(int n) {
  VecX theta(n - 1);
  fullJoints(n, zigzagQ(halfCount(n)), theta);
  return theta;
}

/// thetadot_j(t) = A sin(w_j t + phi_j) and its integral.
struct SineRates {
  VecX amp, w, phase;
  explicit SineRates(int m, double a = 0.04) : amp(VecX::Constant(m, a)), w(m), phase(m) {
    for (int j = 0; j < m; ++j) {
      w(j) = 0.3 + 0.07 * j;
      phase(j) = 0.4 * j;
      if (j % 2 == 1) amp(j) = -a;
    }
  }
  void rate(double t, RefVec out) const {
    for (Eigen::Index j = 0; j < out.size(); ++j) out(j) = amp(j) * std::sin(w(j) * t + phase(j));
  }
  VecX integral(double t) const {  // int_0^t rate
    VecX out(amp.size());
    for (Eigen::Index j = 0; j < out.size(); ++j)
      out(j) = -amp(j) / w(j) * (std::cos(w(j) * t + phase(j)) - std::cos(phase(j)));
    return out;
  }
  RateSchedule schedule() const {
    return [this](double t, RefVec out) { rate(t, out); };
  }
};

/// Schedule over the full joints from symmetric q-rates (fullJoints), allocation free.
struct SymmetricSineRates {
  SineRates q;
  int n;
  SymmetricSineRates(int n_links, double a) : q(halfCount(n_links), a), n(n_links) {}
  RateSchedule schedule() const {
    return [this](double t, RefVec out) {
      const int N = halfCount(n);
      for (int j = 1; j <= N; ++j) {
        const double r = q.amp(j - 1) * std::sin(q.w(j - 1) * t + q.phase(j - 1));
        out(j - 1) = r;
        out(n - j - 1) = r;
      }
    };
  }
};

VecX randomVector(int size, std::mt19937& gen, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VecX v(size);
  for (int i = 0; i < size; ++i) v(i) = u(gen);
  return v;
}

VecX randomPosture(int n, std::mt19937& gen) {
  VecX psi(n);
  absoluteAngles(randomVector(1, gen, kPi)(0), initialTheta(n) + randomVector(n - 1, gen, 0.5), psi);
  return psi;
}

class DynamicsTest : public testing::TestWithParam<CaseParam> {
 protected:
  void SetUp() override {
    c_ = makeCase(GetParam().kind, GetParam().n);
    n_ = c_.chain.numLinks();
  }
  ChainCase c_;
  int n_ = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Multibody quantities

TEST_P(DynamicsTest, MassMatrixIsSymmetricPositiveDefinite) {
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  std::mt19937 gen(7);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    computeMassMatrix(model, data, psi);
    EXPECT_LT((data.H - data.H.transpose()).norm(), 1e-15 * data.H.norm());
    const Eigen::SelfAdjointEigenSolver<MatX> eig(data.H);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    EXPECT_LE(eig.eigenvalues().maxCoeff(), model.inertia_scale * (1.0 + 1e-12));
    EXPECT_NEAR(data.H.trace(), model.inertia_scale, 1e-12 * model.inertia_scale);
  }
}

TEST_P(DynamicsTest, KineticEnergyMatchesFiniteDifferenceLinkVelocities) {
  const FloatingChain model(c_.chain);
  FloatingData data(model), data_p(model), data_m(model);
  std::mt19937 gen(11);
  const double h = 1e-5;  // central differences: error O(h^2) ~ 1e-10 relative
  for (int trial = 0; trial < 10; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    const VecX psidot = randomVector(n_, gen, 0.5);
    const double T = kineticEnergy(model, data, psi, psidot);
    computePositions(model, data_p, psi + h * psidot);
    computePositions(model, data_m, psi - h * psidot);
    double T_fd = 0.0;
    for (int i = 0; i < n_; ++i) {
      const Vec2 v = (data_p.centres.col(i) - data_m.centres.col(i)) / (2.0 * h);
      T_fd += 0.5 * model.m(i) * v.squaredNorm() + 0.5 * model.I(i) * psidot(i) * psidot(i);
    }
    EXPECT_NEAR(T, T_fd, 1e-8 * T);
    // The same from the analytic link velocities, and the CoM stays at the origin.
    computeVelocities(model, data, psi, psidot);
    EXPECT_NEAR(T, kineticEnergyFromLinks(model, data, psidot), 1e-13 * T);
    EXPECT_LT(centreOfMass(c_.chain, data.points).norm(), 1e-15);
    Points2 points;
    jointPositions(c_.chain, psi, points);
    EXPECT_LT((points - data.points).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT(linearMomentum(model, data).norm(), 1e-14);
  }
}

TEST_P(DynamicsTest, MomentumRowIsOrderNAndMatchesH) {
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  std::mt19937 gen(13);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    const VecX psidot = randomVector(n_, gen, 0.5);
    computeMassMatrix(model, data, psi);
    const VecX row = data.H.colwise().sum().transpose();
    computeMomentumRow(model, data, psi);
    EXPECT_LT((data.h - row).lpNorm<Eigen::Infinity>(), 1e-14 * model.inertia_scale);
    const double L = angularMomentum(model, data, psi, psidot);
    computeVelocities(model, data, psi, psidot);
    EXPECT_NEAR(L, angularMomentumFromLinks(model, data, psidot), 1e-14 * model.inertia_scale);
  }
}

TEST_P(DynamicsTest, LagrangeEquationsMatchNumericalLagrangian) {
  const FloatingChain model(c_.chain);
  FloatingData data(model), work(model);
  std::mt19937 gen(17);
  const double h = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    const VecX psidot = randomVector(n_, gen, 0.5);
    const VecX tau = randomVector(n_ - 1, gen, 0.2);
    // dT/dpsi_k and d/dt(dT/dpsidot) = dH/dt psidot + H psiddot by central differences.
    VecX dTdpsi(n_);
    for (int k = 0; k < n_; ++k) {
      VecX pp = psi, pm = psi;
      pp(k) += h;
      pm(k) -= h;
      dTdpsi(k) = (kineticEnergy(model, work, pp, psidot) - kineticEnergy(model, work, pm, psidot)) / (2.0 * h);
    }
    computeMassMatrix(model, work, psi + h * psidot);
    const MatX Hp = work.H;
    computeMassMatrix(model, work, psi - h * psidot);
    const VecX Hdot_psidot = (Hp - work.H) / (2.0 * h) * psidot;
    const VecX c_num = Hdot_psidot - dTdpsi;
    computeBiasForces(model, data, psi, psidot);
    const double scale = model.inertia_scale * psidot.squaredNorm();
    EXPECT_LT((data.c - c_num).lpNorm<Eigen::Infinity>(), 1e-7 * scale) << "c = " << data.c.transpose()
                                                                        << "\nnum = " << c_num.transpose();
    // Full residual of Lagrange's equations with the generalised forces of tau.
    VecX psiddot(n_);
    forwardDynamics(model, data, psi, psidot, tau, psiddot);
    VecX Q(n_);
    generalizedForces(tau, Q);
    computeMassMatrix(model, work, psi);
    const VecX residual = work.H * psiddot + Hdot_psidot - dTdpsi - Q;
    EXPECT_LT(residual.lpNorm<Eigen::Infinity>(), 1e-7 * (scale + tau.norm()));
    // Power: Q . psidot = tau . thetadot, and the torques are internal: sum Q = 0.
    VecX thetadot(n_ - 1);
    jointAngles(psidot, thetadot);
    EXPECT_NEAR(Q.dot(psidot), tau.dot(thetadot), 1e-15);
    EXPECT_NEAR(Q.sum(), 0.0, 1e-15);
    // dL/dt = 1^T (H psiddot + Hdot psidot) = 0: internal torques keep the angular momentum.
    EXPECT_NEAR((work.H * psiddot + Hdot_psidot).sum(), 0.0, 1e-7 * (scale + tau.norm()));
  }
}

TEST_P(DynamicsTest, AttitudeMapOrderNMatchesTextbook) {
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  std::mt19937 gen(19);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    const VecX thetadot = randomVector(n_ - 1, gen, 0.3);
    VecX psidot(n_);
    attitudeRates(model, data, psi, thetadot, psidot);
    attitudeMatrixTextbook(model, data, psi);
    const VecX ref = data.G * thetadot;
    EXPECT_LT((psidot - ref).lpNorm<Eigen::Infinity>(), 1e-14);
    EXPECT_NEAR(angularMomentum(model, data, psi, psidot), 0.0, 1e-15 * model.inertia_scale);
    VecX td(n_ - 1);
    jointAngles(psidot, td);
    EXPECT_LT((td - thetadot).lpNorm<Eigen::Infinity>(), 1e-15);
    // Non-zero momentum: 1^T H psidot = L.
    attitudeRates(model, data, psi, thetadot, psidot, 0.37);
    EXPECT_NEAR(angularMomentum(model, data, psi, psidot), 0.37, 1e-14);
  }
}

TEST_P(DynamicsTest, GeneralizedJacobianOrderNMatchesTextbookAndVelocity) {
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  std::mt19937 gen(23);
  PlanarJacobian J, J_ref, J_sym;
  const MatX E = symmetricSelection(n_);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX psi = randomPosture(n_, gen);
    generalizedJacobian(model, data, psi, J);
    generalizedJacobianTextbook(model, data, psi, J_ref);
    EXPECT_LT((J - J_ref).cwiseAbs().maxCoeff(), 1e-14);
    symmetricGeneralizedJacobian(model, data, psi, J_sym);
    EXPECT_LT((J_sym - J * E).cwiseAbs().maxCoeff(), 1e-14);
    const VecX thetadot = randomVector(n_ - 1, gen, 0.3);
    VecX psidot(n_);
    attitudeRates(model, data, psi, thetadot, psidot);
    computeVelocities(model, data, psi, psidot);
    EXPECT_LT((data.v_A - J * thetadot).norm(), 1e-14);
  }
}

TEST_P(DynamicsTest, GeneralizedJacobianMatchesIntegratedMotion) {
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  SimulatorOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  Simulator sim(c_.chain, opt);
  const VecX theta0 = initialTheta(n_);
  const double psi1 = 0.3, rate = 0.1, dt = 0.01;
  VecX psi(n_);
  absoluteAngles(psi1, theta0, psi);
  PlanarJacobian J;
  generalizedJacobian(model, data, psi, J);
  for (int j = 0; j < n_ - 1; ++j) {
    Vec2 ends[2];
    for (int s = 0; s < 2; ++s) {
      VecX cmd = VecX::Zero(n_ - 1);
      cmd(j) = (s == 0 ? rate : -rate);
      sim.resetFromJoints(psi1, theta0, cmd);
      ASSERT_EQ(sim.advance(dt, cmd).status, SimStatus::Reached);
      ends[s] = sim.endA();
    }
    // Central difference: the second-order terms are even in the rate and cancel; the remaining
    // error is O((rate dt)^2) ~ 1e-6 relative plus the integration error ~ 1e-12 m / (2 rate dt).
    const Vec2 fd = (ends[0] - ends[1]) / (2.0 * rate * dt);
    EXPECT_LT((fd - J.col(j)).norm(), 1e-5 * (1.0 + J.col(j).norm())) << "joint " << j;
  }
}

TEST_P(DynamicsTest, SymmetricJacobianEqualsSymmetricModel) {
  if (!c_.symmetric) GTEST_SKIP() << "symmetric chains only";
  const SymmetricModel sm = makeSymmetricModel(c_.chain);
  SymmetricData sd(sm);
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  std::mt19937 gen(29);
  PlanarJacobian J_sym;
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = zigzagQ(sm.N) + randomVector(sm.N, gen, 0.4);
    computeJacobian(sm, sd, q);
    VecX psi(n_);
    postureAngles(sm, q, psi);  // inertial frame = reference frame
    symmetricGeneralizedJacobian(model, data, psi, J_sym);
    EXPECT_LT((J_sym - sd.J_v).cwiseAbs().maxCoeff(), 1e-13);
    computePositions(model, data, psi);
    EXPECT_LT((data.p_A - sd.p_A).norm(), 1e-14);
    // Rotated structure: J*_sym = R(alpha) J_v.
    const double alpha = randomVector(1, gen, kPi)(0);
    symmetricGeneralizedJacobian(model, data, psi.array() + alpha, J_sym);
    EXPECT_LT((J_sym - rotation(alpha) * sd.J_v).cwiseAbs().maxCoeff(), 1e-13);
  }
}

// ---------------------------------------------------------------------------------------------
// Kinematic drive

TEST_P(DynamicsTest, KinematicDriveConservesMomentaOver60s) {
  Simulator sim(c_.chain);  // Adams, rtol 1e-10
  const SineRates rates(n_ - 1);
  const VecX theta0 = initialTheta(n_);
  VecX td0(n_ - 1);
  rates.rate(0.0, td0);
  sim.resetFromJoints(0.2, theta0, td0);
  const Trace trace = sim.replay(rates.schedule(), 60.0, 0.5);
  ASSERT_EQ(trace.status.status, SimStatus::Reached) << trace.status.message;
  ASSERT_EQ(trace.t.size(), 121u);
  EXPECT_DOUBLE_EQ(trace.t.back(), 60.0);
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  double max_L = 0, max_p = 0, max_com = 0, max_theta = 0;
  for (std::size_t i = 0; i < trace.t.size(); ++i) {
    computeVelocities(model, data, trace.psi[i], trace.psidot[i]);
    max_L = std::max({max_L, std::abs(trace.L[i]), std::abs(angularMomentumFromLinks(model, data, trace.psidot[i]))});
    max_p = std::max(max_p, trace.p[i].norm());
    Points2 points;
    jointPositions(c_.chain, trace.psi[i], points);
    max_com = std::max(max_com, centreOfMass(c_.chain, points).norm());
    max_theta = std::max(max_theta, (trace.theta[i] - theta0 - rates.integral(trace.t[i])).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(max_L, 1e-9);
  EXPECT_LT(max_p, 1e-9);
  EXPECT_LT(max_com, 1e-12);
  EXPECT_LT(max_theta, 1e-7);  // the joints follow the commanded rates (integration accuracy)
  RecordProperty("max_L", std::to_string(max_L));
  RecordProperty("max_theta_err", std::to_string(max_theta));
  std::printf("[ %s ] max|L| = %.2e, max|p| = %.2e, max|CoM| = %.2e, max theta err = %.2e, steps = %ld\n",
              c_.name.c_str(), max_L, max_p, max_com, max_theta, sim.stats().steps);
}

TEST_P(DynamicsTest, SymmetricChainUnderSymmetricRatesDoesNotRotate) {
  if (!c_.symmetric) GTEST_SKIP() << "symmetric chains only";
  const SymmetricModel sm = makeSymmetricModel(c_.chain);
  const SymmetricSineRates rates(n_, 0.04);
  const VecX q0 = zigzagQ(sm.N);
  VecX psi0(n_);
  postureAngles(sm, q0, psi0);
  VecX td0(n_ - 1), psidot0(n_);
  rates.schedule()(0.0, td0);
  const FloatingChain model(c_.chain);
  FloatingData data(model);
  attitudeRates(model, data, psi0, td0, psidot0);
  Simulator sim(c_.chain);
  sim.reset(psi0, psidot0);
  const Trace trace = sim.replay(rates.schedule(), 30.0, 0.5);
  ASSERT_EQ(trace.status.status, SimStatus::Reached) << trace.status.message;
  Points2 points;
  jointPositions(c_.chain, psi0, points);
  const double angle0 = measuredFrame(c_.chain, points).angle;
  double max_rot = 0, max_endA = 0;
  for (std::size_t i = 0; i < trace.t.size(); ++i) {
    jointPositions(c_.chain, trace.psi[i], points);
    const ReferenceFrame frame = measuredFrame(c_.chain, points);
    max_rot = std::max(max_rot, std::abs(std::remainder(frame.angle - angle0, 2.0 * kPi)));
    const VecX q = q0 + rates.q.integral(trace.t[i]);
    max_endA = std::max(max_endA, (frame.toFrame(trace.p_A[i]) - endA(sm, q)).norm());
    // ... and in the inertial frame too, since the frame does not rotate.
    max_endA = std::max(max_endA, (trace.p_A[i] - endA(sm, q)).norm());
  }
  EXPECT_LT(max_rot, 1e-9);
  EXPECT_LT(max_endA, 1e-9);
  std::printf("[ %s ] symmetric motion: max frame rotation = %.2e rad, max end A error = %.2e m\n", c_.name.c_str(),
              max_rot, max_endA);
}

TEST_P(DynamicsTest, ZeroOrderHoldAdvanceMatchesPiecewiseReplay) {
  const double dT = 0.4;
  const int steps = 10;
  PiecewiseConstantRates pw;
  pw.rates.resize(n_ - 1, steps);
  std::mt19937 gen(31);
  for (int k = 0; k < steps; ++k) {
    pw.times.push_back(k * dT);
    pw.rates.col(k) = randomVector(n_ - 1, gen, 0.1);
  }
  const VecX theta0 = initialTheta(n_);
  Simulator a(c_.chain), b(c_.chain);
  a.resetFromJoints(0.1, theta0, pw.rates.col(0));
  b.resetFromJoints(0.1, theta0, pw.rates.col(0));
  for (int k = 0; k < steps; ++k) {
    const StepStatus st = a.advance(dT, pw.rates.col(k));
    ASSERT_EQ(st.status, SimStatus::Reached) << st.message;
    EXPECT_NEAR(a.t(), (k + 1) * dT, 1e-12);
  }
  const Trace trace = b.replay(pw, steps * dT, dT);
  ASSERT_EQ(trace.status.status, SimStatus::Reached);
  EXPECT_LT((a.psi() - trace.psi.back()).lpNorm<Eigen::Infinity>(), 1e-9);
  // Joints: theta = theta0 + sum of rate * dT exactly up to the integration error.
  const VecX expected = theta0 + pw.rates.rowwise().sum() * dT;
  EXPECT_LT((a.theta() - expected).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT(std::abs(a.angularMomentum()), 1e-12);
}

TEST_P(DynamicsTest, EventsStopAtTheCrossingAndTimeLimit) {
  // Constant rates: theta_1(t) = theta_1(0) + r t crosses theta_1(0) + 0.05 at t = 0.05 / r.
  const VecX theta0 = initialTheta(n_);
  const double r = 0.02, target = theta0(0) + 0.05;
  SimulatorOptions opt;
  opt.time_limit = 10.0;
  opt.events.push_back([target](double, const RefVecConst& psi, const RefVecConst&, const FloatingData&) {
    return (psi(0) - psi(1)) - target;
  });
  opt.events.push_back([](double t, const RefVecConst&, const RefVecConst&, const FloatingData&) { return t - 100.0; });
  Simulator sim(c_.chain, opt);
  const VecX cmd = VecX::Constant(n_ - 1, r);
  sim.resetFromJoints(0.0, theta0, cmd);
  StepStatus st;
  int samples = 0;
  do {
    st = sim.advance(0.4, cmd);
    ++samples;
  } while (st.status == SimStatus::Reached);
  EXPECT_EQ(st.status, SimStatus::Event);
  EXPECT_EQ(st.event, 0);
  EXPECT_NEAR(st.t, 0.05 / r, 1e-8);
  EXPECT_NEAR(sim.theta()(0), target, 1e-9);
  EXPECT_EQ(samples, 7);  // 2.5 s lies in the 7th sample of 0.4 s
  // Continue: the next events are the time limit at 10 s (the t = 100 event never fires).
  do {
    st = sim.advance(0.4, cmd);
  } while (st.status == SimStatus::Reached);
  EXPECT_EQ(st.status, SimStatus::TimeLimit);
  EXPECT_DOUBLE_EQ(sim.t(), 10.0);
  EXPECT_EQ(sim.advance(0.4, cmd).status, SimStatus::TimeLimit);
}

// ---------------------------------------------------------------------------------------------
// Torque drive

TEST_P(DynamicsTest, TorqueDriveEnergyBalanceAndMomenta) {
  // T - T0 - W is a first integral of the augmented ODE, so numerically it holds to the global
  // integration error, which accumulates over the ~1e3 BDF steps: ~1e-7 relative at the default
  // rtol 1e-10, ~1e-10 at rtol 1e-12. The 1e-8 check therefore runs at rtol 1e-12, atol 1e-15;
  // the default tolerances are checked at 1e-6 and must be clearly worse (the gap is numerical).
  for (ServoMode mode : {ServoMode::Rate, ServoMode::Position}) {
    double rel[2] = {0, 0};
    for (int tight = 0; tight < 2; ++tight) {
      SimulatorOptions opt;
      opt.drive = Drive::Torque;
      opt.servo.mode = mode;
      if (tight == 1) {
        opt.rtol = 1e-12;
        opt.atol = 1e-15;
      }
      Simulator sim(c_.chain, opt);  // BDF
      const SineRates rates(n_ - 1, 0.1);
      // Start at rest: the servos have to accelerate the joints (a large energy exchange).
      sim.resetFromJoints(0.2, initialTheta(n_), VecX::Zero(n_ - 1));
      const Trace trace = sim.replay(rates.schedule(), 10.0, 0.25);
      ASSERT_EQ(trace.status.status, SimStatus::Reached) << trace.status.message;
      double T_max = 0, max_err = 0, max_L = 0, max_p = 0;
      for (std::size_t i = 0; i < trace.t.size(); ++i) T_max = std::max(T_max, trace.T[i]);
      for (std::size_t i = 0; i < trace.t.size(); ++i) {
        max_err = std::max(max_err, std::abs(trace.T[i] - trace.T[0] - trace.W[i]));
        max_L = std::max(max_L, std::abs(trace.L[i]));
        max_p = std::max(max_p, trace.p[i].norm());
      }
      ASSERT_GT(T_max, 0.0);
      rel[tight] = max_err / T_max;
      EXPECT_LT(rel[tight], tight ? 1e-8 : 1e-6) << "T_max = " << T_max;
      // L is a first integral too (the joint torques are internal, sum Q = 0): conserved to the
      // integration accuracy, measured <= 7e-10 at rtol 1e-10 and <= 5e-12 at rtol 1e-12 (n <= 12).
      EXPECT_LT(max_L, tight ? 1e-10 : 5e-9);
      EXPECT_LT(max_p, 1e-12);  // structural: zero to round-off
      std::printf("[ %s ] torque drive (%s servo, kp = %.3g, rtol %.0e): max|T - T0 - W| / T_max = %.2e, "
                  "max|L| = %.2e, max|p| = %.2e, steps = %ld\n",
                  c_.name.c_str(), mode == ServoMode::Rate ? "rate" : "position", sim.kp(),
                  opt.rtol.value_or(kCvodesRtol), rel[tight], max_L, max_p, sim.stats().steps);
    }
    EXPECT_LT(rel[1], rel[0]);
  }
}

TEST_P(DynamicsTest, StiffRateServoAgreesWithKinematicDrive) {
  const SineRates rates(n_ - 1, 0.04);
  const VecX theta0 = initialTheta(n_);
  VecX td0(n_ - 1);
  rates.rate(0.0, td0);
  Simulator kin(c_.chain);
  kin.resetFromJoints(0.2, theta0, td0);
  const Trace ref = kin.replay(rates.schedule(), 20.0, 1.0);
  ASSERT_EQ(ref.status.status, SimStatus::Reached);
  double err[2] = {0, 0}, theta_err[2] = {0, 0};
  const double ts[2] = {kDefaultServoTimeConstant, 0.1 * kDefaultServoTimeConstant};
  for (int g = 0; g < 2; ++g) {
    SimulatorOptions opt;
    opt.drive = Drive::Torque;
    opt.servo.time_constant = ts[g];
    Simulator sim(c_.chain, opt);
    sim.resetFromJoints(0.2, theta0, td0);  // consistent initial rates: no start-up transient
    const Trace trace = sim.replay(rates.schedule(), 20.0, 1.0);
    ASSERT_EQ(trace.status.status, SimStatus::Reached) << trace.status.message;
    for (std::size_t i = 0; i < trace.t.size(); ++i) {
      err[g] = std::max(err[g], (trace.p_A[i] - ref.p_A[i]).norm());
      theta_err[g] = std::max(theta_err[g], (trace.theta[i] - ref.theta[i]).lpNorm<Eigen::Infinity>());
    }
  }
  // A rate servo with time constant <= tau_s lags the commanded rate by about tau_s * thetaddot,
  // so the joint angles drift by at most ~tau_s * (max thetadot change) = tau_s * 2 * 0.04 rad
  // (plus the Coriolis disturbance c/kp of the same order), and end A by that times the chain
  // length.
  const double length = c_.chain.totalLength();
  EXPECT_LT(theta_err[0], ts[0] * 2.0 * 0.04 * 2.0);
  EXPECT_LT(err[0], ts[0] * 2.0 * 0.04 * 2.0 * length);
  // The disagreement is servo lag: ten times stiffer servos, about ten times closer.
  EXPECT_LT(err[1], 0.2 * err[0]);
  EXPECT_GT(err[1], 0.02 * err[0]);
  std::printf("[ %s ] rate servo vs kinematic drive: end A %.2e m (tau_s %.0e s), %.2e m (tau_s %.0e s); "
              "theta %.2e, %.2e rad\n",
              c_.name.c_str(), err[0], ts[0], err[1], ts[1], theta_err[0], theta_err[1]);
}

TEST_P(DynamicsTest, TorqueLimitsSaturateAndKeepTheBalance) {
  SimulatorOptions opt;
  opt.drive = Drive::Torque;
  opt.rtol = 1e-12;  // for the 1e-8 energy balance (see TorqueDriveEnergyBalanceAndMomenta)
  opt.atol = 1e-15;
  const double limit = 1e-3;
  opt.servo.max_torque = limit;
  Simulator sim(c_.chain, opt);
  sim.resetFromJoints(0.0, initialTheta(n_), VecX::Zero(n_ - 1));
  const VecX cmd = VecX::Constant(n_ - 1, 0.2);
  ASSERT_EQ(sim.advance(0.05, cmd).status, SimStatus::Reached);
  const VecX tau = sim.torque();
  EXPECT_LE(tau.cwiseAbs().maxCoeff(), limit * (1.0 + 1e-15));
  EXPECT_NEAR(tau.cwiseAbs().maxCoeff(), limit, 1e-15);  // saturated: far from the commanded rate
  EXPECT_LT((sim.thetadot() - cmd).cwiseAbs().minCoeff(), 0.2);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(sim.advance(0.4, cmd).status, SimStatus::Reached);
  const double T = sim.kineticEnergy();
  EXPECT_NEAR(T, sim.work(), 1e-8 * std::max(T, 1e-12));
  EXPECT_LT(std::abs(sim.angularMomentum()), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Chains, DynamicsTest,
                         testing::Values(CaseParam{"table1", 4}, CaseParam{"table1sym", 4}, CaseParam{"sym", 2},
                                         CaseParam{"asym", 2}, CaseParam{"sym", 3}, CaseParam{"asym", 3},
                                         CaseParam{"asym", 4}, CaseParam{"sym", 5}, CaseParam{"asym", 5},
                                         CaseParam{"sym", 12}, CaseParam{"asym", 12}),
                         caseName);

// ---------------------------------------------------------------------------------------------
// API contract

TEST(Simulator, RejectsBadArguments) {
  Simulator sim(table1());
  EXPECT_THROW(sim.advance(0.4, VecX::Zero(2)), std::invalid_argument);
  EXPECT_THROW(sim.advance(-1.0, VecX::Zero(3)), std::invalid_argument);
  EXPECT_THROW(sim.reset(VecX::Zero(3), VecX::Zero(4)), std::invalid_argument);
  EXPECT_THROW(sim.torque(), std::logic_error);
  SimulatorOptions opt;
  opt.drive = Drive::Torque;
  opt.servo.kd = 1.0;  // rate servo has no kd
  EXPECT_THROW(Simulator(table1(), opt), std::invalid_argument);
}

TEST(Simulator, DefaultGainsFollowTheInertiaScale) {
  SimulatorOptions opt;
  opt.drive = Drive::Torque;
  const FloatingChain model(table1());
  Simulator rate(table1(), opt);
  EXPECT_DOUBLE_EQ(rate.kp(), model.inertia_scale / kDefaultServoTimeConstant);
  opt.servo.mode = ServoMode::Position;
  Simulator pos(table1(), opt);
  EXPECT_DOUBLE_EQ(pos.kp(), model.inertia_scale / (kDefaultServoTimeConstant * kDefaultServoTimeConstant));
  EXPECT_DOUBLE_EQ(pos.kd(), 2.0 * model.inertia_scale / kDefaultServoTimeConstant);
}

TEST(Simulator, IntegratorFailureIsAStatus) {
  // The kinematic drive's default integrator (ARKODE) and CVODES' Adams alike.
  for (const auto& [method, flag] : {std::pair{IntegrationMethod::Auto, "ARK_TOO_MUCH_WORK"},
                                     std::pair{IntegrationMethod::Adams, "CV_TOO_MUCH_WORK"}}) {
    SimulatorOptions opt;
    opt.max_steps = 3;
    opt.method = method;
    Simulator sim(table1(), opt);
    sim.resetFromJoints(0.0, initialTheta(4), VecX::Constant(3, 0.1));
    const StepStatus st = sim.advance(100.0, VecX::Constant(3, 0.1));
    EXPECT_EQ(st.status, SimStatus::Failure);
    EXPECT_NE(st.message.find(flag), std::string::npos) << st.message;
  }
}

TEST(Simulator, HeldCommandsWithDenseOutputsAgreeWithATightReference) {
  // A resolved-rate-like flight: 24 holds of 0.4 s, each with its own command, traced every 0.05 s.
  // The default kinematic integrator (Runge-Kutta) with the trace points as dense output
  // (advance(..., hold_end)) and with a step ending at each, and CVODES' Adams at rtol 1e-10 (a step
  // ending at each), against Adams at rtol 1e-13: the attitude and every traced angle agree, and
  // the dense flight takes fewer steps.
  auto fly = [](IntegrationMethod method, std::optional<double> rtol, bool dense, long* steps) {
    SimulatorOptions opt;
    opt.method = method;
    opt.rtol = rtol;
    if (rtol) opt.atol = *rtol * 1e-2;
    Simulator sim(table1(), opt);
    sim.resetFromJoints(0.2, initialTheta(4), VecX::Zero(3));
    std::vector<VecX> trace;
    long total = 0;
    for (int k = 0; k < 24; ++k) {
      const VecX command = (VecX(3) << 0.3 * std::sin(0.7 * k), -0.4 * std::cos(0.3 * k), 0.25 * std::sin(1.1 * k + 0.5)).finished();
      const double t0 = sim.t(), hold = 0.4;
      for (int j = 1; j <= 8; ++j) {
        const double t_next = t0 + hold * j / 8.0;
        const StepStatus st = dense ? sim.advance(t_next - sim.t(), command, t0 + hold) : sim.advance(t_next - sim.t(), command);
        EXPECT_EQ(st.status, SimStatus::Reached);
        trace.push_back(sim.psi());
      }
      total += sim.stats().steps;  // counted from the hold's restart
    }
    if (steps) *steps = total;
    return trace;
  };
  const std::vector<VecX> reference = fly(IntegrationMethod::Adams, 1e-13, false, nullptr);
  long dense_steps = 0, landed_steps = 0, adams_steps = 0;
  const std::vector<VecX> dense = fly(IntegrationMethod::Auto, std::nullopt, true, &dense_steps);
  const std::vector<VecX> landed = fly(IntegrationMethod::Auto, std::nullopt, false, &landed_steps);
  const std::vector<VecX> adams = fly(IntegrationMethod::Adams, std::nullopt, false, &adams_steps);
  double dense_error = 0.0, landed_error = 0.0, adams_error = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    dense_error = std::max(dense_error, (dense[i] - reference[i]).cwiseAbs().maxCoeff());
    landed_error = std::max(landed_error, (landed[i] - reference[i]).cwiseAbs().maxCoeff());
    adams_error = std::max(adams_error, (adams[i] - reference[i]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(dense_error, 1e-10);
  EXPECT_LT(landed_error, 1e-10);
  EXPECT_LE(dense_error, adams_error);
  EXPECT_LT(dense_steps, landed_steps * 2 / 3);  // 8 landed steps a hold, 2 to 9 dense ones
  EXPECT_LT(dense_steps, adams_steps / 2);
}

TEST(Simulator, JointTrajectoryReplayFollowsTheTrajectory) {
  // theta(t) = theta0 + 0.1 sin(0.5 t) on every joint, kinematic and position-servo torque drive.
  const VecX theta0 = initialTheta(4);
  JointTrajectory traj;
  traj.theta = [&theta0](double t, RefVec th) { th = theta0.array() + 0.1 * std::sin(0.5 * t); };
  traj.thetadot = [](double t, RefVec td) { td.setConstant(0.05 * std::cos(0.5 * t)); };
  for (Drive drive : {Drive::Kinematic, Drive::Torque}) {
    SimulatorOptions opt;
    opt.drive = drive;
    opt.servo.mode = ServoMode::Position;
    Simulator sim(table1(), opt);
    sim.resetFromJoints(0.5, VecX::Zero(3), VecX::Zero(3));  // joints overwritten by the replay
    const Trace trace = sim.replay(traj, 10.0, 0.5);
    ASSERT_EQ(trace.status.status, SimStatus::Reached);
    double max_err = 0;
    for (std::size_t i = 0; i < trace.t.size(); ++i) {
      VecX th(3);
      traj.theta(trace.t[i], th);
      max_err = std::max(max_err, (trace.theta[i] - th).lpNorm<Eigen::Infinity>());
      EXPECT_LT(std::abs(trace.L[i]), 1e-9);
    }
    // Kinematic: integration accuracy. Position servo: lag ~ tau_s^2 * thetaddot (critically damped
    // PD with feed-forward rate: steady error of order tau_s^2 |thetaddot| * 2 = 1e-4 * 0.025 * 2).
    EXPECT_LT(max_err, drive == Drive::Kinematic ? 1e-8 : 1e-4);
    EXPECT_NEAR(trace.psi[0](0), 0.5, 1e-15);
  }
}

// Simulator::measure is the single accessors at once, to the bit; replay's TraceColumns record the
// same t, psi and psidot as a full trace.
TEST(Simulator, MeasureAndTraceColumnsAreTheFullValues) {
  for (Drive drive : {Drive::Kinematic, Drive::Torque}) {
    SimulatorOptions opt;
    opt.drive = drive;
    const RateSchedule schedule = [](double t, RefVec td) { td.setConstant(0.05 * std::cos(0.5 * t)); };
    Trace traces[3];
    const TraceColumns columns[3] = {TraceColumns::All, TraceColumns::State, TraceColumns::Angles};
    for (int c = 0; c < 3; ++c) {
      Simulator sim(table1(), opt);
      sim.resetFromJoints(0.2, initialTheta(4), VecX::Constant(3, 0.02));
      traces[c] = sim.replay(schedule, 3.0, 0.25, {1.1}, columns[c]);
      if (c > 0) continue;
      StateMeasure m;
      sim.measure(m);
      EXPECT_EQ(m.psi, sim.psi());
      EXPECT_EQ(m.psidot, sim.psidot());
      EXPECT_EQ(m.theta, sim.theta());
      EXPECT_EQ(m.points, sim.points());
      EXPECT_EQ(m.v_A, sim.endAVelocity());
      EXPECT_EQ(m.p, sim.linearMomentum());
      EXPECT_EQ(m.L, sim.angularMomentum());
      EXPECT_EQ(m.T, sim.kineticEnergy());
      EXPECT_EQ(m.W, sim.work());
      EXPECT_GT(m.T, 0.0);
      StateMeasure posture;
      sim.measurePosture(posture);
      EXPECT_EQ(posture.psi, m.psi);
      EXPECT_EQ(posture.theta, m.theta);
      EXPECT_EQ(posture.points, m.points);
    }
    const Trace& all = traces[0];
    ASSERT_EQ(all.t.size(), 13u);
    for (int c = 1; c < 3; ++c) {
      EXPECT_EQ(traces[c].t, all.t);
      EXPECT_EQ(traces[c].psi, all.psi);
      EXPECT_EQ(traces[c].psidot, c == 1 ? all.psidot : std::vector<VecX>{});
      EXPECT_TRUE(traces[c].theta.empty() && traces[c].L.empty() && traces[c].T.empty() && traces[c].v_A.empty());
    }
  }
}

// A posture event (SimulatorOptions::posture_events) stops where the same function as a full event
// stops, to the bit, and is numbered after the full events.
TEST(Simulator, PostureEventIsTheFullEventWithoutVelocities) {
  const VecX theta0 = initialTheta(4);
  const double target = theta0(0) + 0.05;
  auto g = [target](const RefVecConst& psi) { return (psi(0) - psi(1)) - target; };
  SimulatorOptions full, posture;
  full.events.push_back([g](double, const RefVecConst& psi, const RefVecConst&, const FloatingData&) { return g(psi); });
  posture.events.push_back([](double t, const RefVecConst&, const RefVecConst&, const FloatingData&) { return t - 100.0; });
  posture.posture_events.push_back([g](double, const RefVecConst& psi) { return g(psi); });
  Simulator a(table1(), full), b(table1(), posture);
  const VecX cmd = VecX::Constant(3, 0.02);
  a.resetFromJoints(0.0, theta0, cmd);
  b.resetFromJoints(0.0, theta0, cmd);
  StepStatus sa, sb;
  do {
    sa = a.advance(0.4, cmd);
    sb = b.advance(0.4, cmd);
  } while (sa.status == SimStatus::Reached && sb.status == SimStatus::Reached);
  ASSERT_EQ(sa.status, SimStatus::Event);
  ASSERT_EQ(sb.status, SimStatus::Event);
  EXPECT_EQ(sa.event, 0);
  EXPECT_EQ(sb.event, 1);  // after the one full event
  EXPECT_EQ(sa.t, sb.t);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_NEAR(sa.t, 0.05 / 0.02, 1e-8);
  SimulatorOptions empty;
  empty.posture_events.push_back({});
  EXPECT_THROW(Simulator(table1(), empty), std::invalid_argument);
}
