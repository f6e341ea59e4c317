// Tests of the CVODES wrapper (dynamics/cvodes.hpp): flags, roots, restarts, statistics.
#include "dynamics/cvodes.hpp"

#include "dynamics/cvodes_vector.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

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

namespace {

bool sameBits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

/// Serial vectors of length n with the serial vector's own operations (`fast` false) or with
/// installSerialVectorOps (true), each filled with the same values.
struct VectorSet {
  VectorSet(SUNContext ctx, bool fast, int count, int n) {
    for (int k = 0; k < count; ++k) {
      N_Vector v = N_VNew_Serial(n, ctx);
      if (fast) installSerialVectorOps(v);
      for (int i = 0; i < n; ++i) NV_Ith_S(v, i) = std::sin(1.3 * k + 0.7 * i + 0.1) * std::pow(10.0, (i % 3) - 1);
      NV_Ith_S(v, n - 1) = k == 1 ? 0.0 : k == 2 ? -0.0 : NV_Ith_S(v, n - 1);  // signed zeros
      v_.push_back(v);
    }
  }
  ~VectorSet() {
    for (N_Vector v : v_) N_VDestroy(v);
  }
  N_Vector operator[](int k) const { return v_[static_cast<std::size_t>(k)]; }
  std::vector<N_Vector> v_;
};

struct Context {
  Context() { SUNContext_Create(nullptr, &ctx); }
  ~Context() { SUNContext_Free(&ctx); }
  SUNContext ctx = nullptr;
};

}  // namespace

TEST(Cvodes, SerialVectorOpsEqualTheSerialVectorBitForBit) {
  // Every coefficient case of N_VLinearSum (1, -1, equal, opposite, other) with every aliasing,
  // and the other operations CVODES calls, on the serial vector and on the installed operations.
  Context c;
  const int n = 7;
  const std::vector<double> coefficients = {1.0, -1.0, 0.0, -0.0, 0.3, -0.3, 2.5, 1e-3};
  const std::vector<std::array<int, 3>> aliasings = {{0, 1, 2}, {0, 1, 1}, {0, 1, 0}, {0, 0, 0}, {0, 0, 2}};
  int compared = 0;
  for (double a : coefficients) {
    for (double b : coefficients) {
      for (const auto& [x, y, z] : aliasings) {
        VectorSet ref(c.ctx, false, 3, n), fast(c.ctx, true, 3, n);
        N_VLinearSum(a, ref[x], b, ref[y], ref[z]);
        N_VLinearSum(a, fast[x], b, fast[y], fast[z]);
        for (int k = 0; k < 3; ++k) ASSERT_TRUE(sameBits(NV_DATA_S(ref[k]), NV_DATA_S(fast[k]), n)) << a << " " << b;
        ++compared;
      }
      VectorSet ref(c.ctx, false, 4, n), fast(c.ctx, true, 4, n);
      double ca[3] = {a, b, 0.7};
      N_Vector rx[3] = {ref[0], ref[1], ref[3]}, fx[3] = {fast[0], fast[1], fast[3]};
      N_VLinearCombination(3, ca, rx, ref[3]);  // the result aliases the last term
      N_VLinearCombination(3, ca, fx, fast[3]);
      double c5[5] = {b, a, -1.0, 1.0, 0.7};
      N_Vector r5[5] = {ref[0], ref[1], ref[2], ref[1], ref[2]}, f5[5] = {fast[0], fast[1], fast[2], fast[1], fast[2]};
      N_VLinearCombination(5, c5, r5, ref[3]);  // no aliasing: the one-pass form
      N_VLinearCombination(5, c5, f5, fast[3]);
      N_VLinearCombination(5, c5, r5, ref[0]);  // the result is the first term
      N_VLinearCombination(5, c5, f5, fast[0]);
      N_Vector ry[2] = {ref[1], ref[2]}, fy[2] = {fast[1], fast[2]};
      N_VScaleAddMulti(2, ca, ref[0], ry, ry);
      N_VScaleAddMulti(2, ca, fast[0], fy, fy);
      N_VScaleVectorArray(2, ca, ry, ry);
      N_VScaleVectorArray(2, ca, fy, fy);
      for (int k = 0; k < 4; ++k) ASSERT_TRUE(sameBits(NV_DATA_S(ref[k]), NV_DATA_S(fast[k]), n)) << a << " " << b;
    }
  }
  EXPECT_EQ(compared, 8 * 8 * 5);
  VectorSet ref(c.ctx, false, 4, n), fast(c.ctx, true, 4, n);
  auto same = [&](const char* what) {
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(sameBits(NV_DATA_S(ref[k]), NV_DATA_S(fast[k]), n)) << what;
  };
  for (double s : {1.0, -1.0, 0.37}) {
    N_VScale(s, ref[0], ref[2]), N_VScale(s, fast[0], fast[2]);
    same("scale");
    N_VScale(s, ref[1], ref[1]), N_VScale(s, fast[1], fast[1]);
    same("scale in place");
  }
  N_VProd(ref[0], ref[1], ref[2]), N_VProd(fast[0], fast[1], fast[2]);
  N_VDiv(ref[0], ref[1], ref[3]), N_VDiv(fast[0], fast[1], fast[3]);
  same("prod, div");
  N_VAbs(ref[0], ref[2]), N_VAbs(fast[0], fast[2]);
  N_VInv(ref[1], ref[3]), N_VInv(fast[1], fast[3]);
  N_VAddConst(ref[3], 0.25, ref[3]), N_VAddConst(fast[3], 0.25, fast[3]);
  same("abs, inv, addconst");
  N_VCompare(0.5, ref[0], ref[2]), N_VCompare(0.5, fast[0], fast[2]);
  same("compare");
  EXPECT_EQ(N_VWrmsNorm(ref[0], ref[1]), N_VWrmsNorm(fast[0], fast[1]));
  EXPECT_EQ(N_VMaxNorm(ref[1]), N_VMaxNorm(fast[1]));
  EXPECT_EQ(N_VMin(ref[0]), N_VMin(fast[0]));
  EXPECT_EQ(N_VDotProd(ref[0], ref[1]), N_VDotProd(fast[0], fast[1]));
  NV_Ith_S(ref[1], 2) = NV_Ith_S(fast[1], 2) = 0.0;
  EXPECT_EQ(N_VInvTest(ref[1], ref[2]), N_VInvTest(fast[1], fast[2]));
  same("invtest");
  N_VConst(0.125, ref[2]), N_VConst(0.125, fast[2]);
  same("const");
}

namespace {

/// The same flight by plain CVODES on the serial vector's own operations: what CvodesIntegrator
/// sets up (cvodes.cpp), integrating to each of `outputs` with tstop = tout, with one restart
/// (CVodeReInit) in the middle and a root function; returns y at every output, flattened.
std::vector<double> plainCvodes(CvodesMethod method, const std::vector<double>& outputs, double restart,
                                std::array<long, 4>& counts) {
  Context c;
  const int n = 2;
  N_Vector y = N_VNew_Serial(n, c.ctx);
  NV_Ith_S(y, 0) = 0.3, NV_Ith_S(y, 1) = 1.1;
  void* mem = CVodeCreate(method == CvodesMethod::Bdf ? CV_BDF : CV_ADAMS, c.ctx);
  auto f = [](sunrealtype, N_Vector yy, N_Vector yd, void*) {
    NV_Ith_S(yd, 0) = NV_Ith_S(yy, 1);
    NV_Ith_S(yd, 1) = -std::sin(NV_Ith_S(yy, 0)) - 0.1 * NV_Ith_S(yy, 1);
    return 0;
  };
  auto g = [](sunrealtype, N_Vector yy, sunrealtype* gout, void*) {
    gout[0] = NV_Ith_S(yy, 0) - 2.0;  // never crosses: root finding runs at every step
    return 0;
  };
  CVodeInit(mem, f, 0.0, y);
  CVodeSStolerances(mem, 1e-10, 1e-12);
  CVodeSetMaxNumSteps(mem, 100000);
  CVodeSetMaxStep(mem, 0.0);
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  if (method == CvodesMethod::Bdf) {
    A = SUNDenseMatrix(n, n, c.ctx);
    LS = SUNLinSol_Dense(y, A, c.ctx);
    CVodeSetLinearSolver(mem, LS, A);
  } else {
    NLS = SUNNonlinSol_FixedPoint(y, 0, c.ctx);
    CVodeSetNonlinearSolver(mem, NLS);
  }
  CVodeRootInit(mem, 1, g);
  std::vector<double> out;
  double t = 0.0;
  for (double tout : outputs) {
    if (tout > restart && t <= restart) {
      NV_Ith_S(y, 1) += 0.5;  // a restart from a changed state
      CVodeReInit(mem, t, y);
    }
    CVodeSetStopTime(mem, tout);
    CVode(mem, tout, y, &t, CV_NORMAL);
    out.push_back(NV_Ith_S(y, 0));
    out.push_back(NV_Ith_S(y, 1));
  }
  CVodeGetNumSteps(mem, &counts[0]);
  CVodeGetNumRhsEvals(mem, &counts[1]);
  CVodeGetNumNonlinSolvIters(mem, &counts[2]);
  CVodeGetNumNonlinSolvConvFails(mem, &counts[3]);
  CVodeFree(&mem);
  if (NLS) SUNNonlinSolFree(NLS);
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  N_VDestroy(y);
  return out;
}

}  // namespace

TEST(Cvodes, FlightEqualsPlainCvodesBitForBit) {
  // CvodesIntegrator (its own vector operations, cvodes_vector.hpp) against plain CVODES on the
  // serial vector: every output the same to the bit, for both methods, across a restart.
  const std::vector<double> outputs = {0.05, 0.4, 1.0, 1.7, 2.5, 4.0, 6.5};
  const double restart = 1.7;
  for (CvodesMethod method : {CvodesMethod::Adams, CvodesMethod::Bdf}) {
    std::array<long, 4> counts{};
    const std::vector<double> ref = plainCvodes(method, outputs, restart, counts);
    CvodesIntegrator integ(2, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
      ydot(0) = y(1);
      ydot(1) = -std::sin(y(0)) - 0.1 * y(1);
    }, CvodesOptions{method, 1e-10, 1e-12, 100000, 0.0, false});
    integ.setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 2.0; });
    integ.reset(0.0, (VecX(2) << 0.3, 1.1).finished());
    std::vector<double> got;
    for (double tout : outputs) {
      if (tout > restart && integ.t() <= restart) {
        VecX y = integ.y();
        y(1) += 0.5;
        integ.reset(integ.t(), y);
      }
      integ.integrate(tout, tout);
      got.push_back(integ.y()(0));
      got.push_back(integ.y()(1));
    }
    ASSERT_EQ(got.size(), ref.size());
    EXPECT_TRUE(sameBits(got.data(), ref.data(), got.size())) << (method == CvodesMethod::Bdf ? "BDF" : "Adams");
    EXPECT_NE(got[0], got[got.size() - 2]);
    // The same steps and iterations (the fixed-point solver is cvodes_vector.hpp's for Adams).
    const CvodesIntegrator::Stats st = integ.stats();
    EXPECT_EQ(st.steps, counts[0]);
    EXPECT_EQ(st.rhs_evals, counts[1]);
    EXPECT_EQ(st.nonlin_iters, counts[2]);
    EXPECT_EQ(st.nonlin_conv_fails, counts[3]);
    EXPECT_GT(st.nonlin_iters, st.steps);
  }
}

TEST(Cvodes, AdamsRhsExceptionPropagates) {
  // Through the fixed-point solver (which reports a failed function as a convergence failure, as
  // SUNNonlinSol_FixedPoint does): CVODES gives up and integrate() rethrows the exception.
  CvodesIntegrator integ(1, [](double t, const Eigen::Ref<const VecX>&, Eigen::Ref<VecX> ydot) {
    if (t > 0.5) throw std::domain_error("rhs refused");
    ydot(0) = 1.0;
  }, CvodesOptions{CvodesMethod::Adams, 1e-8, 1e-10, 1000, 0.0, false});
  integ.reset(0.0, VecX::Zero(1));
  EXPECT_THROW(integ.integrate(1.0, 1.0), std::domain_error);
}

TEST(Cvodes, ReboundIntegratorEqualsANewOne) {
  // An integrator that flew another problem (other right-hand side, tolerances, root functions),
  // rebound and reset, flies the next problem as a new integrator does, to the bit.
  auto pendulum = [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot) {
    ydot(0) = y(1);
    ydot(1) = -std::sin(y(0)) - 0.1 * y(1);
  };
  for (CvodesMethod method : {CvodesMethod::Adams, CvodesMethod::Bdf}) {
    const CvodesOptions first{method, 1e-6, 1e-8, 5000, 0.3, false}, second{method, 1e-10, 1e-12, 100000, 0.0, false};
    CvodesIntegrator reused(2, oscillator(), first);
    reused.setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 0.5; });
    reused.reset(0.0, (VecX(2) << 0.0, 1.0).finished());
    ASSERT_EQ(reused.integrate(5.0, 5.0), CvodesIntegrator::Return::Root);
    EXPECT_TRUE(reused.canRebind(2, second));
    EXPECT_FALSE(reused.canRebind(3, second));
    EXPECT_FALSE(reused.canRebind(2, CvodesOptions{method == CvodesMethod::Bdf ? CvodesMethod::Adams : CvodesMethod::Bdf}));
    reused.rebind(pendulum, second);
    CvodesIntegrator fresh(2, pendulum, second);
    for (CvodesIntegrator* integ : {&reused, &fresh}) {
      integ->setRootFunctions(1, [](double, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g) { g(0) = y(0) - 2.0; });
      integ->reset(0.25, (VecX(2) << 0.3, 1.1).finished());
    }
    for (double tout : {0.5, 1.3, 2.0, 4.5}) {
      reused.integrate(tout, tout);
      fresh.integrate(tout, tout);
      ASSERT_TRUE(sameBits(reused.y().data(), fresh.y().data(), 2)) << tout;
    }
    const CvodesIntegrator::Stats a = reused.stats(), b = fresh.stats();
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.rhs_evals, b.rhs_evals);
    EXPECT_EQ(a.nonlin_iters, b.nonlin_iters);
    EXPECT_EQ(a.jac_evals, b.jac_evals);
    EXPECT_EQ(a.root_evals, b.root_evals);
    if (method == CvodesMethod::Adams) {  // Newton iteration needs the linear solver this one has not
      EXPECT_THROW(reused.rebind(pendulum, CvodesOptions{method, 1e-8, 1e-10, 100, 0.0, true}), std::logic_error);
    }
  }
}
