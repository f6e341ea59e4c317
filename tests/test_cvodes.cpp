// Tests of the CVODES wrapper (dynamics/cvodes.hpp): flags, roots, restarts, statistics.
#include "dynamics/cvodes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace symdock;

namespace {

CvodesIntegrator::RhsFunction decay(double k) {
  return [k](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) { ydot = -k * y; };
}

CvodesIntegrator::RhsFunction oscillator() {
  return [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
    ydot(0) = y(1);
    ydot(1) = -y(0);
  };
}

}  // namespace

TEST(Cvodes, FlagErrorNamesTheCallAndTheFlag) {
  CvodesIntegrator integ(1, decay(1.0));
  try {
    integ.setTolerances(-1.0, 1e-10);
    FAIL() << "negative rtol accepted";
  } catch (const CvodesError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CVodeSStolerances"), std::string::npos) << what;
    EXPECT_NE(what.find("CV_ILL_INPUT"), std::string::npos) << what;
    EXPECT_EQ(e.call(), "CVodeSStolerances");
    EXPECT_LT(e.flag(), 0);
  }
  // checkFlag itself: success passes, a failure names the call.
  EXPECT_NO_THROW(checkFlag(0, "CVodeAnything"));
  try {
    checkFlag(-4, "CVodeXxx");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CVodeXxx"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("CV_CONV_FAILURE"), std::string::npos) << e.what();
  }
}

TEST(Cvodes, TooMuchWorkIsReportedFromCVode) {
  CvodesIntegrator integ(2, oscillator(), CvodesOptions{CvodesMethod::Adams, 1e-10, 1e-12, 20, 0.0, false});
  const VecX y0 = (VecX(2) << 0.0, 1.0).finished();
  integ.reset(0.0, y0);
  try {
    integ.integrate(100.0, 100.0);
    FAIL() << "20 steps over 100 s accepted";
  } catch (const CvodesError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CVode failed"), std::string::npos) << what;
    EXPECT_NE(what.find("CV_TOO_MUCH_WORK"), std::string::npos) << what;
  }
}

TEST(Cvodes, RhsExceptionPropagates) {
  CvodesIntegrator integ(1, [](double t, const Eigen::Ref<const VecX>&, Eigen::Ref<VecX> ydot) {
    if (t > 0.5) throw std::domain_error("rhs refused");
    ydot(0) = 1.0;
  });
  integ.reset(0.0, VecX::Zero(1));
  EXPECT_THROW(integ.integrate(1.0, 1.0), std::domain_error);
}

TEST(Cvodes, DecayMatchesClosedFormBothMethods) {
  for (CvodesMethod method : {CvodesMethod::Adams, CvodesMethod::Bdf}) {
    CvodesIntegrator integ(3, decay(0.7), CvodesOptions{method, 1e-11, 1e-14, 100000, 0.0, false});
    const VecX y0 = (VecX(3) << 1.0, -2.0, 0.5).finished();
    integ.reset(0.0, y0);
    // tout == tstop: CVODES reports tout reached (CV_SUCCESS), landing exactly on it.
    EXPECT_EQ(integ.integrate(3.0, 3.0), CvodesIntegrator::Return::Reached);
    EXPECT_DOUBLE_EQ(integ.t(), 3.0);
    const VecX exact = y0 * std::exp(-0.7 * 3.0);
    EXPECT_LT((integ.y() - exact).lpNorm<Eigen::Infinity>(), 1e-9);
    const auto s = integ.stats();
    EXPECT_GT(s.steps, 0);
    EXPECT_GT(s.rhs_evals, s.steps);
  }
}

TEST(Cvodes, RootStopsAtTheKnownCrossing) {
  // y = sin t: g0 = y crosses zero downwards at t = pi; g1 = y - 0.5 crosses upwards at pi/6 and
  // downwards at 5 pi/6.
  for (CvodesMethod method : {CvodesMethod::Adams, CvodesMethod::Bdf}) {
    CvodesIntegrator integ(2, oscillator(), CvodesOptions{method, 1e-10, 1e-12, 100000, 0.0, false});
    integ.setRootFunctions(2, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) {
      g(0) = y(0);
      g(1) = y(0) - 0.5;
    });
    const VecX y0 = (VecX(2) << 0.0, 1.0).finished();
    integ.reset(0.0, y0);  // g0 = 0 at t0: CVODES does not report it
    const double pi = std::numbers::pi;
    ASSERT_EQ(integ.integrate(10.0, 10.0), CvodesIntegrator::Return::Root);
    EXPECT_NEAR(integ.t(), pi / 6.0, 1e-8);
    EXPECT_EQ(integ.rootsFound()[0], 0);
    EXPECT_EQ(integ.rootsFound()[1], 1);
    ASSERT_EQ(integ.integrate(10.0, 10.0), CvodesIntegrator::Return::Root);
    EXPECT_NEAR(integ.t(), 5.0 * pi / 6.0, 1e-8);
    EXPECT_EQ(integ.rootsFound()[1], -1);
    ASSERT_EQ(integ.integrate(10.0, 10.0), CvodesIntegrator::Return::Root);
    EXPECT_NEAR(integ.t(), pi, 1e-8);
    EXPECT_EQ(integ.rootsFound()[0], -1);
    EXPECT_NEAR(integ.y()(0), 0.0, 1e-8);
    EXPECT_GT(integ.stats().root_evals, 0);
  }
}

TEST(Cvodes, ReInitRestartsFromANewState) {
  CvodesIntegrator integ(1, decay(1.0));
  integ.setTolerances(1e-11, 1e-14);
  integ.reset(0.0, VecX::Ones(1));
  integ.integrate(1.0, 1.0);
  EXPECT_NEAR(integ.y()(0), std::exp(-1.0), 1e-9);
  integ.reset(1.0, VecX::Constant(1, 2.0));  // zero-order-hold style restart
  integ.integrate(2.0, 2.0);
  EXPECT_DOUBLE_EQ(integ.t(), 2.0);
  EXPECT_NEAR(integ.y()(0), 2.0 * std::exp(-1.0), 1e-9);
}

TEST(Cvodes, UserJacobianIsUsedByBdf) {
  const double k = 50.0;
  CvodesIntegrator integ(1, decay(k), CvodesOptions{CvodesMethod::Bdf, 1e-10, 1e-14, 100000, 0.0, false});
  int calls = 0;
  integ.setJacobian([&](double, const Eigen::Ref<const VecX>&, const Eigen::Ref<const VecX>&, Eigen::Ref<MatX> J) {
    ++calls;
    J(0, 0) = -k;
  });
  integ.reset(0.0, VecX::Ones(1));
  integ.integrate(0.2, 0.2);
  EXPECT_NEAR(integ.y()(0), std::exp(-k * 0.2), 1e-9);
  EXPECT_GT(calls, 0);
  EXPECT_EQ(integ.stats().jac_evals, calls);
  // Adams with fixed-point iteration has no linear solver to take a Jacobian.
  CvodesIntegrator adams(1, decay(1.0), CvodesOptions{CvodesMethod::Adams, 1e-8, 1e-10, 1000, 0.0, false});
  EXPECT_THROW(adams.setJacobian({}), std::logic_error);
}
