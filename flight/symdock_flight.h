/* symdock flight — the onboard docking tracker, freestanding C99.
 *
 * This header is the interface control document in code; docs/flight.md is its prose (types,
 * units, frames, statuses, modes, safe commands, the law and the resources). The law is the
 * sampled-data tracker of docs/physics.md §12 reformulated for the sensors of a flight computer
 * (docs/flight.md §3): joint encoders and a camera on end A.
 *
 * Rules of the implementation: no heap, no stdio, no global or static mutable state, no recursion,
 * every loop bounded by a compile-time maximum below, only sqrt, sin, cos and fabs from libm (their
 * float versions in the float build). All state lives in the caller's sdf_tracker.
 *
 * Real type: sdf_real is double unless the build defines SDF_REAL=float. Times are double in both
 * builds (sdf_time). */
#ifndef SYMDOCK_FLIGHT_H
#define SYMDOCK_FLIGHT_H

#include <stddef.h>
#include <stdint.h>

#if defined(SDF_HOST_FLOAT_NAMES) || defined(SDF_HOST_WIDE_NAMES)
#include "sdf_host_names.h"
#endif

#ifndef SDF_REAL
#define SDF_REAL double
#endif
typedef SDF_REAL sdf_real;
typedef double sdf_time; /* s */

/* SDF_REAL_IS_FLOAT is 1 in the float build and 0 in the double build (any other SDF_REAL is
 * rejected by sdf_types_check in sdf_tracker.c). */
#define SDF_REAL_IS_double 0
#define SDF_REAL_IS_float 1
#define SDF_CAT_(a, b) a##b
#define SDF_CAT(a, b) SDF_CAT_(a, b)
#define SDF_REAL_IS_FLOAT SDF_CAT(SDF_REAL_IS_, SDF_REAL)

/* Compile-time maxima (docs/flight.md §2.1). N up to 50 symmetric joints: 101 links. A build may
 * raise SDF_MAX_JOINTS (every translation unit of the build and its callers alike): the wide host
 * build does (docs/flight.md §5.1), and so does an exported plan with more joints. */
#ifndef SDF_MAX_JOINTS
#define SDF_MAX_JOINTS 50
#endif
#define SDF_MAX_LINKS (2 * SDF_MAX_JOINTS + 1)
#define SDF_MAX_FULL_JOINTS (2 * SDF_MAX_JOINTS) /* n - 1 */
#ifndef SDF_MAX_KNOTS
#define SDF_MAX_KNOTS 4096
#endif
#define SDF_SEARCH_STEPS 32 /* bisection steps: enough for any int32 knot count */
#define SDF_MAX_TIME 1e6              /* [s] plan durations, extra time and holds at most this */
#define SDF_MAX_VISION_DROPOUT 1000000 /* limits.max_vision_dropout at most this (no counter overflows) */
#define SDF_MIN_SAMPLING_TIME 1e-6    /* [s] */

#define SDF_PLAN_SCHEMA 0x53444601u    /* "SDF", layout version 1 */
#define SDF_TRACKER_MAGIC 0x5344464bu  /* set by a successful sdf_init */

/* Every function returns SDF_OK or one distinct non-zero status (docs/flight.md §2.6). */
typedef enum sdf_status {
  SDF_OK = 0,
  SDF_ERR_NULL = 1,             /* a pointer argument is NULL */
  SDF_ERR_NOT_INITIALISED = 2,  /* the tracker did not pass sdf_init */
  SDF_ERR_SCHEMA = 3,           /* plan schema or real size is not this build's */
  SDF_ERR_SIZE = 4,             /* n, N, parity, K inconsistent or beyond the maxima */
  SDF_ERR_HEADER_CRC = 5,       /* CRC-32 of the plan's scalar fields differs */
  SDF_ERR_CRC = 6,              /* CRC-32 of the whole plan differs */
  SDF_ERR_PLAN_VALUE = 7,       /* a plan value outside its range */
  SDF_ERR_TIME_INVALID = 8,     /* t not finite */
  SDF_ERR_TIME_BACKWARDS = 9,   /* t not after the previous sample (first sample: t < t_start, 0 unless resumed) */
  SDF_ERR_TIME_JUMP = 10,       /* t more than max_hold after the previous sample (first: after t_start) */
  SDF_ERR_ENCODER = 11,         /* encoders flagged invalid, not finite or outside their range */
  SDF_WARN_VISION_DROPOUT = 12, /* no valid vision at this sample (up to max_vision_dropout in a row) */
  SDF_ERR_VISION_LOST = 13,     /* no valid vision for more than max_vision_dropout samples in a row */
  SDF_ERR_SINGULAR = 14,        /* sigma_min(J_v) below the guard at a sample t >= T */
  SDF_ERR_TIMEOUT = 15,         /* T + extra_time reached without capture */
  SDF_ERR_NUMERIC = 16,         /* a computed command was not finite */
  SDF_ERR_SAFE_HOLD = 17,       /* latched in safe hold (sdf_tracker.fault holds the cause) */
  SDF_ERR_NO_SAMPLE = 18,       /* sdf_rate before the first sdf_step */
  SDF_ERR_TIME_RANGE = 19,      /* sdf_rate: t outside the current hold; sdf_init_at: t_start outside [0, T + extra_time) */
  SDF_ERR_ABI = 20              /* sdf_init: the caller was compiled with another SDF_REAL, SDF_MAX_JOINTS or layout */
} sdf_status;

typedef enum sdf_mode {
  SDF_MODE_TRACK = 1,     /* t < T: feed-forward of the plan + held feedback correction */
  SDF_MODE_TERMINAL = 2,  /* the hold ending at T: the correction ramps to zero at T */
  SDF_MODE_FEEDBACK = 3,  /* t >= T: pure feedback toward the target (paper Eq. 43) */
  SDF_MODE_CAPTURED = 4,  /* |dP| < capture tolerance at a sample t >= T: zero rate */
  SDF_MODE_SAFE_HOLD = 5  /* latched after a fault: zero rate */
} sdf_mode;

#define SDF_VALID_ENCODERS 1u
#define SDF_VALID_VISION 2u

enum { SDF_INTERP_CUBIC_HERMITE = 0, SDF_INTERP_QUADRATIC = 1 };

/* The structure's symmetric model (docs/physics.md §2-§4), reference frame of docs/physics.md §2. */
typedef struct sdf_model {
  int32_t n_links;            /* n, 2..SDF_MAX_LINKS */
  int32_t n_joints;           /* N = n / 2 */
  int32_t parity;             /* n mod 2: 0 even, 1 odd */
  sdf_real l_star;            /* l* [m]: 0 (even), half the middle link (odd) */
  sdf_real total_length;      /* l [m] */
  const sdf_real *length;     /* l_i [N] [m], mirrored pairs averaged */
  const sdf_real *mass_factor;/* M_i [N] (Eq. 4), >= 0 */
  const sdf_real *c;          /* c_i [N]: 1, c_N = 1/2 (even) or 1 (odd) */
} sdf_model;

/* The feedback law's constants (docs/flight.md §3). */
typedef struct sdf_gains {
  sdf_real gain;              /* K dT in (0, 2): K = gain / dT [1/s] */
  sdf_real feedback_sigma0;   /* t < T: sigma_0 = lambda_0 of the variable-damping inverse [m/rad] */
  sdf_real final_sigma0;      /* t >= T: damping threshold sigma_0 [m/rad] */
  sdf_real final_lambda0;     /* t >= T: damping lambda_0 [m/rad] */
  sdf_real singular_threshold;/* t >= T: safe hold below this sigma_min [m/rad]; 0 disables */
  sdf_real speed;             /* V_e [m/s] */
  sdf_real capture_tolerance; /* [m] */
  int32_t terminal_ramp;      /* the hold ending at T (docs/flight.md §3.3): 0 hold the correction, 1 ramp it
                                 to zero, 2 ramp it to the arrival correction (the planned arrival velocity) */
} sdf_gains;

typedef struct sdf_limits {
  sdf_real max_rate;          /* |thetadot_j| limit [rad/s]; commands are scaled down uniformly */
  sdf_real encoder_min;       /* accepted encoder range [rad] */
  sdf_real encoder_max;
  sdf_real max_target_range;  /* vision: |target_rel| components beyond it are invalid [m] */
  int32_t max_vision_dropout; /* samples in a row without vision before the safe hold */
} sdf_limits;

typedef struct sdf_timing {
  sdf_time sampling_time;     /* dT [s] */
  sdf_time extra_time;        /* pure feedback after T [s] */
  sdf_time max_hold;          /* longest accepted interval between two samples [s], >= dT */
} sdf_timing;

/* The plan's joint trajectory q(t) on [0, T], T = knot_t[K-1]: exactly the knots that the planner
 * returns and validation replays (docs/physics.md §10). */
typedef struct sdf_trajectory {
  int32_t interpolation;      /* SDF_INTERP_CUBIC_HERMITE or SDF_INTERP_QUADRATIC */
  int32_t n_knots;            /* K, 2..SDF_MAX_KNOTS */
  const sdf_time *knot_t;     /* [K] [s], knot_t[0] = 0, strictly increasing */
  const sdf_real *knot_q;     /* [K*N] [rad], knot-major: q_j(t_k) = knot_q[k*N + j] */
  const sdf_real *knot_qd;    /* [K*N] [rad/s] */
} sdf_trajectory;

/* Target motion in the planning frame (the reference frame at t = 0, origin at the CoM). */
typedef struct sdf_target {
  sdf_real p0[2];             /* P_T(0) [m] */
  sdf_real v[2];              /* dP_T/dt [m/s] */
} sdf_target;

/* A plan: const data, normally generated (docs/flight.md §2.2); the arrays are not copied. */
typedef struct sdf_plan {
  uint32_t schema;            /* SDF_PLAN_SCHEMA */
  uint32_t real_size;         /* sizeof(sdf_real) the data is for: 8 or 4 */
  sdf_model model;
  sdf_gains gains;
  sdf_limits limits;
  sdf_timing timing;
  sdf_trajectory trajectory;
  sdf_target target;
  uint32_t header_crc;        /* CRC-32/ISO-HDLC of the scalar fields (docs/flight.md §2.3) */
  uint32_t crc;               /* CRC-32/ISO-HDLC of the scalar fields and every array */
} sdf_plan;

/* One control sample's measurements. */
typedef struct sdf_input {
  sdf_time t;                            /* [s] since the plan's start */
  sdf_real theta[SDF_MAX_FULL_JOINTS];   /* encoders theta_1..theta_{n-1} [rad] (docs/physics.md §1) */
  sdf_real target_rel[2];                /* target - end A in link 1's frame [m] (docs/flight.md §2.4) */
  uint32_t valid;                        /* SDF_VALID_ENCODERS | SDF_VALID_VISION */
} sdf_input;

typedef struct sdf_output {
  sdf_real rate[SDF_MAX_FULL_JOINTS];    /* command thetadot_1..thetadot_{n-1} at t [rad/s] */
  int32_t mode;                          /* an sdf_mode value */
  int32_t status;                        /* the sdf_status value sdf_step returned */
  sdf_time t_next;                       /* the time the tracker wants its next sample [s] */
  sdf_real sigma_min;                    /* sigma_min(J_v(q)) at this sample [m/rad] (0 if unknown) */
  sdf_real distance;                     /* camera range |target_rel| [m] (0 without vision) */
} sdf_output;

/* The tracker's state: allocate one per plan (static storage or stack), fill it with sdf_init.
 * Read-only for the caller. */
typedef struct sdf_tracker {
  uint32_t magic;                        /* SDF_TRACKER_MAGIC when initialised */
  const sdf_plan *plan;
  sdf_time duration;                     /* T [s] */
  sdf_time t_eps;                        /* time comparison tolerance [s] */
  sdf_time t_start;                      /* the first sample's earliest time: 0, or the resume time [s] */
  sdf_real k_gain;                       /* K = gain / dT [1/s] */
  sdf_real inv_dt;                       /* 1 / dT [1/s] */
  int32_t started;                       /* a sample was taken */
  int32_t ramp;                          /* the current hold is the ramped terminal hold */
  int32_t vision_missing;                /* samples in a row without valid vision */
  int32_t mode;                          /* an sdf_mode value */
  int32_t fault;                         /* the sdf_status that caused the safe hold (SDF_OK otherwise) */
  sdf_time t_k;                          /* time of the current hold's sample [s] */
  sdf_time hold;                         /* its planned length h [s] */
  sdf_time t_next;
  sdf_real corr[SDF_MAX_JOINTS];         /* held correction, t < T [rad/s] */
  sdf_real held[SDF_MAX_JOINTS];         /* held symmetric rate, t >= T, already scaled [rad/s] */
  /* workspace of sdf_step */
  sdf_real ws_q[SDF_MAX_JOINTS];             /* q of the encoders */
  sdf_real ws_qp[SDF_MAX_JOINTS];            /* q of the plan at t_k */
  sdf_real ws_jx[SDF_MAX_JOINTS], ws_jy[SDF_MAX_JOINTS];
  sdf_real arrival[SDF_MAX_JOINTS];          /* arrival correction of the terminal hold (docs/flight.md §3.3) [rad/s] */
  sdf_real ws_qT[SDF_MAX_JOINTS], ws_qdT[SDF_MAX_JOINTS];  /* q_plan(T), qdot_plan(T) */
} sdf_tracker;

/* The ABI (docs/flight.md §2.1): the interface structs hold fixed-width integers and reals only
 * (no enums, whose size depends on -fshort-enums); their layout depends on SDF_REAL and
 * SDF_MAX_JOINTS, which the library and every caller must share. SDF_ABI_TAG encodes both, and
 * sdf_init / sdf_init_at are macros that pass the caller's tag and struct sizes to sdf_init_abi,
 * which refuses a caller built otherwise (SDF_ERR_ABI) before it touches the tracker. */
#define SDF_ABI_VERSION 1u
#define SDF_ABI_TAG (((uint32_t)SDF_ABI_VERSION << 24) | ((uint32_t)sizeof(sdf_real) << 16) | (uint32_t)SDF_MAX_JOINTS)
/* Compile-time checks of the configuration (a negative array size stops the compilation). */
typedef char sdf_check_real_size[(sizeof(sdf_real) == 4u || sizeof(sdf_real) == 8u) ? 1 : -1];
typedef char sdf_check_max_joints[(SDF_MAX_JOINTS >= 1 && SDF_MAX_JOINTS <= 65535) ? 1 : -1];
typedef char sdf_check_max_knots[(SDF_MAX_KNOTS >= 2 && SDF_MAX_KNOTS <= 1000000) ? 1 : -1];

#ifdef __cplusplus
extern "C" {
#endif

/* sdf_init: checks the caller's ABI, the plan (schema, real size, sizes, header CRC, CRC, values)
 * and resets the tracker. On failure the tracker is left uninitialised (sdf_step then returns
 * SDF_ERR_NOT_INITIALISED). A macro over sdf_init_abi (below). */
sdf_status sdf_init_abi(sdf_tracker *tracker, const sdf_plan *plan, sdf_time t_start, uint32_t abi_tag,
                        uint32_t tracker_size, uint32_t input_size, uint32_t output_size);
#define sdf_init(tracker, plan) sdf_init_at((tracker), (plan), 0.0)
/* The resume (docs/flight.md §4.1): sdf_init, then the first sample is accepted in
 * [t_start, t_start + max_hold] instead of [0, max_hold]. t_start must be finite and in
 * [0, T + extra_time), else SDF_ERR_TIME_RANGE (and the tracker is left uninitialised). The law
 * needs no history (its correction is recomputed at every sample): a tracker resumed at a sample's
 * time commands what one initialised at 0 and flown to it would, except that the count of samples
 * without vision starts again at 0. sdf_init(tr, plan) is sdf_init_at(tr, plan, 0). */
#define sdf_init_at(tracker, plan, t_start)                                                                   \
  sdf_init_abi((tracker), (plan), (t_start), SDF_ABI_TAG, (uint32_t)sizeof(sdf_tracker), (uint32_t)sizeof(sdf_input), \
               (uint32_t)sizeof(sdf_output))
/* sdf_init_abi: sdf_init_at with the caller's SDF_ABI_TAG and sizes of sdf_tracker, sdf_input and
 * sdf_output, compared with the library's first (SDF_ERR_ABI: only tracker->magic, its first
 * field, is cleared). Call it through the two macros above. */
/* One control sample: validates the input, updates the held command, writes the command at in->t.
 * out->rate is always the command to apply (the safe command on a fault); out->status == return. */
sdf_status sdf_step(sdf_tracker *tracker, const sdf_input *in, sdf_output *out);
/* The command at any t of the current hold [t_k, t_k + max_hold] (a servo loop between samples);
 * writes n - 1 rates (zeros on any non-OK status). */
sdf_status sdf_rate(const sdf_tracker *tracker, double t, sdf_real rate[]);

/* Building blocks, exported for the tests and ground tools (docs/flight.md §2.7). */

/* CRC-32/ISO-HDLC (reflected 0xEDB88320, init and final xor 0xFFFFFFFF; boost::crc_32_type),
 * zlib convention: start with crc = 0, chain calls; sdf_crc32(0, "123456789", 9) = 0xCBF43926.
 * data NULL: no bytes (returns crc). */
uint32_t sdf_crc32(uint32_t crc, const unsigned char *data, size_t size);
/* CRC of the serialised scalar fields / of everything (docs/flight.md §2.3). sdf_plan_crc reads
 * K*N values per array: call it only on a plan whose sizes passed the checks of sdf_init. */
uint32_t sdf_plan_header_crc(const sdf_plan *plan);
uint32_t sdf_plan_crc(const sdf_plan *plan);
/* q = mirrored encoder pairs averaged (docs/physics.md §2): theta [n-1] -> q [N]. */
void sdf_symmetric_joints(const sdf_model *model, const sdf_real theta[], sdf_real q[]);
/* End A (X_0, Y_0) in the reference frame (Eq. 2) and, when j_x and j_y are not NULL, J_v (Eq. 11);
 * *cos_phi1 and *sin_phi1 (when not NULL) of phi_1, link 1's outward angle. */
void sdf_forward_kinematics(const sdf_model *model, const sdf_real q[], sdf_real p_a[2], sdf_real j_x[],
                            sdf_real j_y[], sdf_real *cos_phi1, sdf_real *sin_phi1);
/* Smallest singular value of the 2 x N J_v [m/rad] (its norm for N = 1). */
sdf_real sdf_sigma_min(int32_t n, const sdf_real j_x[], const sdf_real j_y[]);
/* qd = J^T (J J^T + lambda^2 I)^{-1} v with the variable damping lambda^2 = (1 - (s/sigma0)^2) lambda0^2
 * below sigma0 (undamped above; least squares for N = 1); returns sigma_min. qd = 0 when the system
 * is exactly singular. */
sdf_real sdf_solve_rate(int32_t n, const sdf_real j_x[], const sdf_real j_y[], const sdf_real v[2], sdf_real sigma0,
                        sdf_real lambda0, sdf_real qd[]);
/* q(t) and qdot(t) (either may be NULL) of the trajectory, t clamped into [0, T] (planner/trajectory.hpp).
 * Writes zeros for a NULL or invalid trajectory (NULL arrays, K outside [2, SDF_MAX_KNOTS]) or a
 * non-finite t, and nothing for n outside [1, SDF_MAX_JOINTS]. */
void sdf_trajectory_evaluate(const sdf_trajectory *trajectory, int32_t n, sdf_time t, sdf_real q[], sdf_real qd[]);

#ifdef __cplusplus
}
#endif

#endif /* SYMDOCK_FLIGHT_H */
