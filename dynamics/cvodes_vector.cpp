// symdock — the serial vector's arithmetic for CVODES' state vectors. See cvodes_vector.hpp.
#include "dynamics/cvodes_vector.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>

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

int linearCombination(int nvec, double* c, N_Vector* X, N_Vector z) {
  scale(c[0], X[0], z);
  for (int i = 1; i < nvec; ++i) linearSum(c[i], X[i], 1.0, z, z);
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

}  // namespace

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
