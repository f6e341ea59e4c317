// Tests of the ARKODE explicit Runge-Kutta wrapper (dynamics/erk.hpp): closed forms, roots, dense
// output, restarts, reuse, failures.
#include "dynamics/erk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

using namespace symdock;

namespace {

OdeIntegrator::RhsFunction decay(double k) {
  return [k](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) { ydot = -k * y; };
}

OdeIntegrator::RhsFunction oscillator() {
  return [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
    ydot(0) = y(1);
    ydot(1) = -y(0);
  };
}

bool sameBits(const VecX& a, const VecX& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

}  // namespace

TEST(Erk, DecayMatchesTheClosedForm) {
  ErkIntegrator integ(1, decay(0.7), ErkOptions{1e-12, 1e-14, 100000, 0.0});
  integ.reset(0.0, VecX::Ones(1));
  EXPECT_EQ(integ.integrate(5.0, 5.0), OdeIntegrator::Return::Reached);
  EXPECT_DOUBLE_EQ(integ.t(), 5.0);
  EXPECT_NEAR(integ.y()(0), std::exp(-3.5), 1e-11);
  const OdeIntegrator::Stats s = integ.stats();
  EXPECT_GT(s.steps, 0);
  EXPECT_GE(s.rhs_evals, 6 * s.steps);  // Dormand-Prince: six new stages a step
}

TEST(Erk, DenseOutputBetweenStopTimesTakesNoStepsOfItsOwn) {
  // Outputs every 2 ms of a flight that may step on to t = 4 (its steps at rtol 1e-12 are some
  // 10 ms): each the integrator's dense output, as accurate as the landed ones, for fewer steps than
  // landing at every output.
  auto fly = [](bool land) {
    ErkIntegrator integ(2, oscillator(), ErkOptions{1e-12, 1e-14, 100000, 0.0});
    integ.reset(0.0, (VecX(2) << 0.0, 1.0).finished());
    double worst = 0.0;
    for (int k = 1; k <= 2000; ++k) {
      const double tout = 0.002 * k;
      EXPECT_EQ(integ.integrate(tout, land ? tout : 4.0), OdeIntegrator::Return::Reached);
      EXPECT_DOUBLE_EQ(integ.t(), tout);
      worst = std::max({worst, std::abs(integ.y()(0) - std::sin(tout)), std::abs(integ.y()(1) - std::cos(tout))});
    }
    return std::pair{worst, integ.stats().steps};
  };
  const auto [landed_error, landed_steps] = fly(true);
  const auto [dense_error, dense_steps] = fly(false);
  EXPECT_LT(landed_error, 1e-10);
  EXPECT_LT(dense_error, 1e-10);
  EXPECT_LT(dense_steps, landed_steps / 2);
}

TEST(Erk, RepeatedEvaluationsAreAnsweredWithTheSameBits) {
  // The degree-4 Hermite dense output evaluates f at t_n - h/3 at every output and root check in
  // a step: answered from the last result, the outputs and the roots are the same to the bit, for
  // fewer evaluations of f, and stats() counts the evaluations made.
  struct Flight {
    std::vector<VecX> outputs;
    long evaluations = 0, counted = 0, steps = 0;
  };
  auto fly = [](bool reuse) {
    Flight f;
    ErkOptions o{1e-12, 1e-14, 100000, 0.0};
    o.reuse_last_evaluation = reuse;
    ErkIntegrator integ(2, [&f](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
      ++f.evaluations;
      ydot(0) = y(1);
      ydot(1) = -y(0);
    }, o);
    integ.setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 0.25; });
    integ.reset(0.0, (VecX(2) << 0.0, 1.0).finished());
    for (int k = 1; k <= 1000; ++k) {
      const double tout = 0.002 * k;
      while (integ.integrate(tout, 1.0 + 0.5 * (k / 250)) == OdeIntegrator::Return::Root) {
        f.outputs.push_back((VecX(3) << integ.t(), integ.y()).finished());
      }
      f.outputs.push_back((VecX(3) << integ.t(), integ.y()).finished());
    }
    f.counted = integ.stats().rhs_evals;
    f.steps = integ.stats().steps;
    return f;
  };
  const Flight fresh = fly(false), reused = fly(true);
  ASSERT_EQ(fresh.outputs.size(), reused.outputs.size());
  ASSERT_GT(fresh.outputs.size(), 1000u);  // the outputs and the root at sin t = 0.25
  for (std::size_t i = 0; i < fresh.outputs.size(); ++i) EXPECT_TRUE(sameBits(fresh.outputs[i], reused.outputs[i])) << i;
  EXPECT_EQ(fresh.steps, reused.steps);
  EXPECT_EQ(fresh.counted, fresh.evaluations);
  EXPECT_EQ(reused.counted, reused.evaluations);
  EXPECT_LT(reused.evaluations, fresh.evaluations - 500);  // ~1000 outputs over far fewer steps
}

TEST(Erk, RootStopsAtTheKnownCrossing) {
  // y = sin t: g0 = y crosses zero downwards at t = pi; g1 = y - 0.5 crosses upwards at pi/6 and
  // downwards at 5 pi/6.
  ErkIntegrator integ(2, oscillator(), ErkOptions{1e-10, 1e-12, 100000, 0.0});
  integ.setRootFunctions(2, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) {
    g(0) = y(0);
    g(1) = y(0) - 0.5;
  });
  integ.reset(0.0, (VecX(2) << 0.0, 1.0).finished());  // g0 = 0 at t0: not reported
  const double pi = std::numbers::pi;
  ASSERT_EQ(integ.integrate(10.0, 10.0), OdeIntegrator::Return::Root);
  EXPECT_NEAR(integ.t(), pi / 6.0, 1e-8);
  EXPECT_EQ(integ.rootsFound()[0], 0);
  EXPECT_EQ(integ.rootsFound()[1], 1);
  ASSERT_EQ(integ.integrate(10.0, 10.0), OdeIntegrator::Return::Root);
  EXPECT_NEAR(integ.t(), 5.0 * pi / 6.0, 1e-8);
  EXPECT_EQ(integ.rootsFound()[1], -1);
  ASSERT_EQ(integ.integrate(10.0, 10.0), OdeIntegrator::Return::Root);
  EXPECT_NEAR(integ.t(), pi, 1e-8);
  EXPECT_EQ(integ.rootsFound()[0], -1);
  EXPECT_NEAR(integ.y()(0), 0.0, 1e-8);
  EXPECT_GT(integ.stats().root_evals, 0);
  integ.setRootFunctions(0, {});
  EXPECT_EQ(integ.integrate(10.0, 10.0), OdeIntegrator::Return::Reached);
  EXPECT_NEAR(integ.y()(0), std::sin(10.0), 1e-8);
}

TEST(Erk, ResetRestartsFromANewState) {
  // A zero-order hold: the right-hand side changes at t = 1 and the integrator restarts there.
  double k = 1.0;
  ErkIntegrator integ(1, [&k](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) { ydot = -k * y; },
                      ErkOptions{1e-12, 1e-14, 100000, 0.0});
  integ.reset(0.0, VecX::Ones(1));
  integ.integrate(1.0, 1.0);
  EXPECT_NEAR(integ.y()(0), std::exp(-1.0), 1e-12);
  k = 3.0;
  integ.reset(1.0, integ.y());
  EXPECT_EQ(integ.stats().steps, 0);  // counters restart with the integrator
  integ.integrate(2.0, 2.0);
  EXPECT_NEAR(integ.y()(0), std::exp(-1.0 - 3.0), 1e-12);
}

TEST(Erk, ReboundIntegratorEqualsANewOne) {
  // An integrator that flew another problem (other right-hand side, tolerances, root functions),
  // rebound and reset, flies the next problem as a new integrator does, to the bit.
  auto pendulum = [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
    ydot(0) = y(1);
    ydot(1) = -std::sin(y(0)) - 0.1 * y(1);
  };
  const ErkOptions first{1e-6, 1e-8, 5000, 0.3}, second{1e-12, 1e-14, 100000, 0.0};
  ErkIntegrator reused(2, oscillator(), first);
  reused.setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 0.5; });
  reused.reset(0.0, (VecX(2) << 0.0, 1.0).finished());
  ASSERT_EQ(reused.integrate(5.0, 5.0), OdeIntegrator::Return::Root);
  reused.integrate(5.0, 5.0);
  reused.rebind(pendulum, second);
  ErkIntegrator fresh(2, pendulum, second);
  for (ErkIntegrator* integ : {&reused, &fresh}) {
    integ->setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 2.0; });
    integ->reset(0.25, (VecX(2) << 0.3, 1.1).finished());
  }
  for (double tout : {0.5, 1.3, 2.0, 4.5}) {
    reused.integrate(tout, 5.0);
    fresh.integrate(tout, 5.0);
    ASSERT_TRUE(sameBits(reused.y(), fresh.y())) << tout;
  }
  // The same steps (ARKODE's evaluation counters of a re-initialised stepper differ from a created
  // one's by its set-up evaluations; the flights are the same to the bit).
  EXPECT_EQ(reused.stats().steps, fresh.stats().steps);
}

TEST(Erk, FailuresNameTheCallAndTheFlag) {
  ErkIntegrator integ(1, decay(1.0), ErkOptions{1e-12, 1e-14, 3, 0.0});
  integ.reset(0.0, VecX::Ones(1));
  try {
    integ.integrate(100.0, 100.0);
    FAIL() << "three steps cannot reach t = 100";
  } catch (const SundialsError& e) {
    EXPECT_EQ(e.call(), "ERKStepEvolve");
    EXPECT_EQ(e.flag(), -1);
    EXPECT_NE(std::string(e.what()).find("ARK_TOO_MUCH_WORK"), std::string::npos) << e.what();
  }
  // An exception of the right-hand side comes out of integrate() as itself.
  ErkIntegrator throwing(1, [](double t, const Eigen::Ref<const VecX>&, Eigen::Ref<VecX> ydot) {
    if (t > 0.5) throw std::domain_error("rhs refused");
    ydot(0) = 1.0;
  });
  throwing.reset(0.0, VecX::Zero(1));
  EXPECT_THROW(throwing.integrate(1.0, 1.0), std::domain_error);
  EXPECT_THROW(ErkIntegrator(0, decay(1.0)), std::invalid_argument);
  EXPECT_THROW(ErkIntegrator(1, {}), std::invalid_argument);
  integ.unbind();
  integ.reset(0.0, VecX::Ones(1));
  EXPECT_THROW(integ.integrate(1.0, 1.0), std::logic_error);
}
