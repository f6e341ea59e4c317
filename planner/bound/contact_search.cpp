// goalSetTimeBoundWithContact(), relaxedArrivalTime() and contactBoxBound() of
// planner/bound/lower_bound.hpp: the contact search, best-first branch and bound over link-angle
// boxes with the velocity tests of planner/bound/contact_box.hpp (docs/physics.md §11.5).
#include "planner/bound/lower_bound.hpp"

#include "planner/bound/box_search.hpp"
#include "planner/bound/contact_box.hpp"
#include "planner/bound/goal_projection.hpp"
#include "planner/bound/interval.hpp"
#include "planner/bound/link_box.hpp"
#include "planner/bound/reachable_set.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock {

namespace {

using namespace lb;  // interval arithmetic, reachable sets, box search, the evaluators, the projection

struct ContactOutcome {
  double lower = 0.0;  ///< proven: no arrival before it (relaxation)
  double upper = kInf; ///< best witness time of the relaxation (+inf: none)
  VecX witness, witness_rates;
  std::size_t boxes = 0;
  int witnesses = 0;
  bool certified = false, capped = false, memory = false, stuck = false, stalled = false;
};

/// The contact search: the velocity evaluator (which owns the link-angle box), the projection onto
/// G for witnesses, the witness descent and the best-first search. All work arrays are allocated
/// once here.
class ContactSearch {
 public:
  using Clock = std::chrono::steady_clock;
  ContactSearch(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi, const GoalSet& goal,
                const Vec2& p_mid, const Vec2& half, const ContactSetup& setup, double relative_gap)
      : contact_(model, q0, goal, p_mid, half, setup, relative_gap),
        projector_(model, q0, box_lo, box_hi),
        root_lo_(static_cast<std::size_t>(model.N)),
        root_hi_(static_cast<std::size_t>(model.N)),
        x_(VecX::Zero(model.N)) {}

  ContactBox& contact() { return contact_; }
  void setDeadline(Clock::time_point t) { deadline_ = t; }
  void setStop(const std::atomic<bool>* stop) { stop_ = stop; }
  bool timedOut() const { return timed_out_; }

  /// Local descent of the witness time over G: random steps projected back onto G.
  void descendTime(VecX& g, double& T, double t_cap, int iterations) {
    double sigma = 0.05;
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    auto uni = [&] {  // splitmix64
      state += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = state;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      return static_cast<double>(z >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    };
    const int N = contact_.box().dimension();
    VecX cand(N);
    for (int it = 0; it < iterations && sigma > 1e-5; ++it) {
      for (int k = 0; k < N; ++k) cand(k) = g(k) + sigma * uni();
      projector_.restrictToCube(kInf);
      if (projector_.project(cand, 40, contact_.box().target())) {
        const double Tc = contact_.witnessTime(cand, t_cap, T);
        if (Tc < T) {
          T = Tc;
          g = cand;
          sigma = std::min(0.3, sigma * 1.6);
          continue;
        }
      }
      sigma *= 0.7;
    }
  }

  /// Best-first branch and bound over link-angle boxes (stage 3 of goalSetTimeBoundWithContact):
  /// witness / T_w the best witness so far (T_w = +inf: none).
  ContactOutcome run(const VecX& witness, double T_w, std::size_t max_boxes, std::size_t stall_boxes, double gap) {
    ContactOutcome out;
    LinkBox& box = contact_.box();
    const ContactSetup& cs = contact_.setup();
    const int N = box.dimension();
    contact_.setThreshold(std::isfinite(T_w) ? T_w : cs.t_cap);
    const double thr = contact_.threshold();
    if (std::isfinite(T_w)) {
      out.upper = T_w;
      out.witness = witness;
    }
    contact_.setReach(doubleIntegratorMaxDisplacement(std::min(cs.V, cs.A * thr), thr, cs.V, cs.A));
    box.rootBox(root_lo_.data(), root_hi_.data());
    BoxSearch search(N, SearchOrder::BestFirst);
    // The support test (Frank-Wolfe directions) rarely excludes a box of the contact search (the
    // boxes follow the goal manifold): left out here. One contract-and-test pass per box: the
    // boxes are halved anyway, and repeated passes cost more than the few boxes they save.
    const int fw_saved = box.supportDirections(), passes_saved = box.positionPasses();
    box.setPositionTests(0, 1);
    Evaluator ev{*this, out, std::max(2, N / 2), kRefineAfter * max_boxes / 10, stall_boxes};
    const SearchEnd end = search.run(root_lo_.data(), root_hi_.data(), cs.t_floor, ev, max_boxes, deadline_, stop_);
    box.setPositionTests(fw_saved, passes_saved);
    out.lower = std::min({contact_.threshold(), ev.stuck, search.openKey()});
    out.capped = end == SearchEnd::Budget && !search.memoryCapped();
    out.memory = search.memoryCapped();
    if (out.capped && ended()) timed_out_ = true;
    out.boxes = search.boxes();
    out.certified = std::isfinite(out.upper) && out.lower >= (1.0 - gap) * out.upper;
    if (out.witness.size() == N) out.witness_rates = contact_.pointRates(out.witness, out.upper);
    return out;
  }

  /// Outcome of one fixed-time trial (trial()).
  enum class TrialEnd { Proven, Witness, Stuck, Budget };

  /// One fixed-time trial (docs/physics.md §11.5, fixed-time trials): a depth-first branch and bound
  /// over the link-angle boxes of the postures within reach of q0 by t, each box excluded by the
  /// position tests or by the velocity test at t. Proven: no arrival by t (every box excluded).
  /// Witness: a box centre projected onto G arrives by t (its time in *witness_time, posture in
  /// witness). Stuck: a box too small to split was not excluded. Budget: max_boxes ran out.
  TrialEnd trial(double t, std::size_t max_boxes, std::size_t& boxes, VecX& witness, double& witness_time) {
    LinkBox& box = contact_.box();
    const ContactSetup& cs = contact_.setup();
    const int N = box.dimension();
    const double thr_saved = contact_.threshold();
    contact_.setThreshold(t);
    contact_.setReach(doubleIntegratorMaxDisplacement(std::min(cs.V, cs.A * t), t, cs.V, cs.A));
    contact_.setWindow(t);
    box.rootBox(root_lo_.data(), root_hi_.data());
    BoxSearch search(N, SearchOrder::DepthFirst);
    const int fw_saved = box.supportDirections(), passes_saved = box.positionPasses();
    box.setPositionTests(0, 1);
    TrialEvaluator ev{*this, t, std::max(2, N / 2), false, false, VecX(), kInf};
    const SearchEnd end = search.run(root_lo_.data(), root_hi_.data(), 0.0, ev, max_boxes, deadline_, stop_);
    box.setPositionTests(fw_saved, passes_saved);
    contact_.setThreshold(thr_saved);
    boxes = search.boxes();
    if (ev.found) {
      witness = ev.witness;
      witness_time = ev.witness_time;
      return TrialEnd::Witness;
    }
    if (ev.stuck) return TrialEnd::Stuck;
    if (end == SearchEnd::Exhausted) return TrialEnd::Proven;
    if (end == SearchEnd::Budget && ended()) timed_out_ = true;
    return TrialEnd::Budget;
  }

 private:
  /// The depth-first evaluator of trial(): a box is kept only when neither the position tests nor
  /// the velocity test at t exclude it; box centres are projected onto G every project_every levels.
  struct TrialEvaluator {
    ContactSearch& s;
    double t;
    int project_every;
    bool found = false, stuck = false;
    VecX witness;
    double witness_time = kInf;
    bool evaluate(double* lo, double* hi, BoxNode& node) {
      ContactBox& c = s.contact_;
      c.box().load(lo, hi);
      if (!c.box().test() || c.velocityExcludes(t)) return false;
      c.box().store(lo, hi);
      node.split = c.box().widestLink();
      node.lower_first = true;
      return true;
    }
    bool finished(const BoxNode&, std::size_t) { return false; }
    BoxVisit visit(double* lo, double* hi, BoxNode& node) {
      if (node.depth % project_every == 0) {
        s.contact_.box().centrePosture(lo, hi, s.x_);
        s.projector_.restrictToCube(kInf);
        if (s.projector_.project(s.x_, 30, s.contact_.box().target())) {
          const double Tw = s.contact_.witnessTime(s.x_, s.contact_.setup().t_cap, t * (1.0 + 1e-12));
          if (Tw <= t * (1.0 + 1e-12)) {
            found = true;
            witness = s.x_;
            witness_time = Tw;
            return BoxVisit::Stop;
          }
        }
      }
      if (LinkBox::tinyBox(s.contact_.box().dimension(), lo, hi) || node.split < 0) {
        stuck = true;
        return BoxVisit::Stop;
      }
      return BoxVisit::Expand;
    }
  };

 private:
  /// Past this many tenths of the box budget the contact search may end by the budget, and its
  /// result is then the smallest open bound: from there on the coarse bounds are refined when their
  /// box is taken, so that the expansion follows refined bounds (earlier, refining would be wasted
  /// on boxes that are expanded anyway when the search certifies; refining every box costs more
  /// time than it gains bound on large chains).
  static constexpr std::size_t kRefineAfter = 3;

  /// The best-first evaluator of the contact search (planner/bound/box_search.hpp):
  /// ContactBox::evaluate() on creation; when taken, the box centre is projected onto G for
  /// witnesses (every max(2, N/2) levels) and tiny boxes stop.
  struct Evaluator {
    ContactSearch& s;
    ContactOutcome& out;
    int project_every;
    std::size_t refine_after;  ///< boxes after which coarse bounds are refined when taken (visit)
    /// The search stops when its bound has not left the floor after this many boxes
    /// (ChebyshevBoundOptions::contact_stall_boxes): on long chains the best-first search gains
    /// nothing within any affordable budget, and the trials take over.
    std::size_t stall_boxes;
    double stuck = kInf;  ///< the smallest bound of a box that could not be split
    std::size_t seen = 0; ///< boxes evaluated so far (from finished())
    bool progressed = false;  ///< every open bound has been above the floor (from finished())
    /// ContactBox::evaluate() of [lo, hi] (contracted in place), node.key the parent's bound on entry.
    bool bound(double* lo, double* hi, BoxNode& node, ContactBox::BoundWork work) {
      s.contact_.box().load(lo, hi);
      if (!s.contact_.evaluate(node.key, node.key, node.split, work, &node.coarse)) return false;
      s.contact_.box().store(lo, hi);
      return true;
    }
    bool evaluate(double* lo, double* hi, BoxNode& node) {
      // Probes raise the bounds above the floor, which is all the stall test below watches; once
      // every open bound is above it (the smallest never decreases: children start from their
      // parent's), the bounds below the aim need no work until the budget may end the search.
      return bound(lo, hi, node, progressed ? ContactBox::BoundWork::None : ContactBox::BoundWork::Probe);
    }
    /// The bisected bound of a box evaluated coarsely (BoxSearch, when the budget ends the search;
    /// visit past refine_after). Clears node.coarse.
    bool refine(double* lo, double* hi, BoxNode& node) { return bound(lo, hi, node, ContactBox::BoundWork::Bisect); }
    bool finished(const BoxNode& top, std::size_t boxes) {
      seen = boxes;
      const double t_floor = s.contact_.setup().t_floor;
      progressed = progressed || top.key > t_floor;
      if (top.key >= stuck || top.key >= s.contact_.threshold() || top.key >= s.contact_.aimTime()) return true;
      out.stalled = boxes > stall_boxes && !(top.key > t_floor);  // no progress at all: give up early
      return out.stalled;
    }
    BoxVisit visit(double* lo, double* hi, BoxNode& node) {
      // Past refine_after the search may end by the budget (kRefineAfter).
      if (node.coarse && seen > refine_after) {
        if (!refine(lo, hi, node)) return BoxVisit::Drop;
        return BoxVisit::Requeue;
      }
      if (node.depth % project_every == 0 || node.depth < 2) {
        s.contact_.box().centrePosture(lo, hi, s.x_);
        s.projector_.restrictToCube(kInf);
        if (s.projector_.project(s.x_, 30, s.contact_.box().target())) {
          const double Tw = s.contact_.witnessTime(s.x_, s.contact_.setup().t_cap, s.contact_.threshold());
          if (Tw < s.contact_.threshold()) {
            s.contact_.setThreshold(Tw);
            out.upper = Tw;
            out.witness = s.x_;
            ++out.witnesses;
          }
        }
      }
      if (node.key >= s.contact_.threshold()) return BoxVisit::Drop;
      if (!LinkBox::tinyBox(s.contact_.box().dimension(), lo, hi) && node.split >= 0) return BoxVisit::Expand;
      stuck = std::min(stuck, node.key);
      out.stuck = true;
      return BoxVisit::Drop;
    }
  };

  ContactBox contact_;
  GoalProjector projector_;
  std::vector<double> root_lo_, root_hi_;
  VecX x_;
  /// The wall-clock limit has passed or the stop flag is set.
  bool ended() const { return Clock::now() > deadline_ || (stop_ && stop_->load(std::memory_order_relaxed)); }

  Clock::time_point deadline_ = Clock::time_point::max();
  const std::atomic<bool>* stop_ = nullptr;
  bool timed_out_ = false;
};

void checkCapture(const CaptureSet& capture) {
  if (!allFinite(capture.center) || !allFinite(capture.g1) || !allFinite(capture.g2) || !std::isfinite(capture.radius) ||
      !(capture.radius >= 0.0)) {
    throw std::invalid_argument("goalSetTimeBoundWithContact: capture set must be finite, radius >= 0");
  }
}

/// The contact search: arrival window [max(t_min, t_floor), t_max] for a moving target (null when
/// it is empty), drop threshold t_cap without a witness.
std::unique_ptr<ContactSearch> makeContactSearch(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                                 double max_rate, double max_accel, const CaptureSet& capture,
                                                 double t_floor, const ChebyshevBoundOptions& options) {
  VecX lo, hi;
  if (cappedJointBox(model, q_start, goal, lo, hi) >= 0) return nullptr;
  const bool moving = goal.velocity.x() != 0.0 || goal.velocity.y() != 0.0;
  ContactSetup cs;
  cs.V = max_rate;
  cs.A = max_accel;
  cs.vT = goal.velocity;
  cs.cap = capture;
  cs.t_floor = t_floor;
  cs.moving = moving;
  Vec2 p_mid = goal.position, half = Vec2::Zero();
  if (moving) {
    cs.t_win_lo = std::max(goal.t_min, t_floor);
    cs.t_win_hi = goal.t_max;
    if (!(cs.t_win_lo <= cs.t_win_hi)) return nullptr;
    p_mid = goal.position + 0.5 * (cs.t_win_lo + cs.t_win_hi) * goal.velocity;
    half = 0.5 * (cs.t_win_hi - cs.t_win_lo) * goal.velocity;
    cs.t_cap = goal.t_max;
  } else {
    cs.t_cap = std::max(1e3, 100.0 * t_floor);
  }
  return std::make_unique<ContactSearch>(model, q_start, lo, hi, goal, p_mid, half, cs, options.relative_gap);
}

}  // namespace

CaptureSet captureDisc(double v_rel_max) {
  CaptureSet c;
  c.radius = v_rel_max;
  return c;
}

CaptureSet dockingCaptureSet(const DockingProblem& problem) {
  const TargetSpec& t = problem.target;
  CaptureSet c;
  if (t.docking_axis) {
    const Vec2 n(std::cos(*t.docking_axis), std::sin(*t.docking_axis)), tn(-n.y(), n.x());
    c.center = 0.5 * (t.capture_speed_min + t.capture_speed_max) * n;
    c.g1 = 0.5 * (t.capture_speed_max - t.capture_speed_min) * n;
    c.g2 = t.max_tangential_speed * tn;
  } else {
    c.radius = t.capture_speed_max;  // |v_rel| >= capture_speed_min dropped (a relaxation)
  }
  return c;
}

GoalSetTimeBound goalSetTimeBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                             double max_rate, double max_accel, const CaptureSet& capture,
                                             const ChebyshevBoundOptions& options) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);  // validates the limits
  checkCapture(capture);
  const auto t0 = std::chrono::steady_clock::now();
  // Stage 1: the distance bound (terminal rate max_rate), exactly goalSetTimeBound() with the same
  // options (so the result is never below it); the contact search gets what is left.
  GoalSetTimeBound out = goalSetTimeBound(model, q_start, goal, max_rate, max_accel, max_rate, options);
  out.distance_time = out.time;
  if (!std::isfinite(out.time) || out.distance.empty) return out;
  const std::unique_ptr<ContactSearch> sp =
      makeContactSearch(model, q_start, goal, max_rate, max_accel, capture, out.time, options);
  if (!sp) {
    out.time = kInf;
    out.message = "T_lo exceeds t_max: no arrival within the window";
    return out;
  }
  ContactSearch& search = *sp;
  if (options.max_seconds < 1e7) {
    search.setDeadline(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(options.max_seconds)));
  }
  search.setStop(options.stop);
  const double t_cap = search.contact().setup().t_cap;
  // Stage 2: a witness (the distance witness, improved by a local descent of its arrival time).
  VecX g = out.distance.witness;
  double Tw = kInf;
  if (g.size() == model.N) {
    Tw = search.contact().witnessTime(g, t_cap);
    search.descendTime(g, Tw, t_cap, 60 + 20 * model.N);
  }
  // Stage 3: the best-first branch and bound (its own box budget).
  const ContactOutcome oc = search.run(g, Tw, std::max<std::size_t>(1, options.max_contact_boxes), options.contact_stall_boxes,
                                       options.relative_gap);
  out.time = std::max(out.time, oc.lower);
  out.contact = true;
  out.upper = oc.upper;
  out.witness = oc.witness;
  out.witness_rates = oc.witness_rates;
  out.contact_boxes = oc.boxes;
  out.certified = oc.certified;
  // Stage 4: fixed-time trials, climbing from the proven bound: the step doubles after a proven
  // trial and halves after a failed one; each trial gets at most an eighth of the trial budget.
  const double gap = options.relative_gap;
  std::size_t left = options.max_trial_boxes;
  const std::size_t per_trial = std::max<std::size_t>(1, options.max_trial_boxes / 8);
  double t_open = out.upper;  // the smallest trial time not proven
  double step = gap * out.upper;
  int trials = 0, proven = 0;
  while (!out.certified && std::isfinite(out.upper) && left > 0) {
    step = std::min(step, 0.5 * (t_open - out.time));
    if (!(step > 0.25 * gap * out.upper)) break;
    const double t = out.time + step;
    std::size_t used = 0;
    VecX w;
    double wt = kInf;
    const ContactSearch::TrialEnd end = search.trial(t, std::min(left, per_trial), used, w, wt);
    left -= std::min(left, used);
    out.trial_boxes += used;
    ++trials;
    if (end == ContactSearch::TrialEnd::Proven) {
      out.time = t;
      ++proven;
      step *= 2.0;
    } else {
      t_open = t;
      step *= 0.5;
      if (end == ContactSearch::TrialEnd::Witness && wt < out.upper) {
        out.upper = wt;
        out.witness = w;
      }
    }
    out.certified = out.time >= (1.0 - gap) * out.upper;
    if (search.timedOut()) break;
  }
  if (trials > 0 && out.witness.size() == model.N) out.witness_rates = search.contact().pointRates(out.witness, out.upper);
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "contact bound %.6g s (distance bound %.6g s, best-first search %.6g s), relaxation witness %.6g s, "
                "%zu boxes, %d fixed-time trials (%d proven, %zu boxes)",
                out.time, out.distance_time, oc.lower, out.upper, oc.boxes, trials, proven, out.trial_boxes);
  out.message = std::string(buf) +
                (oc.certified ? ": certified"
                              : oc.capped ? (search.timedOut() ? ": time limit (bound proven)" : ": box budget (bound proven)")
                              : oc.memory ? ": box memory cap (bound proven)"
                              : oc.stuck  ? ": unresolved tiny box (bound proven)"
                              : oc.stalled ? ": no progress within the first boxes, stopped (bound proven)"
                                          : ": not certified (bound proven)");
  return out;
}

GoalSetTimeBound goalSetTimeBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                             double max_rate, double max_accel, double v_rel_max,
                                             const ChebyshevBoundOptions& options) {
  return goalSetTimeBoundWithContact(model, q_start, goal, max_rate, max_accel, captureDisc(v_rel_max), options);
}

double relaxedArrivalTime(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                          double max_accel, const CaptureSet& capture, const VecX& posture, double t_cap) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);
  checkCapture(capture);
  checkSize("relaxedArrivalTime: q_start", q_start.size(), model.N);
  checkSize("relaxedArrivalTime: posture", posture.size(), model.N);
  const std::unique_ptr<ContactSearch> sp = makeContactSearch(model, q_start, goal, max_rate, max_accel, capture, 0.0, {});
  return sp ? sp->contact().pointTime(posture, t_cap) : kInf;
}

double contactBoxBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                       double max_accel, const CaptureSet& capture, const VecX& phi_lo, const VecX& phi_hi, double t_cap) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);
  checkCapture(capture);
  checkSize("contactBoxBound: q_start", q_start.size(), model.N);
  checkSize("contactBoxBound: phi_lo", phi_lo.size(), model.N);
  checkSize("contactBoxBound: phi_hi", phi_hi.size(), model.N);
  const std::unique_ptr<ContactSearch> sp = makeContactSearch(model, q_start, goal, max_rate, max_accel, capture, 0.0, {});
  return sp ? sp->contact().boxBound(phi_lo, phi_hi, t_cap) : kInf;
}

}  // namespace symdock
