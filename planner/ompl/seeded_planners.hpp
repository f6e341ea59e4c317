// symdock — the OMPL adapters of the sampling stage (planner/sampling.hpp): every random source
// seeded locally, the serial PRM, the validity and motion checkers over the core's callbacks, and
// the process-wide quiet scope of OMPL's console. Compiled into the OMPL module libsymdock_ompl.so
// only (planner/ompl_module_detail.hpp), which needs no symbol of the core; not installed.
//
// Seeding. OMPL draws the seed of every ompl::RNG instance from one process-wide seed generator, so
// planning twice in one process with the same global seed does NOT repeat itself. Every random
// source of one planJointPath() call is therefore seeded locally from SamplingOptions::seed
// (SeedSequence: splitmix64 of seed and a per-call counter, ompl::RNG::setLocalSeed): the state
// samplers (a state sampler allocator on the state space, also used by the valid-state and informed
// samplers), the planner's own RNG (goal bias / PRM expansion) and the path simplifier's. BITstar
// samples through an informed sampler that the objective allocates: the objective here returns a
// rejection sampler over the seeded state sampler (no informed measure), so BIT* is seeded as well.
//
// Serial PRM. OMPL's own PRM::solve() grows the roadmap while a second thread looks for a solution
// every millisecond, so the roadmap at termination (and the path) depend on thread timing. "PRM" and
// "PRMstar" therefore run SerialPRM, a subclass of og::PRM (PRM(si, true) for the star strategy,
// named "PRMstar" as OMPL's) whose solve() is single-threaded: it alternates rounds of roadmap
// construction whose length is a count of termination-condition calls, not time (growRoadmap for
// 2 kPrmRoundCalls calls, then expandRoadmap for kPrmRoundCalls: PRM's 2:1 grow/expand ratio), with
// the check PRM's solution thread makes (goal states not yet in the roadmap, then
// maybeConstructSolution: a start-goal path of the same component by A*). It stops at the first
// check whose path meets the cost threshold (as OMPL's PRM does), else keeps the best path and
// continues until the outer termination condition, which is evaluated at every call inside a round
// as well (so SamplingOptions::max_iterations counts roughly roadmap iterations, as for the other
// planners, and a time limit interrupts a round). No approximate solutions.
#pragma once

#include "planner/ompl_module_detail.hpp"

#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/prm/PRM.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

namespace symdock::ompl_adapters {

namespace ob = ompl::base;
namespace og = ompl::geometric;

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seeds for the random sources of one planning call, in their (deterministic) order of creation.
struct SeedSequence {
  explicit SeedSequence(std::uint64_t s) : base(s) {}
  std::uint32_t next() {
    const auto v = static_cast<std::uint32_t>(splitmix64(base ^ splitmix64(++counter)) & 0xFFFFFFFFULL);
    return v == 0 ? 1u : v;
  }
  std::uint64_t base;
  std::uint64_t counter = 0;
};

/// The joint angles of a joint-space state.
inline const double* stateValues(const ob::State* s) { return s->as<ob::RealVectorStateSpace::StateType>()->values; }

/// Writes the N angles q into an allocated joint-space state.
inline void setStateValues(ob::State* s, const double* q, int N) {
  double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int i = 0; i < N; ++i) v[i] = q[i];
}

/// The joint box. No default projection: none of the offered planners uses one, and OMPL's default
/// (RealVectorRandomLinearProjectionEvaluator) keeps an Eigen matrix that crosses the library
/// boundary: with -fsanitize=address Eigen's inline allocator (instantiated in this module) adds
/// its own alignment offset (EIGEN_MALLOC_ALREADY_ALIGNED = 0 under ASan) while libompl, built
/// without ASan, frees with std::free -> "free on address which was not malloc()-ed".
class JointSpace : public ob::RealVectorStateSpace {
 public:
  using ob::RealVectorStateSpace::RealVectorStateSpace;
  void registerProjections() override {}
};

/// Uniform sampler of the joint box with a locally seeded RNG.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// Informed sampler by rejection over the (seeded) state sampler: no informed measure. Used for BIT*.
class SeededRejectionSampler : public ob::InformedSampler {
 public:
  SeededRejectionSampler(const ob::ProblemDefinitionPtr& pdef, unsigned int max_calls)
      : ob::InformedSampler(pdef, max_calls), base_(space_->allocStateSampler()) {}
  bool sampleUniform(ob::State* s, const ob::Cost& max_cost) override {
    for (unsigned i = 0; i < numIters_; ++i) {
      base_->sampleUniform(s);
      if (opt_->isCostBetterThan(heuristicSolnCost(s), max_cost)) return true;
    }
    return false;
  }
  bool sampleUniform(ob::State* s, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    for (unsigned i = 0; i < numIters_; ++i) {
      base_->sampleUniform(s);
      const ob::Cost c = heuristicSolnCost(s);
      if (opt_->isCostBetterThan(c, max_cost) && !opt_->isCostBetterThan(c, min_cost)) return true;
    }
    return false;
  }
  bool hasInformedMeasure() const override { return false; }
  double getInformedMeasure(const ob::Cost&) const override { return space_->getMeasure(); }

 private:
  ob::StateSamplerPtr base_;
};

class SeededPathLength : public ob::PathLengthOptimizationObjective {
 public:
  using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pdef,
                                                   unsigned int max_calls) const override {
    return std::make_shared<SeededRejectionSampler>(pdef, max_calls);
  }
};

/// A planner whose own RNG (goal bias, PRM expansion) is seeded locally.
template <class P>
class Seeded : public P {
 public:
  using P::P;
  void seedLocal(std::uint32_t s) { this->rng_.setLocalSeed(s); }
};

/// PRM / PRM* with a single-threaded, count-based solve() (file comment). The
/// start/goal handling and the solution check mirror OMPL 1.5's PRM::solve() and checkForSolution();
/// the roadmap primitives (growRoadmap, expandRoadmap, addMilestone, maybeConstructSolution) are PRM's.
class SerialPRM : public og::PRM {
 public:
  /// round_calls: kPrmRoundCalls (planner/sampling.hpp).
  SerialPRM(const ob::SpaceInformationPtr& si, bool star, std::uint32_t seed, unsigned round_calls)
      : og::PRM(si, star), round_calls_(round_calls) {
    if (star) {  // as og::PRMstar's constructor
      setName("PRMstar");
      params_.remove("max_nearest_neighbors");
    }
    rng_.setLocalSeed(seed);
  }

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override;

 private:
  static constexpr std::size_t kBounceSteps = 5;  ///< magic::MAX_RANDOM_BOUNCE_STEPS of PRM.cpp
  unsigned round_calls_;
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, const ob::GoalPtr& goal, const ob::OptimizationObjectivePtr& obj,
                   std::uint32_t seed)
      : og::PathSimplifier(si, goal, obj) {
    rng_.setLocalSeed(seed);
  }
};

/// Validity and clearance: the core's StructureChecker through the callbacks.
class OmplValidity : public ob::StateValidityChecker {
 public:
  OmplValidity(const ob::SpaceInformationPtr& si, const ompl_module::OmplCallbacks& c) : ob::StateValidityChecker(si), c_(c) {}
  bool isValid(const ob::State* s) const override { return c_.isValid(stateValues(s)); }
  double clearance(const ob::State* s) const override { return c_.clearance(stateValues(s)); }

 private:
  const ompl_module::OmplCallbacks& c_;
};

/// Certified motions: the core's StructureChecker::checkMotion through the callbacks.
class OmplMotion : public ob::MotionValidator {
 public:
  OmplMotion(const ob::SpaceInformationPtr& si, const ompl_module::OmplCallbacks& c) : ob::MotionValidator(si), c_(c) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = c_.checkMotion(stateValues(s1), stateValues(s2), nullptr);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    double f = 1.0;
    const bool ok = c_.checkMotion(stateValues(s1), stateValues(s2), &f);
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
      last.second = f;
      if (last.first) si_->getStateSpace()->interpolate(s1, s2, f, last.first);
    }
    return ok;
  }

 private:
  const ompl_module::OmplCallbacks& c_;
};

/// Silences OMPL's console while at least one quiet scope is open in the process. OMPL has one
/// output handler per process, so scopes on several threads overlap: a count under a mutex, the
/// first scope to open saves the handler and installs none, the last to close restores the saved
/// one (saving and restoring per scope would restore a handler too early, or leave OMPL silenced).
/// on = false: no effect.
class QuietOmpl {
 public:
  explicit QuietOmpl(bool on) : on_(on) {
    if (on_) open();
  }
  ~QuietOmpl() {
    if (on_) close();
  }
  QuietOmpl(const QuietOmpl&) = delete;
  QuietOmpl& operator=(const QuietOmpl&) = delete;
  /// One scope opened, one closed, without an object (OmplModule::quietScope).
  static void open();
  static void close();

 private:
  bool on_;
};

/// The planner `name` (plannerNames(), planner/sampling.hpp) on si, every random source of it
/// seeded from `seeds`; `range` > 0: the RRT family's step. std::invalid_argument for another name.
ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si, double range,
                           unsigned prm_round_calls, SeedSequence& seeds);

}  // namespace symdock::ompl_adapters
