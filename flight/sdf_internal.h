/* symdock flight — internal definitions shared by the library's sources (not installed). */
#ifndef SDF_INTERNAL_H
#define SDF_INTERNAL_H

#include <float.h>
#include <math.h>

#include "symdock_flight.h"

/* -ffast-math (and -ffinite-math-only) let the compiler assume that no value is NaN or infinite,
 * which removes the tracker's checks of its inputs and commands: such a build is refused. */
#if defined(__FAST_MATH__) || defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "symdock flight: do not build with -ffast-math or -ffinite-math-only (they remove the NaN and infinity checks, docs/flight.md §2.1)"
#endif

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

/* Finite (neither NaN nor infinite): the IEEE-754 exponent bits are not all ones. A bit test, not
 * a comparison, so that it holds whatever the compiler assumes about floating-point values. */
static inline int sdf_finite_double(double x) {
  union { double d; uint64_t u; } v;
  v.d = x;
  return ((v.u >> 52) & 0x7FFu) != 0x7FFu;
}
static inline int sdf_finite_float(float x) {
  union { float f; uint32_t u; } v;
  v.f = x;
  return ((v.u >> 23) & 0xFFu) != 0xFFu;
}
#if SDF_REAL_IS_FLOAT
#define SDF_FINITE_REAL(x) sdf_finite_float(x)
#else
#define SDF_FINITE_REAL(x) sdf_finite_double(x)
#endif
#define SDF_FINITE_TIME(x) sdf_finite_double(x)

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
