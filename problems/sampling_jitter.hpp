// symdock — per-sample sampling-time jitter of a sampled-data loop: one type shared by
// the problem file (control.sampling_jitter), the resolved-rate controller (DockingTask, docs/physics.md §8)
// and the plan's validation tracker (validatePlan, docs/physics.md §12).
//
// The hold of sample k is dT (1 + x_k), x_k ~ U(-w, w) drawn per SAMPLE, independently, from
// boost::random::mt19937_64 seeded with `seed` (Boost.Random's uniform_real_distribution: the same
// sequence with every standard library, unlike std::uniform_real_distribution). With w <= 0.5 every
// factor lies in [0.5, 1.5], so holds stay positive. The loops that use it keep their nominal dT for
// everything the controller computes (its gain, its step shortening |dP| / dT): the controller does
// not know its own jitter; only the time it holds a command changes. w = 0 gives the factor 1 exactly
// (the engine is not used), so a run without jitter is bit for bit the run before jitter existed.
#pragma once

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_real_distribution.hpp>

#include <cstdint>

namespace symdock {

/// The largest half-width: factors stay in [0.5, 1.5].
inline constexpr double kMaxSamplingJitter = 0.5;

struct JitterOptions {
  double half_width = 0.0;  ///< w in [0, kMaxSamplingJitter]: x_k ~ U(-w, w), relative to dT
  std::uint64_t seed = 1;   ///< boost::random::mt19937_64 seed
  bool active() const { return half_width > 0.0; }
  /// True for a finite w in [0, kMaxSamplingJitter] (NaN is not valid).
  bool valid() const { return half_width >= 0.0 && half_width <= kMaxSamplingJitter; }
};

/// The hold factors 1 + x_k of one run, in sample order. No allocation (the engine's state is
/// inline, ~2.5 KB); construct once per flight, call next() once per hold.
class JitterSequence {
 public:
  explicit JitterSequence(const JitterOptions& options) : w_(options.half_width), engine_(options.seed) {}
  /// The next hold factor 1 + x_k; exactly 1 when w = 0.
  double next() { return w_ > 0.0 ? 1.0 + boost::random::uniform_real_distribution<double>(-w_, w_)(engine_) : 1.0; }

 private:
  double w_;
  boost::random::mt19937_64 engine_;
};

}  // namespace symdock
