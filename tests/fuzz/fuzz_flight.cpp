// libFuzzer target: the C flight tracker (flight/, docs/flight.md) under arbitrary inputs. No input
// sequence may crash it, trip ASan or UBSan, or break its contract (docs/flight.md §2.6, §4):
//   - every call returns SDF_OK or a listed sdf_status, and sdf_step's out->status equals it;
//   - every rate it writes (sdf_step's and sdf_rate's) is finite and within max_rate;
//   - a fault (any status but SDF_OK and SDF_WARN_VISION_DROPOUT) commands zero rate;
//   - out->mode is one of the five modes; SAFE_HOLD and CAPTURED command zero rate.
// The bytes drive a plan (a valid Table 1 plan whose scalar and array values the input may change,
// resealed with correct CRCs or not; sizes and pointers stay consistent with the arrays, the
// documented precondition of sdf_plan_crc) and then up to 64 calls of sdf_step / sdf_rate /
// sdf_init / sdf_init_at (a resume at any time) / sdf_init_abi (any ABI tag) with times, encoder angles, camera vectors and validity flags from the input (finite,
// near the plan, or raw bit patterns: NaN, infinities, huge values).
#include "symdock_flight.h"

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>

namespace {

constexpr int kN = 2, kK = 6, kJoints = 3;

struct FuzzPlan {
  sdf_real length[kN] = {0.3, 0.3};
  sdf_real mass_factor[kN] = {0.69419375543951256, 0.23705395996518711};
  sdf_real c[kN] = {1.0, 0.5};
  sdf_time knot_t[kK] = {0.0, 0.8, 1.6, 2.4, 3.2, 4.0};
  sdf_real knot_q[kK * kN] = {-2.0944, 2.0944, -2.05, 2.06, -1.95, 1.98, -1.80, 1.85, -1.62, 1.70, -1.5, 1.6};
  sdf_real knot_qd[kK * kN] = {0.0, 0.0, 0.08, -0.06, 0.16, -0.12, 0.2, -0.14, 0.18, -0.13, 0.1, -0.08};
  sdf_plan plan{};
  FuzzPlan() {
    plan.schema = SDF_PLAN_SCHEMA;
    plan.real_size = sizeof(sdf_real);
    plan.model = {4, kN, 0, 0.0, 1.2, length, mass_factor, c};
    plan.gains = {0.5, 0.048, 0.001, 0.01, 0.0012, 0.03, 0.005, 1};
    plan.limits = {0.5, -3.2, 3.2, 2.4, 2};
    plan.timing = {0.4, 4.0, 0.5};
    plan.trajectory = {SDF_INTERP_CUBIC_HERMITE, kK, knot_t, knot_q, knot_qd};
    plan.target = {{0.5, 0.05}, {0.0, 0.0}};
    seal();
  }
  void seal() {
    plan.header_crc = sdf_plan_header_crc(&plan);
    plan.crc = sdf_plan_crc(&plan);
  }
};

[[noreturn]] void finding(const char* what, int status) {
  std::fprintf(stderr, "fuzz_flight: contract broken: %s (status %d)\n", what, status);
  std::abort();
}

/// A double from the input: a plausible value around `center` +- `spread`, or raw bits.
double value(FuzzedDataProvider& in, double center, double spread) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: {
      std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
    case 1: {
      constexpr double kInf = std::numeric_limits<double>::infinity();
      return in.PickValueInArray<double>({0.0, -0.0, kInf, -kInf, std::numeric_limits<double>::quiet_NaN(), 1e300,
                                          -1e300, 1e-300});
    }
    default: return center + spread * (in.ConsumeProbability<double>() * 2.0 - 1.0);
  }
}

sdf_real real(double v) { return static_cast<sdf_real>(v); }

void checkRates(const sdf_real* r, int n, double max_rate, bool zero, int status) {
  for (int j = 0; j < n; ++j) {
    const double v = static_cast<double>(r[j]);
    if (!std::isfinite(v)) finding("a non-finite rate", status);
    if (std::fabs(v) > max_rate * (1.0 + 1e-5)) finding("a rate beyond max_rate", status);
    if (zero && v != 0.0) finding("a non-zero safe command", status);
  }
}

bool validStatus(int s) { return s >= SDF_OK && s <= SDF_ERR_ABI; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  FuzzPlan fp;
  // Plan edits: values only (sizes and pointers stay consistent with the arrays).
  const int edits = in.ConsumeIntegralInRange<int>(0, 3);
  for (int e = 0; e < edits; ++e) {
    sdf_real* fields[] = {&fp.plan.gains.gain, &fp.plan.gains.feedback_sigma0, &fp.plan.gains.singular_threshold,
                          &fp.plan.gains.speed, &fp.plan.gains.capture_tolerance, &fp.plan.limits.max_rate,
                          &fp.plan.limits.encoder_min, &fp.plan.limits.max_target_range, &fp.plan.target.p0[0],
                          &fp.plan.target.v[1], &fp.knot_q[in.ConsumeIntegralInRange<int>(0, kK * kN - 1)],
                          &fp.knot_qd[in.ConsumeIntegralInRange<int>(0, kK * kN - 1)], &fp.mass_factor[1]};
    const int which = in.ConsumeIntegralInRange<int>(0, static_cast<int>(std::size(fields)));
    if (which < static_cast<int>(std::size(fields))) {
      *fields[which] = real(value(in, static_cast<double>(*fields[which]), 1.0));
    } else {
      fp.knot_t[in.ConsumeIntegralInRange<int>(1, kK - 1)] = value(in, 2.0, 2.0);
    }
  }
  if (edits > 0 && in.ConsumeBool()) fp.seal();
  sdf_tracker tracker;
  std::memset(&tracker, 0xA5, sizeof tracker);  // garbage before init
  int st = sdf_init(&tracker, &fp.plan);
  if (!validStatus(st)) finding("sdf_init status", st);
  const double max_rate = static_cast<double>(fp.plan.limits.max_rate);
  double t = 0.0;
  for (int call = 0; call < 64 && in.remaining_bytes() > 0; ++call) {
    const int op = in.ConsumeIntegralInRange<int>(0, 9);
    if (op <= 6) {
      sdf_input x{};
      x.t = in.ConsumeBool() ? t : value(in, t + 0.4, 0.6);
      for (int j = 0; j < kJoints; ++j) x.theta[j] = real(value(in, j == 1 ? 2.0 : -2.0, 0.3));
      x.target_rel[0] = real(value(in, 0.0, 0.3));
      x.target_rel[1] = real(value(in, -0.2, 0.3));
      x.valid = in.ConsumeIntegralInRange<std::uint32_t>(0, 3);
      sdf_output out;
      std::memset(&out, 0x5A, sizeof out);
      st = sdf_step(&tracker, &x, &out);
      if (!validStatus(st) || out.status != st) finding("sdf_step status", st);
      if (out.mode < SDF_MODE_TRACK || out.mode > SDF_MODE_SAFE_HOLD) finding("sdf_step mode", st);
      const bool fault = st != SDF_OK && st != SDF_WARN_VISION_DROPOUT;
      const bool zero = fault || out.mode == SDF_MODE_SAFE_HOLD || out.mode == SDF_MODE_CAPTURED;
      if (fault && out.mode != SDF_MODE_SAFE_HOLD) finding("a fault outside the safe hold", st);
      if (tracker.magic == SDF_TRACKER_MAGIC) checkRates(out.rate, kJoints, max_rate, zero, st);
      if (std::isfinite(x.t)) t = x.t;
    } else if (op <= 8) {
      sdf_real r[kJoints];
      const double tr = value(in, t + 0.2, 0.4);
      st = sdf_rate(&tracker, tr, r);
      if (!validStatus(st)) finding("sdf_rate status", st);
      if (tracker.magic == SDF_TRACKER_MAGIC) checkRates(r, kJoints, max_rate, st != SDF_OK, st);
    } else if (in.ConsumeBool()) {
      st = sdf_init(&tracker, &fp.plan);
      if (!validStatus(st)) finding("sdf_init status", st);
      t = 0.0;
    } else {
      // The resume at any time (docs/flight.md §4.1), or a caller of another ABI (§2.1).
      const double t0 = value(in, t, 2.0);
      if (in.ConsumeBool()) {
        st = sdf_init_at(&tracker, &fp.plan, t0);
        if (!validStatus(st)) finding("sdf_init_at status", st);
        if (st == SDF_OK && !(t0 >= 0.0)) finding("sdf_init_at accepted a negative or NaN time", st);
        if (st == SDF_OK) t = t0;
      } else {
        const std::uint32_t tag = in.ConsumeIntegral<std::uint32_t>();
        st = sdf_init_abi(&tracker, &fp.plan, 0.0, tag, sizeof tracker, sizeof(sdf_input), sizeof(sdf_output));
        if ((tag != SDF_ABI_TAG) != (st == SDF_ERR_ABI)) finding("sdf_init_abi and the tag", st);
        if (st == SDF_ERR_ABI && tracker.magic != 0u) finding("an ABI refusal left the tracker initialised", st);
      }
    }
  }
  return 0;
}
