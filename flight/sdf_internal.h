/* symdock flight — internal definitions shared by the library's sources (not installed). */
#ifndef SDF_INTERNAL_H
#define SDF_INTERNAL_H

#include <math.h>

#include "symdock_flight.h"

/* -ffast-math (and -ffinite-math-only) let the compiler assume that no value is NaN or infinite,
 * which removes the tracker's checks of its inputs and commands: such a build is refused. */
#if defined(__FAST_MATH__) || defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "symdock flight: do not build with -ffast-math or -ffinite-math-only (they remove the NaN and infinity checks, docs/flight.md §2.1)"
#endif

/* A compiler barrier: no load or store is moved across it. sdf_step publishes a new hold with one
 * store of tracker->active between two barriers, so that an sdf_rate that preempts it on the same
 * core reads either the old hold or the complete new one (docs/flight.md §4.2). A single core
 * observes its own stores in program order; no hardware barrier is needed for an interrupt. */
#if defined(__GNUC__) || defined(__clang__)
#define SDF_COMPILER_BARRIER() __asm__ __volatile__("" ::: "memory")
#elif !defined(SDF_COMPILER_BARRIER)
#error "symdock flight: define SDF_COMPILER_BARRIER() for this compiler (docs/flight.md §4.2)"
#endif

/* The real type's libm functions (only sqrt, sin, cos, fabs are used) and literals. */
#if SDF_REAL_IS_FLOAT
#define SDF_SQRT sqrtf
#define SDF_SIN sinf
#define SDF_COS cosf
#define SDF_FABS fabsf
#define SDF_R(x) x##f
#else
#define SDF_SQRT sqrt
#define SDF_SIN sin
#define SDF_COS cos
#define SDF_FABS fabs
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

/* The deliberate exact comparisons of reals and of times (the build warns on == and != between
 * floating-point values, -Wfloat-equal): 1 exactly when a == b, so 0 when either is NaN, and 1 for
 * 0 and -0. (a <= b) && (a >= b), not !(a < b) && !(a > b), which would be 1 for a NaN. */
static inline int sdf_same_real(sdf_real a, sdf_real b) { return (a <= b) && (a >= b); }
static inline int sdf_same_time(sdf_time a, sdf_time b) { return (a <= b) && (a >= b); }

/* sqrt(a^2 + b^2) without overflow or underflow of the squares. */
static inline sdf_real sdf_hypot2(sdf_real a, sdf_real b) {
  const sdf_real x = SDF_FABS(a), y = SDF_FABS(b);
  const sdf_real m = x > y ? x : y;
  sdf_real r = SDF_R(0.0);
  if (!sdf_same_real(m, SDF_R(0.0))) {
    const sdf_real rx = x / m, ry = y / m;
    r = m * SDF_SQRT(rx * rx + ry * ry);
  }
  return r;
}

#endif /* SDF_INTERNAL_H */
