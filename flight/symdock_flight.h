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
#define SDF_REAL double /* the real type: double, or float with -DSDF_REAL=float */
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
#define SDF_MAX_JOINTS 50 /* N at most this (-DSDF_MAX_JOINTS=N raises it for library and callers alike) */
#endif
#define SDF_MAX_LINKS (2 * SDF_MAX_JOINTS + 1) /* n at most this */
#define SDF_MAX_FULL_JOINTS (2 * SDF_MAX_JOINTS) /* n - 1 at most this: the extent of the encoder and rate arrays */
#ifndef SDF_MAX_KNOTS
#define SDF_MAX_KNOTS 4096 /* K at most this */
#endif
#define SDF_SEARCH_STEPS 32 /* bisection steps: enough for any int32 knot count */
#define SDF_MAX_TIME 1e6              /* [s] plan durations, extra time and holds at most this */
#define SDF_MAX_VISION_DROPOUT 1000000 /* limits.max_vision_dropout at most this (no counter overflows) */
#define SDF_MIN_SAMPLING_TIME 1e-6    /* [s] dT at least this */

#define SDF_PLAN_SCHEMA 0x53444601u    /* "SDF", layout version 1 */
#define SDF_TRACKER_MAGIC 0x5344464bu  /* set by a successful sdf_init */

/* Every function returns SDF_OK or one distinct non-zero status (docs/flight.md §2.6). */
typedef enum sdf_status {
  SDF_OK = 0,                   /* success */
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

#define SDF_VALID_ENCODERS 1u /* sdf_input.valid: the encoders are valid */
#define SDF_VALID_VISION 2u /* sdf_input.valid: the camera vector is valid */

enum { SDF_INTERP_CUBIC_HERMITE = 0, SDF_INTERP_QUADRATIC = 1 };

/* The interface control document (ICD.md in an exported folder) is generated from this header
 * (docs/flight.md §2.8): every member of the structs below carries a comment whose text opens with
 * a colon and holds five fields separated by '|': unit, frame, range, the statuses a bad value makes
 * sdf_init or sdf_step return, and the description. The comment blocks whose text opens with '#'
 * are the document's sections. */

/*# Frames
 * - planning frame: the reference frame at t = 0 (docs/physics.md §2), origin at the system's
 *   centre of mass, which stays fixed (zero momentum); the plan's target motion is given in it.
 * - link 1's frame: x along link 1 from joint 1 (P_1) toward end A (P_0), i.e. along phi_1 + pi,
 *   y 90 degrees counter-clockwise from x.
 * - joint: theta_j is the angle of link j + 1 relative to link j, counter-clockwise positive
 *   (docs/physics.md §1); q_j are the N symmetric joints. */

/*# Knot-to-encoder map
 * A plan knot q = (q_1 .. q_N) is the posture whose n - 1 encoders read
 *   theta_j = theta_{n-j} = q_j,  j = 1..N
 * (for odd n the two joints of the middle link are theta_N and theta_{N+1}). The tracker maps the
 * encoders back by averaging each mirrored pair, q_j = (theta_j + theta_{n-j}) / 2
 * (sdf_symmetric_joints), and commands rate[j] = rate[n-1-j] (0-based). */

/*# Camera vector
 * target_rel is the vector from end A to the docking target in link 1's frame:
 *   target_rel = R(phi_1 + pi)^T (P_T - P_A),
 * phi_1 the outward angle of link 1 (cos and sin from sdf_forward_kinematics), R(a) the rotation
 * by a. The tracker turns it into the reference frame as dP = R(phi_1 + pi) target_rel. */

/* The structure's symmetric model (docs/physics.md §2-§4). */
typedef struct sdf_model {
  int32_t n_links;            /*: - | - | 2..SDF_MAX_LINKS | SDF_ERR_SIZE | n, the number of links */
  int32_t n_joints;           /*: - | - | n / 2 | SDF_ERR_SIZE | N, the symmetric joints */
  int32_t parity;             /*: - | - | n mod 2 | SDF_ERR_SIZE | 0 even, 1 odd */
  sdf_real l_star;            /*: m | - | >= 0, finite | SDF_ERR_PLAN_VALUE | l*: 0 (even), half the middle link (odd) */
  sdf_real total_length;      /*: m | - | > 0, finite | SDF_ERR_PLAN_VALUE | l, the chain's length */
  const sdf_real *length;     /*: m | - | [N], each > 0 and finite | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | l_i, mirrored pairs averaged */
  const sdf_real *mass_factor;/*: 1 | - | [N], each in [0, 1] | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | M_i (docs/physics.md Eq. 4) */
  const sdf_real *c;          /*: 1 | - | [N]: 1, c_N = 1/2 (even n) | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | c_i */
} sdf_model;

/* The feedback law's constants (docs/flight.md §3). */
typedef struct sdf_gains {
  sdf_real gain;              /*: 1 | - | (0, 2) | SDF_ERR_PLAN_VALUE | K dT: K = gain / dT [1/s] */
  sdf_real feedback_sigma0;   /*: m/rad | - | > 0, finite | SDF_ERR_PLAN_VALUE | t < T: sigma_0 = lambda_0 of the variable-damping inverse */
  sdf_real final_sigma0;      /*: m/rad | - | >= 0, finite | SDF_ERR_PLAN_VALUE | t >= T: damping threshold sigma_0 */
  sdf_real final_lambda0;     /*: m/rad | - | >= 0, finite | SDF_ERR_PLAN_VALUE | t >= T: damping lambda_0 */
  sdf_real singular_threshold;/*: m/rad | - | >= 0, finite | SDF_ERR_PLAN_VALUE | t >= T: safe hold (SDF_ERR_SINGULAR) below this sigma_min; 0 disables */
  sdf_real speed;             /*: m/s | - | > 0, finite | SDF_ERR_PLAN_VALUE | V_e, the approach speed after T */
  sdf_real capture_tolerance; /*: m | - | > 0, finite | SDF_ERR_PLAN_VALUE | capture when the camera range is below it at a sample t >= T */
  int32_t terminal_ramp;      /*: - | - | 0, 1, 2 | SDF_ERR_PLAN_VALUE | the hold ending at T (docs/flight.md §3.3): 0 hold the
                                 correction, 1 ramp it to zero, 2 ramp it to the arrival correction */
} sdf_gains;

typedef struct sdf_limits {
  sdf_real max_rate;          /*: rad/s | joint | > 0, finite | SDF_ERR_PLAN_VALUE | |rate_j| limit; commands are scaled down uniformly */
  sdf_real encoder_min;       /*: rad | joint | < encoder_max, finite | SDF_ERR_PLAN_VALUE | lowest accepted encoder reading */
  sdf_real encoder_max;       /*: rad | joint | > encoder_min, finite | SDF_ERR_PLAN_VALUE | highest accepted encoder reading */
  sdf_real max_target_range;  /*: m | link 1 | > 0, finite | SDF_ERR_PLAN_VALUE | vision: a |target_rel| component beyond it is invalid */
  int32_t max_vision_dropout; /*: samples | - | 0..SDF_MAX_VISION_DROPOUT | SDF_ERR_PLAN_VALUE | samples in a row without vision before the safe hold */
} sdf_limits;

typedef struct sdf_timing {
  sdf_time sampling_time;     /*: s | - | [SDF_MIN_SAMPLING_TIME, SDF_MAX_TIME], >= 1e-7 max(1, T + extra_time) | SDF_ERR_PLAN_VALUE | dT */
  sdf_time extra_time;        /*: s | - | [0, SDF_MAX_TIME] | SDF_ERR_PLAN_VALUE | pure feedback after T */
  sdf_time max_hold;          /*: s | - | [dT, SDF_MAX_TIME] | SDF_ERR_PLAN_VALUE | longest accepted interval between two samples */
} sdf_timing;

/* The plan's joint trajectory q(t) on [0, T], T = knot_t[K-1]: exactly the knots that the planner
 * returns and validation replays (docs/physics.md §10). */
typedef struct sdf_trajectory {
  int32_t interpolation;      /*: - | - | SDF_INTERP_CUBIC_HERMITE (0), SDF_INTERP_QUADRATIC (1) | SDF_ERR_SIZE | the interpolant between knots */
  int32_t n_knots;            /*: - | - | 2..SDF_MAX_KNOTS | SDF_ERR_SIZE | K */
  const sdf_time *knot_t;     /*: s | - | [K]: knot_t[0] = 0, strictly increasing, <= SDF_MAX_TIME | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | knot times */
  const sdf_real *knot_q;     /*: rad | joint | [K*N], finite | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | knot-major: q_j(t_k) = knot_q[k*N + j] */
  const sdf_real *knot_qd;    /*: rad/s | joint | [K*N], finite | SDF_ERR_NULL, SDF_ERR_PLAN_VALUE | qdot_j(t_k) = knot_qd[k*N + j] */
} sdf_trajectory;

/* Target motion in the planning frame. */
typedef struct sdf_target {
  sdf_real p0[2];             /*: m | planning | finite | SDF_ERR_PLAN_VALUE | P_T(0) */
  sdf_real v[2];              /*: m/s | planning | finite | SDF_ERR_PLAN_VALUE | dP_T/dt */
} sdf_target;

/* A plan: const data, normally generated (docs/flight.md §2.2); the arrays are not copied. */
typedef struct sdf_plan {
  uint32_t schema;            /*: - | - | SDF_PLAN_SCHEMA | SDF_ERR_SCHEMA | layout version of the plan */
  uint32_t real_size;         /*: bytes | - | sizeof(sdf_real): 8 or 4 | SDF_ERR_SCHEMA | the real type the data is for */
  sdf_model model;            /*: - | - | sdf_model | - | the structure */
  sdf_gains gains;            /*: - | - | sdf_gains | - | the law's constants */
  sdf_limits limits;          /*: - | - | sdf_limits | - | the limits */
  sdf_timing timing;          /*: - | - | sdf_timing | - | the sampling */
  sdf_trajectory trajectory;  /*: - | - | sdf_trajectory | - | the planned joint trajectory */
  sdf_target target;          /*: - | - | sdf_target | - | the target's motion */
  uint32_t header_crc;        /*: - | - | CRC-32/ISO-HDLC | SDF_ERR_HEADER_CRC | of the scalar fields (docs/flight.md §2.3) */
  uint32_t crc;               /*: - | - | CRC-32/ISO-HDLC | SDF_ERR_CRC | of the scalar fields and every array */
} sdf_plan;

/* One control sample's measurements. */
typedef struct sdf_input {
  sdf_time t;                            /*: s | plan time | finite; after the previous sample, at most max_hold after it (first: in [t_start, t_start + max_hold]) | SDF_ERR_TIME_INVALID, SDF_ERR_TIME_BACKWARDS, SDF_ERR_TIME_JUMP | the sample's time since the plan's start */
  sdf_real theta[SDF_MAX_FULL_JOINTS];   /*: rad | joint | [n-1] used, each in [encoder_min, encoder_max] | SDF_ERR_ENCODER | encoders theta_1..theta_{n-1} (docs/physics.md §1) */
  sdf_real target_rel[2];                /*: m | link 1 | each component within +-max_target_range | SDF_WARN_VISION_DROPOUT, SDF_ERR_VISION_LOST | the camera vector: target - end A (section Camera vector) */
  uint32_t valid;                        /*: - | - | SDF_VALID_ENCODERS, SDF_VALID_VISION bits | SDF_ERR_ENCODER, SDF_WARN_VISION_DROPOUT, SDF_ERR_VISION_LOST | which measurements are valid */
} sdf_input;

typedef struct sdf_output {
  sdf_real rate[SDF_MAX_FULL_JOINTS];    /*: rad/s | joint | [n-1] used, each within +-max_rate; 0 in CAPTURED and SAFE_HOLD | - | command thetadot_1..thetadot_{n-1} at t */
  int32_t mode;                          /*: - | - | an sdf_mode value, 1..5 | - | the tracker's mode after the sample */
  int32_t status;                        /*: - | - | an sdf_status value, 0..20 | - | what sdf_step returned */
  sdf_time t_next;                       /*: s | plan time | > t unless CAPTURED or SAFE_HOLD | - | the time the tracker wants its next sample */
  sdf_real sigma_min;                    /*: m/rad | - | >= 0 (0 if unknown) | - | sigma_min(J_v(q)) at this sample */
  sdf_real distance;                     /*: m | - | >= 0 (0 without vision) | - | the camera range |target_rel| */
} sdf_output;

/* The command of one hold, what sdf_rate reads (docs/flight.md §4.2). */
typedef struct sdf_hold {
  sdf_time t_k;                          /*: s | plan time | - | - | the hold's sample time */
  sdf_time length;                       /*: s | - | (0, max_hold] | - | its planned length h */
  int32_t mode;                          /*: - | - | SDF_MODE_TRACK, _TERMINAL, _FEEDBACK; 0 before the first sample | - | the hold's mode */
  int32_t ramp;                          /*: - | - | 0, 1 | - | 1: the ramped terminal hold (docs/flight.md §3.3) */
  sdf_real corr[SDF_MAX_JOINTS];         /*: rad/s | joint | [N] used | - | TRACK, TERMINAL: the held correction; FEEDBACK: the held symmetric rate, already scaled */
  sdf_real arrival[SDF_MAX_JOINTS];      /*: rad/s | joint | [N] used | - | the arrival correction of the terminal hold */
} sdf_hold;

/* The tracker's state: allocate one per plan (static storage or stack), fill it with sdf_init.
 * Read-only for the caller. The two holds are a double buffer: sdf_step writes the one that
 * sdf_rate does not read, then publishes it by one store of `active` (docs/flight.md §4.2). */
typedef struct sdf_tracker {
  uint32_t magic;                        /*: - | - | SDF_TRACKER_MAGIC when initialised | SDF_ERR_NOT_INITIALISED | set last by a successful sdf_init */
  const sdf_plan *plan;                  /*: - | - | the plan sdf_init checked | SDF_ERR_NOT_INITIALISED | not copied: it must outlive the tracker */
  sdf_time duration;                     /*: s | - | > 0 | - | T */
  sdf_time t_eps;                        /*: s | - | 1e-9 max(1, T + extra_time) | - | time comparison tolerance */
  sdf_time t_start;                      /*: s | plan time | [0, T + extra_time) | SDF_ERR_TIME_RANGE | the first sample's earliest time: 0, or the resume time */
  sdf_real k_gain;                       /*: 1/s | - | gain / dT | - | K */
  sdf_real inv_dt;                       /*: 1/s | - | 1 / dT | - | the sampling rate */
  int32_t started;                       /*: - | - | 0, 1 | - | a sample was taken */
  int32_t vision_missing;                /*: samples | - | 0..max_vision_dropout + 1 | - | samples in a row without valid vision */
  int32_t mode;                          /*: - | - | an sdf_mode value | - | the mode sdf_rate and sdf_step obey */
  int32_t fault;                         /*: - | - | an sdf_status value | - | the cause of the safe hold (SDF_OK otherwise) */
  int32_t active;                        /*: - | - | 0, 1 | - | the hold sdf_rate reads */
  sdf_time t_k;                          /*: s | plan time | - | - | time of the last accepted sample */
  sdf_time t_next;                       /*: s | plan time | - | - | the time the tracker wants its next sample */
  sdf_hold holds[2];                     /*: - | - | sdf_hold | - | the published hold and the one being written */
  sdf_real ws_q[SDF_MAX_JOINTS];         /*: rad | joint | - | - | sdf_step's workspace: q of the encoders */
  sdf_real ws_qp[SDF_MAX_JOINTS];        /*: rad | joint | - | - | sdf_step's workspace: q of the plan at t_k */
  sdf_real ws_jx[SDF_MAX_JOINTS];        /*: m/rad | planning | - | - | sdf_step's workspace: J_v's x row */
  sdf_real ws_jy[SDF_MAX_JOINTS];        /*: m/rad | planning | - | - | sdf_step's workspace: J_v's y row */
  sdf_real ws_qT[SDF_MAX_JOINTS];        /*: rad | joint | - | - | sdf_step's workspace: q_plan(T) */
  sdf_real ws_qdT[SDF_MAX_JOINTS];       /*: rad/s | joint | - | - | sdf_step's workspace: qdot_plan(T) */
} sdf_tracker;

/* The ABI (docs/flight.md §2.1): the interface structs hold fixed-width integers and reals only
 * (no enums, whose size depends on -fshort-enums); their layout depends on SDF_REAL and
 * SDF_MAX_JOINTS, which the library and every caller must share. SDF_ABI_TAG encodes both, and
 * sdf_init / sdf_init_at are macros that pass the caller's tag and struct sizes to sdf_init_abi,
 * which refuses a caller built otherwise (SDF_ERR_ABI) before it touches the tracker. */
#define SDF_ABI_VERSION 2u /* the interface structs' layout version */
#define SDF_ABI_TAG (((uint32_t)SDF_ABI_VERSION << 24) | ((uint32_t)sizeof(sdf_real) << 16) | (uint32_t)SDF_MAX_JOINTS) /* sdf_init passes it to sdf_init_abi */
/* Compile-time checks of the configuration (a negative array size stops the compilation). */
typedef char sdf_check_real_size[(sizeof(sdf_real) == 4u || sizeof(sdf_real) == 8u) ? 1 : -1];
typedef char sdf_check_max_joints[(SDF_MAX_JOINTS >= 1 && SDF_MAX_JOINTS <= 65535) ? 1 : -1];
typedef char sdf_check_max_knots[(SDF_MAX_KNOTS >= 2 && SDF_MAX_KNOTS <= 1000000) ? 1 : -1];
/* K N, the length of the knot arrays, fits an int32_t (and a 32-bit size_t): no index overflows. */
typedef char sdf_check_knot_extent[((unsigned long long)SDF_MAX_KNOTS * (unsigned long long)SDF_MAX_JOINTS <= 0x7FFFFFFFull) ? 1 : -1];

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
 * writes n - 1 rates (zeros on any non-OK status). On one core it may run in an interrupt that
 * preempts sdf_step on the same tracker, or be preempted by it (docs/flight.md §4.2): it then
 * returns the command of the previous hold or of the new one, never a mixture. Not for two cores
 * or threads without a lock. */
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
