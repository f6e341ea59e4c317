// goalChebyshevDistance() and goalSetTimeBound() of planner/bound/lower_bound.hpp: the distance
// trials, depth-first branch and bound over link-angle boxes (docs/physics.md §11.4).
#include "planner/bound/lower_bound.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "planner/bound/box_search.hpp"
#include "planner/bound/goal_projection.hpp"
#include "planner/bound/interval.hpp"
#include "planner/bound/link_box.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock {

namespace {

using namespace lb;  // interval arithmetic, box search, the position evaluator, the projection

enum class Trial { Excluded, Found, Unresolved, Capped };

/// The distance trials: is C(d) ∩ box free of goal postures? Each a depth-first search over
/// link-angle boxes, the position tests on creation, projections onto G when taken. All work
/// arrays are allocated once here.
class DistanceSearch {
 public:
  using Clock = std::chrono::steady_clock;
  DistanceSearch(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi, const GoalSet& goal,
                 const Vec2& p_mid, const Vec2& half)
      : box_(model, q0, GoalTarget(p_mid, half, goal.position_tolerance, goal.axis, goal.axis_tolerance)),
        projector_(model, q0, box_lo, box_hi),
        box_lo_(box_lo),
        box_hi_(box_hi),
        dfs_(model.N, SearchOrder::DepthFirst),
        root_lo_(static_cast<std::size_t>(model.N)),
        root_hi_(static_cast<std::size_t>(model.N)),
        x_(VecX::Zero(model.N)) {}

  GoalProjector& projector() { return projector_; }
  const GoalTarget& target() const { return box_.target(); }
  void setDeadline(Clock::time_point t) { deadline_ = t; }
  void setStop(const std::atomic<bool>* stop) { stop_ = stop; }
  Clock::time_point deadline() const { return deadline_; }
  bool timedOut() const { return timed_out_; }
  std::size_t boxes() const { return boxes_; }  ///< over all trials
  const VecX& found() const { return found_; }  ///< the goal posture of the last Trial::Found

  Trial trial(double d, std::size_t box_limit, Clock::time_point trial_deadline) {
    const int N = box_.dimension();
    const VecX& q0 = box_.start();
    for (int j = 0; j < N; ++j) {  // C(d) ∩ box, outward
      const double pad = 4.0 * kEps * (1.0 + std::abs(q0(j)) + d);
      box_.setJointBounds(j, std::max(box_lo_(j), q0(j) - d) - pad, std::min(box_hi_(j), q0(j) + d) + pad);
    }
    box_.rootBox(root_lo_.data(), root_hi_.data());
    Evaluator ev{*this, d, std::max(2, N / 2)};
    const SearchEnd end = dfs_.run(root_lo_.data(), root_hi_.data(), 0.0, ev, box_limit, std::min(trial_deadline, deadline_), stop_);
    boxes_ += dfs_.boxes();
    if (end == SearchEnd::Budget) {
      if (Clock::now() > deadline_ || (stop_ && stop_->load(std::memory_order_relaxed))) timed_out_ = true;
      return Trial::Capped;
    }
    return end == SearchEnd::Stopped ? ev.result : Trial::Excluded;
  }

 private:
  /// The BoxSearch evaluator of one trial (planner/bound/box_search.hpp).
  struct Evaluator {
    DistanceSearch& s;
    double d;
    int project_every;
    Trial result = Trial::Excluded;
    bool evaluate(double* lo, double* hi, BoxNode& node) {
      if (!s.box_.loadAndTest(lo, hi)) return false;
      s.box_.store(lo, hi);
      node.split = s.box_.widestLink();
      return true;
    }
    bool finished(const BoxNode&, std::size_t) const { return false; }
    BoxVisit visit(const double* lo, const double* hi, const BoxNode& node) {
      const bool tiny = LinkBox::tinyBox(s.box_.dimension(), lo, hi);
      if (tiny || (node.depth > 0 && node.depth % project_every == 0)) {
        // G may touch a tiny box from just outside the cube: then also project without the cube.
        for (const double cube : {d, tiny ? kInf : -1.0}) {
          if (cube < 0.0) break;
          s.projector_.restrictToCube(cube);
          s.box_.centrePosture(lo, hi, s.x_);
          if (s.projector_.project(s.x_, 30, s.box_.target())) {
            s.found_ = s.x_;
            result = Trial::Found;
            return BoxVisit::Stop;
          }
        }
      }
      if (!tiny) return BoxVisit::Expand;
      result = Trial::Unresolved;
      return BoxVisit::Stop;
    }
  };

  LinkBox box_;
  GoalProjector projector_;
  VecX box_lo_, box_hi_;  ///< the capped joint box of G
  BoxSearch dfs_;
  std::vector<double> root_lo_, root_hi_;
  VecX x_, found_;
  std::size_t boxes_ = 0;
  Clock::time_point deadline_ = Clock::time_point::max();
  const std::atomic<bool>* stop_ = nullptr;
  bool timed_out_ = false;
};

}  // namespace

GoalSet dockingGoalSet(const DockingProblem& problem) {
  const int N = halfCount(static_cast<int>(problem.chain.links.size()));
  GoalSet g;
  g.lower = VecX::Constant(N, problem.joints.limit_min);
  g.upper = VecX::Constant(N, problem.joints.limit_max);
  g.position = problem.target.position;
  g.velocity = problem.target.velocity;
  g.t_min = 0.0;
  g.t_max = problem.planning.time_limit;
  g.axis = problem.target.docking_axis;
  g.axis_tolerance = problem.target.axis_tolerance;
  return g;
}

ChebyshevBound goalChebyshevDistance(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                     const ChebyshevBoundOptions& options) {
  const int N = model.N;
  checkSize("goalChebyshevDistance: q_start", q_start.size(), N);
  checkSize("goalChebyshevDistance: lower", goal.lower.size(), N);
  checkSize("goalChebyshevDistance: upper", goal.upper.size(), N);
  if (!q_start.allFinite()) throw std::invalid_argument("goalChebyshevDistance: q_start must be finite");
  if (!allFinite(goal.position) || !allFinite(goal.velocity)) {
    throw std::invalid_argument("goalChebyshevDistance: target position and velocity must be finite");
  }
  if (!(goal.position_tolerance >= 0.0) || !std::isfinite(goal.position_tolerance)) {
    throw std::invalid_argument("goalChebyshevDistance: position_tolerance must be finite and >= 0");
  }
  if (goal.axis && (!std::isfinite(*goal.axis) || !(goal.axis_tolerance >= 0.0))) {
    throw std::invalid_argument("goalChebyshevDistance: docking axis must be finite, axis_tolerance >= 0");
  }
  const bool moving = goal.velocity.x() != 0.0 || goal.velocity.y() != 0.0;
  if (moving && (!std::isfinite(goal.t_min) || !std::isfinite(goal.t_max) || !(goal.t_min <= goal.t_max))) {
    throw std::invalid_argument("goalChebyshevDistance: moving target needs finite t_min <= t_max");
  }
  if (!(options.relative_gap > 0.0 && options.relative_gap < 1.0) || !(options.absolute_gap >= 0.0) ||
      options.max_boxes == 0 || !(options.max_seconds > 0.0)) {
    throw std::invalid_argument(
        "goalChebyshevDistance: need 0 < relative_gap < 1, absolute_gap >= 0, max_boxes > 0, max_seconds > 0");
  }
  for (int k = 0; k < N; ++k) {
    if (std::isnan(goal.lower(k)) || std::isnan(goal.upper(k))) {
      throw std::invalid_argument("goalChebyshevDistance: NaN joint limit");
    }
  }

  ChebyshevBound out;
  auto emptySet = [&](const std::string& why) {
    out.lower = kInf;
    out.upper = kInf;
    out.certified = true;
    out.empty = true;
    out.message = "goal set empty: " + why;
    return out;
  };
  // Box with the infinite sides capped by the posture periods (lower_bound.hpp).
  VecX lo, hi;
  const int bad = cappedJointBox(model, q_start, goal, lo, hi);
  if (bad >= 0) return emptySet("joint " + std::to_string(bad + 1) + " has an empty range");
  if (goal.axis && goal.axis_tolerance < 0.0) return emptySet("negative axis tolerance");
  Vec2 p_mid = goal.position, half = Vec2::Zero();
  if (moving) {
    p_mid = goal.position + 0.5 * (goal.t_min + goal.t_max) * goal.velocity;
    half = 0.5 * (goal.t_max - goal.t_min) * goal.velocity;
  }

  DistanceSearch search(model, q_start, lo, hi, goal, p_mid, half);
  if (options.max_seconds < 1e7) {  // beyond: no limit (and no overflow of the clock's ticks)
    search.setDeadline(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                              std::chrono::duration<double>(options.max_seconds)));
  }
  search.setStop(options.stop);
  GoalProjector& projector = search.projector();
  const GoalTarget& target = search.target();
  auto finish = [&] {
    out.boxes = search.boxes();
    out.projections = projector.projections();
    return out;
  };

  // Upper bound: a goal posture near q_start, then the local inf-norm descent.
  VecX g = q_start;
  double f = kInf;
  projector.restrictToCube(kInf);
  if (projector.project(g, 60, target)) {
    f = projector.distance(g);
  } else {
    IkOptions ik;
    ik.lower = lo;
    ik.upper = hi;
    ik.seed = q_start.cwiseMax(lo).cwiseMin(hi);
    if (goal.axis && goal.axis_tolerance < kPi) ik.end_angle = *goal.axis;
    const IkResult res = inverseKinematics(model, p_mid, ik);
    if (res.success && projector.isGoal(res.q, target)) {
      g = res.q;
      f = projector.distance(g);
    }
  }
  if (std::isfinite(f)) projector.descend(g, f, options.relative_gap, target);
  if (std::isfinite(f)) {
    out.upper = f;
    out.witness = g;
  }
  if (f == 0.0) {
    out.lower = 0.0;
    out.certified = true;
    out.message = "q_start is a goal posture";
    return finish();
  }

  double d_box = 0.0;
  for (int k = 0; k < N; ++k) d_box = std::max({d_box, hi(k) - q_start(k), q_start(k) - lo(k)});
  const double gap = options.relative_gap;
  const double qmag = q_start.cwiseAbs().maxCoeff();
  // The root cube of a trial is built from rounded q0 -+ d: certify a hair less than d.
  auto proven = [&](double d) { return d > 0.0 ? std::max(0.0, d - 8.0 * kEps * (qmag + d)) : 0.0; };
  double d_lo = 0.0, d_unresolved = kInf, d_capped = kInf;  // d_lo: the largest trial value excluded
  bool first = true, budget_out = false;
  while (true) {
    const double ub = std::min({out.upper, d_unresolved, d_capped});
    double d;
    if (!std::isfinite(ub)) {
      d = d_box;
    } else {
      if (d_lo >= (1.0 - gap) * ub || ub - d_lo <= options.absolute_gap) break;
      // Trials aim at a quarter of the gap (cheap with link-angle boxes): the bound is then usually
      // well inside the target, so a better witness found on the way does not loosen it.
      d = (first || ub - d_lo <= 4.0 * gap * ub) ? (1.0 - 0.25 * gap) * ub : 0.5 * (d_lo + ub);
      d = std::max(d, d_lo + 0.5 * options.absolute_gap);
    }
    // Budget: every trial may use half of what is left (a capped trial still leaves room for
    // easier trials below it, so that a capped run returns a useful proven bound).
    const std::size_t left = options.max_boxes > search.boxes() ? options.max_boxes - search.boxes() : 0;
    if (left < 64 || search.timedOut()) {
      budget_out = true;
      break;
    }
    const std::size_t limit = std::max<std::size_t>(left / 2, std::min<std::size_t>(left, 64));
    first = false;
    ++out.trials;
    auto trial_deadline = std::chrono::steady_clock::time_point::max();
    if (search.deadline() != std::chrono::steady_clock::time_point::max()) {
      const auto now = std::chrono::steady_clock::now();
      trial_deadline = now + (search.deadline() - now) / 2;
    }
    const Trial t = search.trial(d, limit, trial_deadline);
    if (t == Trial::Excluded) {
      d_lo = std::max(d_lo, d);
      if (d >= d_box) {
        out.lower = kInf;
        out.upper = kInf;
        out.witness = VecX();
        out.certified = true;
        out.empty = true;
        out.message = "goal set empty: the whole joint box is excluded";
        return finish();
      }
    } else if (t == Trial::Found) {
      VecX h = search.found();
      double fh = projector.distance(h);
      projector.descend(h, fh, options.relative_gap, target);
      if (fh < out.upper) {
        out.upper = fh;
        out.witness = h;
      } else {  // no progress (a posture just outside C(d)): treat d as unresolved
        d_unresolved = std::min(d_unresolved, d);
      }
    } else if (t == Trial::Unresolved) {
      d_unresolved = std::min(d_unresolved, d);
    } else {
      d_capped = std::min(d_capped, d);
    }
  }
  out.lower = proven(d_lo);
  out.certified = std::isfinite(out.upper) &&
                  (d_lo >= (1.0 - gap) * out.upper || out.upper - d_lo <= options.absolute_gap);
  const std::string gap_text = std::isfinite(out.upper) ? std::to_string(100.0 * (1.0 - d_lo / out.upper)) + " %" : "unknown";
  if (out.certified) {
    out.message = "certified: relative gap " + gap_text;
  } else if (budget_out || d_capped < std::min(out.upper, d_unresolved)) {
    out.message = std::string("not certified: ") + (search.timedOut() ? "time limit" : "box budget") +
                  " exhausted (smallest d not settled " + std::to_string(std::min(d_capped, d_unresolved)) +
                  " rad); the lower bound is proven, relative gap " + gap_text;
  } else {
    out.message = "not certified: a box near d = " + std::to_string(d_unresolved) +
                  " rad could be neither excluded nor projected onto the goal set; gap " + gap_text;
  }
  return finish();
}

GoalSetTimeBound goalSetTimeBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                                  double max_accel, double terminal_rate, const ChebyshevBoundOptions& options) {
  minimumJointTime(0.0, max_rate, max_accel, terminal_rate);  // validates the limits
  GoalSetTimeBound out;
  const bool moving = goal.velocity.x() != 0.0 || goal.velocity.y() != 0.0;
  GoalSet g = goal;
  for (int it = 0; it < 12; ++it) {
    out.distance = goalChebyshevDistance(model, q_start, g, options);
    ++out.iterations;
    out.certified = out.distance.certified;
    const double T = std::isfinite(out.distance.lower)
                         ? minimumJointTime(out.distance.lower, max_rate, max_accel, terminal_rate)
                         : kInf;
    if (!moving) {
      out.time = T;
      out.message = out.distance.message;
      return out;
    }
    if (T > g.t_max) {
      out.time = kInf;
      out.message = std::isfinite(T) ? "T_lo exceeds t_max: no arrival within the window" : out.distance.message;
      return out;
    }
    out.time = std::max(out.time, T);
    out.message = out.distance.message + "; arrival window [" + std::to_string(g.t_min) + ", " +
                  std::to_string(g.t_max) + "] s";
    if (!(T > g.t_min * (1.0 + 1e-3) + 1e-9)) break;
    g.t_min = T;
  }
  return out;
}

}  // namespace symdock
