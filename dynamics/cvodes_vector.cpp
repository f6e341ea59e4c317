// symdock — the serial vector's arithmetic for CVODES' state vectors. See cvodes_vector.hpp.
#include "dynamics/cvodes_vector.hpp"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <cmath>
#include <new>

namespace symdock {

namespace {

// Every loop runs over the indices in increasing order and each statement is one IEEE operation
// sequence, the serial vector's own: the compiler may not reassociate it (no -ffast-math), so the
// results equal the serial vector's bit for bit.

inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
inline double* data(N_Vector v) { return NV_DATA_S(v); }

void linearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  // The serial vector's cases, in its order: only c (x + y) and c (x - y) round differently from
  // a x + b y, but every case is kept so that each result has the serial vector's expression.
  if (b == 1.0 && z == y) {  // y <- a x + y
    double* w = data(y);
    if (a == 1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] += xd[i];
    } else if (a == -1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] -= xd[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) w[i] += a * xd[i];
    }
    return;
  }
  if (a == 1.0 && z == x) {  // x <- b y + x
    double* w = data(x);
    if (b == 1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] += yd[i];
    } else if (b == -1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] -= yd[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) w[i] += b * yd[i];
    }
    return;
  }
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1.0) {  // b y + x
    for (sunindextype i = 0; i < n; ++i) zd[i] = (b * yd[i]) + xd[i];
    return;
  }
  if (b == 1.0) {  // a x + y
    for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + yd[i];
    return;
  }
  if (a == -1.0) {  // b y - x
    for (sunindextype i = 0; i < n; ++i) zd[i] = (b * yd[i]) - xd[i];
    return;
  }
  if (b == -1.0) {  // a x - y
    for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) - yd[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void constant(double c, N_Vector z) {
  const sunindextype n = len(z);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  // The serial vector copies for c = 1 and negates for c = -1: the same bits as c x.
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void addConst(N_Vector x, double b, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

double dot(N_Vector x, N_Vector y) {
  const sunindextype n = len(x);
  const double *xd = data(x), *yd = data(y);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

double maxNorm(N_Vector x) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (std::fabs(xd[i]) > m) m = std::fabs(xd[i]);
  }
  return m;
}

double weightedSquareSum(N_Vector x, N_Vector w) {
  const sunindextype n = len(x);
  const double *xd = data(x), *wd = data(w);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

double wrmsNorm(N_Vector x, N_Vector w) {
  const double mean = weightedSquareSum(x, w) / static_cast<double>(len(x));
  return mean <= 0.0 ? 0.0 : std::sqrt(mean);
}

double minimum(N_Vector x) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1; i < n; ++i) {
    if (xd[i] < m) m = xd[i];
  }
  return m;
}

void compare(double c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = (std::fabs(xd[i]) >= c) ? 1.0 : 0.0;
}

booleantype invTest(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const double* xd = data(x);
  double* zd = data(z);
  booleantype no_zero = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (xd[i] == 0.0) {
      no_zero = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return no_zero;
}

// Fused and vector-array operations: CVODES' generic fallbacks (a scaling, then linear sums
// accumulating into the result), vector by vector, so that aliased arguments behave the same.

/// z_i = c_0 x_0i + c_1 x_1i + ... + c_{K-1} x_{K-1,i}, summed left to right, K fixed.
template <int K>
void combine(const double* c, const double* const* x, double* z, sunindextype n) {
  for (sunindextype i = 0; i < n; ++i) {
    double sum = c[0] * x[0][i];
    for (int k = 1; k < K; ++k) sum += c[k] * x[k][i];
    z[i] = sum;
  }
}

int linearCombination(int nvec, double* c, N_Vector* X, N_Vector z) {
  // The fallback's expression, element by element: z_i = c_0 x_0i, then z_i += c_k x_ki for
  // k = 1, 2, ... (a c_k of +-1 rounds as linearSum's sum or difference: 1 x and -1 x are exact).
  // One pass unless an x_k (k >= 1) is z, whose later reads must see the partial sums, or there are
  // more than kMaxFused terms.
  constexpr int kMaxFused = 8;
  bool fallback = nvec > kMaxFused;
  for (int k = 1; k < nvec && !fallback; ++k) fallback = X[k] == z;
  if (fallback) {
    scale(c[0], X[0], z);
    for (int k = 1; k < nvec; ++k) linearSum(c[k], X[k], 1.0, z, z);
    return 0;
  }
  const double* x[kMaxFused];
  for (int k = 0; k < nvec; ++k) x[k] = data(X[k]);
  const sunindextype n = len(z);
  double* zd = data(z);
  switch (nvec) {
    case 1: combine<1>(c, x, zd, n); break;
    case 2: combine<2>(c, x, zd, n); break;
    case 3: combine<3>(c, x, zd, n); break;
    case 4: combine<4>(c, x, zd, n); break;
    case 5: combine<5>(c, x, zd, n); break;
    case 6: combine<6>(c, x, zd, n); break;
    case 7: combine<7>(c, x, zd, n); break;
    default: combine<8>(c, x, zd, n); break;
  }
  return 0;
}

int scaleAddMulti(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) linearSum(a[i], x, 1.0, Y[i], Z[i]);
  return 0;
}

int dotProdMulti(int nvec, N_Vector x, N_Vector* Y, double* dots) {
  for (int i = 0; i < nvec; ++i) dots[i] = dot(x, Y[i]);
  return 0;
}

int linearSumArray(int nvec, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) linearSum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

int scaleArray(int nvec, double* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) scale(c[i], X[i], Z[i]);
  return 0;
}

int constArray(int nvec, double c, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) constant(c, Z[i]);
  return 0;
}

int wrmsNormArray(int nvec, N_Vector* X, N_Vector* W, double* norms) {
  for (int i = 0; i < nvec; ++i) norms[i] = wrmsNorm(X[i], W[i]);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Fixed-point iteration (SUNNonlinSol_FixedPoint with m = 0).

struct FixedPoint {
  SUNNonlinSolSysFn sys = nullptr;
  SUNNonlinSolConvTestFn ctest = nullptr;
  void* ctest_data = nullptr;
  int curiter = 0, maxiters = 3;
  long niters = 0, nconvfails = 0;  // of the last solve
  N_Vector yprev = nullptr, gy = nullptr, delta = nullptr;
};

FixedPoint* content(SUNNonlinearSolver nls) { return static_cast<FixedPoint*>(nls->content); }

SUNNonlinearSolver_Type fpType(SUNNonlinearSolver) { return SUNNONLINEARSOLVER_FIXEDPOINT; }

int fpInitialize(SUNNonlinearSolver nls) {
  FixedPoint* fp = content(nls);
  if (!fp->sys || !fp->ctest) return SUN_NLS_MEM_NULL;
  fp->niters = 0;
  fp->nconvfails = 0;
  return SUN_NLS_SUCCESS;
}

void copy(N_Vector from, N_Vector to) {  // N_VScale(1, from, to)
  const sunindextype n = len(from);
  const double* f = data(from);
  double* t = data(to);
  for (sunindextype i = 0; i < n; ++i) t[i] = f[i];
}

int fpSolve(SUNNonlinearSolver nls, N_Vector y0, N_Vector ycor, N_Vector w, double tol, booleantype, void* mem) {
  FixedPoint* fp = content(nls);
  if (!y0 || !ycor || !w || !mem || !fp->sys || !fp->ctest) return SUN_NLS_MEM_NULL;
  fp->niters = 0;
  fp->nconvfails = 0;
  for (fp->curiter = 0; fp->curiter < fp->maxiters; ++fp->curiter) {
    copy(ycor, fp->yprev);
    int retval = fp->sys(ycor, fp->gy, mem);
    if (retval != SUN_NLS_SUCCESS) break;  // as SUNNonlinSol_FixedPoint: reported as a convergence failure
    copy(fp->gy, ycor);
    ++fp->niters;
    const sunindextype n = len(ycor);  // delta = ycor - yprev (N_VLinearSum(1, ycor, -1, yprev, delta))
    const double *c = data(ycor), *p = data(fp->yprev);
    double* d = data(fp->delta);
    for (sunindextype i = 0; i < n; ++i) d[i] = c[i] - p[i];
    retval = fp->ctest(nls, ycor, fp->delta, tol, w, fp->ctest_data);
    if (retval == SUN_NLS_SUCCESS) return SUN_NLS_SUCCESS;
    if (retval != SUN_NLS_CONTINUE) {
      ++fp->nconvfails;
      return retval;
    }
  }
  ++fp->nconvfails;
  return SUN_NLS_CONV_RECVR;
}

int fpFree(SUNNonlinearSolver nls) {
  if (!nls) return SUN_NLS_SUCCESS;
  if (FixedPoint* fp = content(nls)) {
    for (N_Vector v : {fp->yprev, fp->gy, fp->delta}) {
      if (v) N_VDestroy(v);
    }
    delete fp;
    nls->content = nullptr;
  }
  SUNNonlinSolFreeEmpty(nls);
  return SUN_NLS_SUCCESS;
}

int fpSetSys(SUNNonlinearSolver nls, SUNNonlinSolSysFn f) {
  if (!f) return SUN_NLS_ILL_INPUT;
  content(nls)->sys = f;
  return SUN_NLS_SUCCESS;
}

int fpSetConvTest(SUNNonlinearSolver nls, SUNNonlinSolConvTestFn f, void* data) {
  if (!f) return SUN_NLS_ILL_INPUT;
  content(nls)->ctest = f;
  content(nls)->ctest_data = data;
  return SUN_NLS_SUCCESS;
}

int fpSetMaxIters(SUNNonlinearSolver nls, int maxiters) {
  if (maxiters < 1) return SUN_NLS_ILL_INPUT;
  content(nls)->maxiters = maxiters;
  return SUN_NLS_SUCCESS;
}

int fpNumIters(SUNNonlinearSolver nls, long* n) {
  *n = content(nls)->niters;
  return SUN_NLS_SUCCESS;
}

int fpCurIter(SUNNonlinearSolver nls, int* i) {
  *i = content(nls)->curiter;
  return SUN_NLS_SUCCESS;
}

int fpNumConvFails(SUNNonlinearSolver nls, long* n) {
  *n = content(nls)->nconvfails;
  return SUN_NLS_SUCCESS;
}

}  // namespace

SUNNonlinearSolver makeFixedPointSolver(N_Vector y, SUNContext ctx) {
  if (!y) return nullptr;
  SUNNonlinearSolver nls = SUNNonlinSolNewEmpty(ctx);
  if (!nls) return nullptr;
  nls->ops->gettype = fpType;
  nls->ops->initialize = fpInitialize;
  nls->ops->solve = fpSolve;
  nls->ops->free = fpFree;
  nls->ops->setsysfn = fpSetSys;
  nls->ops->setctestfn = fpSetConvTest;
  nls->ops->setmaxiters = fpSetMaxIters;
  nls->ops->getnumiters = fpNumIters;
  nls->ops->getcuriter = fpCurIter;
  nls->ops->getnumconvfails = fpNumConvFails;
  FixedPoint* fp = new (std::nothrow) FixedPoint;
  nls->content = fp;
  if (fp) {
    fp->yprev = N_VClone(y);
    fp->gy = N_VClone(y);
    fp->delta = N_VClone(y);
  }
  if (!fp || !fp->yprev || !fp->gy || !fp->delta) {
    fpFree(nls);
    return nullptr;
  }
  return nls;
}

void installSerialVectorOps(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linearSum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inv;
  ops->nvaddconst = addConst;
  ops->nvdotprod = dot;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnorm = maxNorm;
  ops->nvmaxnormlocal = maxNorm;
  ops->nvwrmsnorm = wrmsNorm;
  ops->nvwsqrsumlocal = weightedSquareSum;
  ops->nvmin = minimum;
  ops->nvminlocal = minimum;
  ops->nvcompare = compare;
  ops->nvinvtest = invTest;
  ops->nvinvtestlocal = invTest;
  ops->nvlinearcombination = linearCombination;
  ops->nvscaleaddmulti = scaleAddMulti;
  ops->nvdotprodmulti = dotProdMulti;
  ops->nvlinearsumvectorarray = linearSumArray;
  ops->nvscalevectorarray = scaleArray;
  ops->nvconstvectorarray = constArray;
  ops->nvwrmsnormvectorarray = wrmsNormArray;
}

}  // namespace symdock
