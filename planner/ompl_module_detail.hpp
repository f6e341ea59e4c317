// symdock — the interface between the core and the OMPL module libsymdock_ompl.so
// (docs/architecture.md "The run-time modules"). The module (planner/ompl/) is the only code that
// links OMPL (and its ODE, ccd and Boost libraries): the joint space, the seeded samplers and
// planners, the termination conditions, the solve and the simplifier of one planJointPath() call.
// The core keeps everything else of the sampling stage (planner/sampling.cpp): the checks, the goal
// configurations, the moving target, the straight-motion fallback and the waypoints.
//
// C++ across the boundary (the core and the module are built by the same compiler and standard
// library): the core finds one C-linkage function, symdock_ompl_module_api(), which returns the
// module's OmplModule. The module calls back into the core only through OmplCallbacks (validity,
// clearance, motion checks, the deadline): it needs no symbol of the core, whose state (the
// StructureChecker, its caches and deadline) stays in the core. Plain data, std::string and
// std::vector only; no Eigen type crosses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace symdock::ompl_module {

/// The interface's version: the core refuses a module with another one.
inline constexpr int kAbi = 1;
inline constexpr const char* kFile = "libsymdock_ompl.so";
inline constexpr const char* kSymbol = "symdock_ompl_module_api";

/// What the module's planner asks of the core. Called on the planning thread only, during plan().
class OmplCallbacks {
 public:
  /// q: `dimension` joint angles [rad].
  virtual bool isValid(const double* q) const = 0;
  /// The certified clearance radius of q (StructureChecker::certifiedRadius).
  virtual double clearance(const double* q) const = 0;
  /// The certified straight motion a -> b. On false, *last_valid (when not null) is the fraction of
  /// the motion known to be valid (StructureChecker::checkMotion).
  virtual bool checkMotion(const double* a, const double* b, double* last_valid) const = 0;
  /// The call's deadline has expired (budget or stop request): the planner and the simplifier end.
  virtual bool stopRequested() const = 0;

 protected:
  ~OmplCallbacks() = default;
};

/// One planning call: the joint box, the start, the goal states and the planner's settings
/// (SamplingOptions, planner/sampling.hpp, already checked by the core).
struct OmplRequest {
  int dimension = 0;
  std::vector<double> lower, upper;  ///< the joint box, `dimension` each
  std::vector<double> start;         ///< `dimension`
  std::vector<double> goals;         ///< the goal configurations, `dimension` each, in order
  std::string planner;               ///< one of plannerNames()
  std::uint64_t seed = 1;
  double time_limit = 5.0;           ///< [s]
  unsigned max_iterations = 0;       ///< 0: none
  /// The optimal planners' cost threshold [rad]; only set for them (isOptimalPlanner).
  bool cost_threshold_set = false;
  double cost_threshold = 0.0;
  double range = 0.0;                ///< the RRT family's step; 0: OMPL's default
  bool simplify = true;
  bool quiet = true;
  bool watch_deadline = false;       ///< OmplCallbacks::stopRequested ends the solve and the simplifier
  unsigned prm_round_calls = 32;     ///< kPrmRoundCalls (planner/sampling.hpp)
};

struct OmplAnswer {
  bool exact = false;        ///< the planner found a path (OMPL's EXACT_SOLUTION)
  std::string status;        ///< OMPL's PlannerStatus::asString()
  std::string planner;       ///< the planner's name as OMPL reports it
  double planning_time = 0.0;  ///< of the planner's solve() [s]
  /// When exact: the path's states (simplified when asked and the simplified path is valid and
  /// ends in the goal), `dimension` values each, from the start to a goal state.
  std::vector<double> path;
};

class OmplModule {
 public:
  virtual int abi() const = 0;  ///< kAbi of the module's build
  /// Plans (thread-safe: any number of calls at once; every random source is seeded from
  /// request.seed). Throws std::invalid_argument for an unknown planner.
  virtual OmplAnswer plan(const OmplRequest& request, const OmplCallbacks& callbacks) const = 0;
  /// setGlobalSeed() of planner/sampling.hpp (ompl::RNG::setSeed on the first call).
  virtual bool setGlobalSeed(std::uint32_t seed) const = 0;
  /// Opens (true) or closes (false) one counted quiet scope of OMPL's console
  /// (planner/ompl/seeded_planners.hpp QuietOmpl); plan() opens its own when request.quiet.
  virtual void quietScope(bool open) const = 0;

 protected:
  ~OmplModule() = default;
};

/// The module, loaded on the first call (module_loader_detail.hpp; thread-safe, a failure kept).
/// Throws module_detail::ModuleError (exit 20) when it cannot be loaded.
const OmplModule& omplModule();

}  // namespace symdock::ompl_module

extern "C" {
/// The module's one exported function (static storage, never null).
__attribute__((visibility("default"))) const symdock::ompl_module::OmplModule* symdock_ompl_module_api();
}
