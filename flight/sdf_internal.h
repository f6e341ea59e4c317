/* symdock flight — internal definitions shared by the library's sources (not installed). */
#ifndef SDF_INTERNAL_H
#define SDF_INTERNAL_H

#include <float.h>
#include <math.h>

#include "symdock_flight.h"

/* The real type's libm functions and limits (only sqrt, sin, cos, fabs are used). */
#if SDF_REAL_IS_FLOAT
#define SDF_SQRT sqrtf
#define SDF_SIN sinf
#define SDF_COS cosf
#define SDF_FABS fabsf
#define SDF_REAL_MAX FLT_MAX
#define SDF_R(x) x##f
#else
#define SDF_SQRT sqrt
#define SDF_SIN sin
#define SDF_COS cos
#define SDF_FABS fabs
#define SDF_REAL_MAX DBL_MAX
#define SDF_R(x) x
#endif

/* Finite (neither NaN nor infinite). */
#define SDF_FINITE_REAL(x) (SDF_FABS(x) <= SDF_REAL_MAX)
#define SDF_FINITE_TIME(x) (fabs(x) <= DBL_MAX)

/* sqrt(a^2 + b^2) without overflow or underflow of the squares. */
static inline sdf_real sdf_hypot2(sdf_real a, sdf_real b) {
  const sdf_real x = SDF_FABS(a), y = SDF_FABS(b);
  const sdf_real m = x > y ? x : y;
  sdf_real rx, ry;
  if (m == SDF_R(0.0)) return SDF_R(0.0);
  rx = x / m;
  ry = y / m;
  return m * SDF_SQRT(rx * rx + ry * ry);
}

#endif /* SDF_INTERNAL_H */
