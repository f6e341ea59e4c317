#include "planner/lower_bound.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "planner/box_search.hpp"
#include "planner/contact_box.hpp"
#include "planner/interval.hpp"
#include "planner/link_box.hpp"
#include "planner/reachable_set.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace symdock {

namespace {

using namespace lb;  // interval arithmetic, reachable sets, box search, the evaluators (planner/*.hpp)

/// Solves the symmetric positive (semi)definite m x m system (m = 2 or 3) A y = r by a Cholesky
/// factorisation with a relative diagonal shift; false when it breaks down.
bool solveSmall(int m, double A[3][3], const double r[3], double y[3]) {
  const double shift = 1e-14 * (A[0][0] + A[1][1] + (m == 3 ? A[2][2] : 0.0)) + 1e-300;
  double L[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = A[i][j] + (i == j ? shift : 0.0);
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (!(s > 0.0)) return false;
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  }
  double z[3];
  for (int i = 0; i < m; ++i) {
    double s = r[i];
    for (int k = 0; k < i; ++k) s -= L[i][k] * z[k];
    z[i] = s / L[i][i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = z[i];
    for (int k = i + 1; k < m; ++k) s -= L[k][i] * y[k];
    y[i] = s / L[i][i];
  }
  return true;
}

enum class Trial { Excluded, Found, Unresolved, Capped };

/// The searches of the file comment on top of the evaluators (planner/link_box.hpp: position,
/// planner/contact_box.hpp: velocity): the projection onto G, the distance trials (depth-first)
/// and the contact search (best-first). All work arrays are allocated once here.
class Solver : public ContactBox {
 public:
  Solver(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi, const GoalSet& goal,
         const Vec2& p_mid, const Vec2& half_segment, const ChebyshevBoundOptions& options)
      : ContactBox(model, q0, p_mid, half_segment, goal, options.relative_gap),
        box_lo_(box_lo), box_hi_(box_hi), options_(options) {
    feas_tol_ = 1e-12 * std::max(1.0, model.total_length);
    const std::size_t n = static_cast<std::size_t>(N_);
    x_ = VecX::Zero(N_);
    step_ = VecX::Zero(N_);
    pb_lo_ = VecX::Zero(N_);
    pb_hi_ = VecX::Zero(N_);
    frozen_.assign(n, 0);
  }

  std::size_t boxes = 0;
  int projections = 0;
  VecX found;  ///< the goal posture of the last Trial::Found

  double distance(const VecX& q) const { return (q - q0_).cwiseAbs().maxCoeff(); }

  /// Bounds of C(d) ∩ box into pb_lo_, pb_hi_.
  void cubeBounds(double d) {
    for (int k = 0; k < N_; ++k) {
      pb_lo_(k) = std::max(box_lo_(k), q0_(k) - d);
      pb_hi_(k) = std::min(box_hi_(k), q0_(k) + d);
    }
  }

  /// Is q (inside the box) a goal posture within the witness tolerance?
  bool isGoal(const VecX& q) {
    for (int k = 0; k < N_; ++k) {
      if (!(q(k) >= box_lo_(k) && q(k) <= box_hi_(k))) return false;
    }
    forwardKinematics(model_, data_, q);
    if (positionError(data_.p_A) > feas_tol_) return false;
    return !has_axis_ || std::abs(wrapAngle(data_.phi(0) - alpha_)) <= atol_;
  }

  /// Projected Gauss-Newton from x onto G ∩ [pb_lo_, pb_hi_] (x is clamped first). True: x is a goal
  /// posture inside the bounds. Unknowns: q and, for a moving target, the segment parameter
  /// tau in [-1, 1] (target p_mid + tau s); rows: end A (2), and phi_1 while the axis is violated.
  /// Minimum-norm steps; a variable at a bound whose step points outwards is frozen (active set).
  bool project(VecX& x, int max_iterations) {
    ++projections;
    for (int k = 0; k < N_; ++k) x(k) = std::clamp(x(k), pb_lo_(k), pb_hi_(k));
    const double ss = s_.squaredNorm();
    const bool seg = ss > 0.0;
    double tau = 0.0;
    {
      forwardKinematics(model_, data_, x);
      if (seg) tau = std::clamp((data_.p_A - p_mid_).dot(s_) / ss, -1.0, 1.0);
    }
    double best = kInf;
    int stall = 0;
    for (int it = 0; it <= max_iterations; ++it) {
      computeJacobian(model_, data_, x);
      const Vec2 target = p_mid_ + tau * s_;
      Vec2 r = target - data_.p_A;
      if (tol_p_ > 0.0) {  // aim just inside the square target + [-e, e]^2
        const double e = (1.0 - 1e-3) * tol_p_;
        for (int i = 0; i < 2; ++i) r(i) -= std::clamp(r(i), -e, e);
      }
      double ra = 0.0;
      bool axis_row = false;
      if (has_axis_) {
        const double w = wrapAngle(data_.phi(0) - alpha_);
        if (std::abs(w) > atol_) {
          axis_row = true;
          ra = (w > 0.0 ? 1.0 : -1.0) * (1.0 - 1e-3) * atol_ - w;  // just inside the slab
        }
      }
      const double err = positionError(data_.p_A);
      if (err <= feas_tol_ && !axis_row) return true;
      if (it == max_iterations) break;
      const double merit = std::max(std::abs(r.x()), std::abs(r.y())) + scale_ * std::abs(ra);
      if (merit < 0.5 * best) {
        best = merit;
        stall = 0;
      } else if (++stall > 6) {
        break;
      }
      const int m = axis_row ? 3 : 2;
      const double rhs[3] = {r.x(), r.y(), scale_ * ra};
      std::fill(frozen_.begin(), frozen_.end(), 0);
      bool tau_frozen = !seg;
      double dtau = 0.0;
      bool ok = false;
      for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
        double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        auto add = [&](const double col[3]) {
          for (int i = 0; i < m; ++i) {
            for (int j = 0; j <= i; ++j) A[i][j] += col[i] * col[j];
          }
        };
        for (int k = 0; k < N_; ++k) {
          if (frozen_[static_cast<std::size_t>(k)]) continue;
          const double col[3] = {data_.J_v(0, k), data_.J_v(1, k), scale_ * model_.c(k)};
          add(col);
        }
        const double tcol[3] = {-s_.x(), -s_.y(), 0.0};  // d(endA - target)/d tau
        if (!tau_frozen) add(tcol);
        for (int i = 0; i < m; ++i) {
          for (int j = i + 1; j < m; ++j) A[i][j] = A[j][i];
        }
        double y[3] = {0, 0, 0};
        if (!solveSmall(m, A, rhs, y)) break;
        bool changed = false;
        for (int k = 0; k < N_; ++k) {
          if (frozen_[static_cast<std::size_t>(k)]) {
            step_(k) = 0.0;
            continue;
          }
          step_(k) = data_.J_v(0, k) * y[0] + data_.J_v(1, k) * y[1] + (m == 3 ? scale_ * model_.c(k) * y[2] : 0.0);
          if ((x(k) <= pb_lo_(k) && step_(k) < 0.0) || (x(k) >= pb_hi_(k) && step_(k) > 0.0)) {
            frozen_[static_cast<std::size_t>(k)] = 1;
            changed = true;
          }
        }
        dtau = tau_frozen ? 0.0 : tcol[0] * y[0] + tcol[1] * y[1];
        if (!tau_frozen && ((tau <= -1.0 && dtau < 0.0) || (tau >= 1.0 && dtau > 0.0))) {
          tau_frozen = true;
          dtau = 0.0;
          changed = true;
        }
        ok = !changed;
      }
      if (!ok) {  // keep the last step, clamped (all joints may be frozen: give up)
        bool any = false;
        for (int k = 0; k < N_; ++k) any = any || !frozen_[static_cast<std::size_t>(k)];
        if (!any) break;
      }
      double big = step_.cwiseAbs().maxCoeff();
      if (!std::isfinite(big) || !std::isfinite(dtau)) break;
      if (!(big > 0.0) && dtau == 0.0) break;
      const double f = big > 0.5 ? 0.5 / big : 1.0;
      for (int k = 0; k < N_; ++k) x(k) = std::clamp(x(k) + f * step_(k), pb_lo_(k), pb_hi_(k));
      tau = std::clamp(tau + f * dtau, -1.0, 1.0);
    }
    return false;
  }

  /// Local descent of ||g - q0||_inf over G by re-projection into shrinking cubes.
  void descend(VecX& g, double& f) {
    double kappa = 0.25;
    for (int it = 0; it < 80 && kappa > 0.25 * options_.relative_gap && f > 0.0; ++it) {
      cubeBounds(f * (1.0 - kappa));
      x_ = g;
      if (project(x_, 40) && distance(x_) < f) {
        g = x_;
        f = distance(x_);
        kappa = std::min(0.5, 1.5 * kappa);
      } else {
        kappa *= 0.5;
      }
    }
  }

  /// One distance trial: is C(d) ∩ box free of goal postures? A depth-first search over link-angle
  /// boxes (file comment), the position tests on creation, projections onto G when taken.
  struct TrialEvaluator {
    Solver& s;
    double d;
    int project_every;
    Trial result = Trial::Excluded;
    bool evaluate(double* lo, double* hi, BoxNode& node) {
      if (!s.loadAndTest(lo, hi)) return false;
      s.storeBox(lo, hi);
      node.split = s.widestLink();
      return true;
    }
    bool finished(const BoxNode&, std::size_t) const { return false; }
    BoxVisit visit(const double* lo, const double* hi, const BoxNode& node) {
      const bool tiny = Solver::tinyBox(s.N_, lo, hi);
      if (tiny || (node.depth > 0 && node.depth % project_every == 0)) {
        // G may touch a tiny box from just outside the cube: then also project without the cube.
        for (const double cube : {d, tiny ? kInf : -1.0}) {
          if (cube < 0.0) break;
          s.cubeBounds(cube);
          s.centrePosture(lo, hi, s.x_);
          if (s.project(s.x_, 30)) {
            s.found = s.x_;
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

  Trial trial(double d, std::size_t box_limit, std::chrono::steady_clock::time_point trial_deadline) {
    for (int j = 0; j < N_; ++j) {  // C(d) ∩ box, outward
      const double pad = 4.0 * kEps * (1.0 + std::abs(q0_(j)) + d);
      jlo_[static_cast<std::size_t>(j)] = std::max(box_lo_(j), q0_(j) - d) - pad;
      jhi_[static_cast<std::size_t>(j)] = std::min(box_hi_(j), q0_(j) + d) + pad;
    }
    rootBox();
    TrialEvaluator ev{*this, d, std::max(2, N_ / 2)};
    const SearchEnd end = dfs_.run(par_lo_.data(), par_hi_.data(), 0.0, ev, box_limit, std::min(trial_deadline, deadline));
    boxes += dfs_.boxes();
    if (end == SearchEnd::Budget) {
      if (std::chrono::steady_clock::now() > deadline) timed_out = true;
      return Trial::Capped;
    }
    return end == SearchEnd::Stopped ? ev.result : Trial::Excluded;
  }

  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  bool timed_out = false;

  // ---- Contact search (certifiedTimeLowerBoundWithContact, file comment "Terminal rates") ----

  struct ContactOutcome {
    double lower = 0.0;  ///< proven: no arrival before it (relaxation)
    double upper = kInf; ///< best witness time of the relaxation (+inf: none)
    VecX witness, witness_rates;
    std::size_t boxes = 0;
    int witnesses = 0;
    bool certified = false, capped = false, memory = false, stuck = false, stalled = false;
  };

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
    VecX cand(N_);
    for (int it = 0; it < iterations && sigma > 1e-5; ++it) {
      for (int k = 0; k < N_; ++k) cand(k) = g(k) + sigma * uni();
      cubeBounds(kInf);
      if (project(cand, 40)) {
        const double Tc = witnessTime(cand, t_cap, T);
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

  /// The best-first evaluator of the contact search: phiEvaluate() on creation; when taken, the
  /// box centre is projected onto G for witnesses (every max(2, N/2) levels) and tiny boxes stop.
  struct ContactEvaluator {
    Solver& s;
    ContactOutcome& out;
    int project_every;
    std::size_t refine_after;  ///< boxes after which coarse bounds are refined when taken (visit)
    double stuck = kInf;  ///< the smallest bound of a box that could not be split
    std::size_t seen = 0; ///< boxes evaluated so far (from finished())
    bool progressed = false;  ///< every open bound has been above the floor (from finished())
    /// phiEvaluate() of [lo, hi] (contracted in place), node.key the parent's bound on entry.
    bool bound(double* lo, double* hi, BoxNode& node, BoundWork work) {
      std::copy(lo, lo + s.N_, s.flo_.begin());
      std::copy(hi, hi + s.N_, s.fhi_.begin());
      if (!s.phiEvaluate(node.key, node.key, node.split, work, &node.coarse)) return false;
      s.storeBox(lo, hi);
      return true;
    }
    bool evaluate(double* lo, double* hi, BoxNode& node) {
      // Probes raise the bounds above the floor, which is all the stall test below watches; once
      // every open bound is above it (the smallest never decreases: children start from their
      // parent's), the bounds below the aim need no work until the budget may end the search.
      return bound(lo, hi, node, progressed ? BoundWork::None : BoundWork::Probe);
    }
    /// The bisected bound of a box evaluated coarsely (BoxSearch, when the budget ends the search;
    /// visit past refine_after). Clears node.coarse.
    bool refine(double* lo, double* hi, BoxNode& node) { return bound(lo, hi, node, BoundWork::Bisect); }
    bool finished(const BoxNode& top, std::size_t boxes) {
      seen = boxes;
      progressed = progressed || top.key > s.cs_.t_floor;
      if (top.key >= stuck || top.key >= s.thr_ || top.key >= s.aimTime()) return true;
      out.stalled = boxes > kStallBoxes && !(top.key > s.cs_.t_floor);  // no progress at all: give up early
      return out.stalled;
    }
    BoxVisit visit(double* lo, double* hi, BoxNode& node) {
      // Past refine_after the search may end by the budget (kRefineAfter).
      if (node.coarse && seen > refine_after) {
        if (!refine(lo, hi, node)) return BoxVisit::Drop;
        return BoxVisit::Requeue;
      }
      if (node.depth % project_every == 0 || node.depth < 2) {
        s.centrePosture(lo, hi, s.x_);
        s.cubeBounds(kInf);
        if (s.project(s.x_, 30)) {
          const double Tw = s.witnessTime(s.x_, s.cs_.t_cap, s.thr_);
          if (Tw < s.thr_) {
            s.thr_ = out.upper = Tw;
            out.witness = s.x_;
            ++out.witnesses;
          }
        }
      }
      if (node.key >= s.thr_) return BoxVisit::Drop;
      if (!Solver::tinyBox(s.N_, lo, hi) && node.split >= 0) return BoxVisit::Expand;
      stuck = std::min(stuck, node.key);
      out.stuck = true;
      return BoxVisit::Drop;
    }
  };

  /// Best-first branch and bound over phi boxes (file comment "Terminal rates", stage 3): witness /
  /// T_w the best witness so far (T_w = +inf: none).
  ContactOutcome phiSearch(const VecX& witness, double T_w, std::size_t max_boxes, double gap) {
    ContactOutcome out;
    const int N = N_;
    thr_ = std::isfinite(T_w) ? T_w : cs_.t_cap;
    if (std::isfinite(T_w)) {
      out.upper = T_w;
      out.witness = witness;
    }
    phiJointBounds(doubleIntegratorMaxDisplacement(std::min(cs_.V, cs_.A * thr_), thr_, cs_.V, cs_.A));
    rootBox();
    BoxSearch search(N, SearchOrder::BestFirst);
    // The support test (Frank-Wolfe directions) rarely excludes a box of the contact search (the
    // boxes follow the goal manifold; measured on homogeneous_12_link 140 of 38.6k tests): left
    // out here, 10 % fewer instructions for 26 more boxes.
    // One contract-and-test pass per box: the boxes are halved anyway, and the repeated passes
    // cost more than the boxes they save (homogeneous_12_link: 26152 instead of 25042 boxes,
    // 1.04 G -> 0.93 G instructions).
    const int fw_saved = phi_fw_rounds_, passes_saved = position_passes_;
    phi_fw_rounds_ = 0;
    position_passes_ = 1;
    ContactEvaluator ev{*this, out, std::max(2, N / 2), kRefineAfter * max_boxes / 10};
    const SearchEnd end = search.run(par_lo_.data(), par_hi_.data(), cs_.t_floor, ev, max_boxes, deadline);
    phi_fw_rounds_ = fw_saved;
    position_passes_ = passes_saved;
    out.lower = std::min({thr_, ev.stuck, search.openKey()});
    out.capped = end == SearchEnd::Budget && !search.memoryCapped();
    out.memory = search.memoryCapped();
    if (out.capped && std::chrono::steady_clock::now() > deadline) timed_out = true;
    out.boxes = search.boxes();
    boxes += out.boxes;
    out.certified = std::isfinite(out.upper) && out.lower >= (1.0 - gap) * out.upper;
    if (out.witness.size() == N) out.witness_rates = pointRates(out.witness, out.upper);
    return out;
  }

  /// Past this many tenths of the box budget the contact search may end by the budget, and its
  /// result is then the smallest open bound: from there on the coarse bounds are refined when their
  /// box is taken, so that the expansion follows refined bounds. Measured (homogeneous 2N-link
  /// chains, 100k boxes, budget-ended): N = 7 / 8 bound 2.758 / 2.377 s in 1.29 / 1.32 s with 3,
  /// 2.735 / 2.360 s in 1.09 / 1.11 s with 5, and 2.782 / 2.387 s in 2.1 s refining every box; the
  /// shipped N = 6 problems certify within 26k boxes, before it.
  static constexpr std::size_t kRefineAfter = 3;
  /// The search stops when its bound has not left the floor after this many boxes (measured:
  /// N = 6 leaves it after ~1000 boxes; N >= 12 not within 250000).
  static constexpr std::size_t kStallBoxes = 20000;

  /// Distance (inf-norm) of p from the target set S + [-e, e]^2 [m] (0 inside).
  double positionError(const Vec2& p) const {
    const Vec2 r = residual(p);
    return std::max(0.0, std::max(std::abs(r.x()), std::abs(r.y())) - tol_p_);
  }

  /// Residual endA - (nearest point of the target segment) [m].
  Vec2 residual(const Vec2& p) const {
    Vec2 q = p_mid_;
    const double ss = s_.squaredNorm();
    if (ss > 0.0) q += std::clamp((p - p_mid_).dot(s_) / ss, -1.0, 1.0) * s_;
    return p - q;
  }

  VecX box_lo_, box_hi_;
  ChebyshevBoundOptions options_;
  double feas_tol_ = 0.0;
  BoxSearch dfs_{N_, SearchOrder::DepthFirst};  ///< the trials' depth-first search
  VecX x_, step_, pb_lo_, pb_hi_;
  std::vector<char> frozen_;
};

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

/// The joint box of G with the infinite sides capped by the posture periods (file comment). Returns
/// the first joint with an empty range, or -1.
int cappedJointBox(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, VecX& lo, VecX& hi) {
  lo = goal.lower;
  hi = goal.upper;
  for (int k = 0; k < model.N; ++k) {
    const double P = kTwoPi / model.c(k);
    const bool inf_lo = std::isinf(lo(k)) && lo(k) < 0.0, inf_hi = std::isinf(hi(k)) && hi(k) > 0.0;
    if (inf_lo && inf_hi) {
      lo(k) = q_start(k) - 0.5 * P;
      hi(k) = q_start(k) + 0.5 * P;
    } else if (inf_hi) {
      hi(k) = std::max(q_start(k), lo(k)) + P;
    } else if (inf_lo) {
      lo(k) = std::min(q_start(k), hi(k)) - P;
    }
    if (!(lo(k) <= hi(k)) || !std::isfinite(lo(k)) || !std::isfinite(hi(k))) return k;
  }
  return -1;
}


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
  if (!finite(goal.position) || !finite(goal.velocity)) {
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
  // Box with the infinite sides capped by the posture periods (file comment).
  VecX lo, hi;
  const int bad = cappedJointBox(model, q_start, goal, lo, hi);
  if (bad >= 0) return emptySet("joint " + std::to_string(bad + 1) + " has an empty range");
  if (goal.axis && goal.axis_tolerance < 0.0) return emptySet("negative axis tolerance");
  Vec2 p_mid = goal.position, half = Vec2::Zero();
  if (moving) {
    p_mid = goal.position + 0.5 * (goal.t_min + goal.t_max) * goal.velocity;
    half = 0.5 * (goal.t_max - goal.t_min) * goal.velocity;
  }

  Solver solver(model, q_start, lo, hi, goal, p_mid, half, options);
  if (options.max_seconds < 1e7) {  // beyond: no limit (and no overflow of the clock's ticks)
    solver.deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                             std::chrono::duration<double>(options.max_seconds));
  }
  auto finish = [&] {
    out.boxes = solver.boxes;
    out.projections = solver.projections;
    return out;
  };

  // Upper bound: a goal posture near q_start, then the local inf-norm descent.
  VecX g = q_start;
  double f = kInf;
  solver.cubeBounds(kInf);
  if (solver.project(g, 60)) {
    f = solver.distance(g);
  } else {
    IkOptions ik;
    ik.lower = lo;
    ik.upper = hi;
    ik.seed = q_start.cwiseMax(lo).cwiseMin(hi);
    if (goal.axis && goal.axis_tolerance < kPi) ik.end_angle = *goal.axis;
    const IkResult res = inverseKinematics(model, p_mid, ik);
    if (res.success && solver.isGoal(res.q)) {
      g = res.q;
      f = solver.distance(g);
    }
  }
  if (std::isfinite(f)) solver.descend(g, f);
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
    const std::size_t left = options.max_boxes > solver.boxes ? options.max_boxes - solver.boxes : 0;
    if (left < 64 || solver.timed_out) {
      budget_out = true;
      break;
    }
    const std::size_t limit = std::max<std::size_t>(left / 2, std::min<std::size_t>(left, 64));
    first = false;
    ++out.trials;
    auto trial_deadline = std::chrono::steady_clock::time_point::max();
    if (solver.deadline != std::chrono::steady_clock::time_point::max()) {
      const auto now = std::chrono::steady_clock::now();
      trial_deadline = now + (solver.deadline - now) / 2;
    }
    const Trial t = solver.trial(d, limit, trial_deadline);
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
      VecX h = solver.found;
      double fh = solver.distance(h);
      solver.descend(h, fh);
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
    out.message = std::string("not certified: ") + (solver.timed_out ? "time limit" : "box budget") +
                  " exhausted (smallest d not settled " + std::to_string(std::min(d_capped, d_unresolved)) +
                  " rad); the lower bound is proven, relative gap " + gap_text;
  } else {
    out.message = "not certified: a box near d = " + std::to_string(d_unresolved) +
                  " rad could be neither excluded nor projected onto the goal set; gap " + gap_text;
  }
  return finish();
}

TimeLowerBound certifiedTimeLowerBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                       double max_rate, double max_accel, double terminal_rate,
                                       const ChebyshevBoundOptions& options) {
  minimumJointTime(0.0, max_rate, max_accel, terminal_rate);  // validates the limits
  TimeLowerBound out;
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

namespace {

void checkCapture(const CaptureSet& capture) {
  if (!finite(capture.center) || !finite(capture.g1) || !finite(capture.g2) || !std::isfinite(capture.radius) ||
      !(capture.radius >= 0.0)) {
    throw std::invalid_argument("certifiedTimeLowerBoundWithContact: capture set must be finite, radius >= 0");
  }
}

/// The solver of the contact search: arrival window [max(t_min, t_floor), t_max] for a moving
/// target (null when it is empty), drop threshold t_cap without a witness.
std::unique_ptr<Solver> makeContactSolver(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                          double max_rate, double max_accel, const CaptureSet& capture, double t_floor,
                                          const ChebyshevBoundOptions& options) {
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
  auto solver = std::make_unique<Solver>(model, q_start, lo, hi, goal, p_mid, half, options);
  solver->goal_position_ = goal.position;
  solver->goal_lo_ = goal.lower;
  solver->goal_hi_ = goal.upper;
  solver->cs_ = cs;
  return solver;
}

}  // namespace

TimeLowerBound certifiedTimeLowerBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                                  double max_rate, double max_accel, const CaptureSet& capture,
                                                  const ChebyshevBoundOptions& options) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);  // validates the limits
  checkCapture(capture);
  const auto t0 = std::chrono::steady_clock::now();
  // Stage 1: the distance bound (terminal rate max_rate), exactly certifiedTimeLowerBound() with the
  // same options (so the result is never below it); the contact search gets what is left.
  TimeLowerBound out = certifiedTimeLowerBound(model, q_start, goal, max_rate, max_accel, max_rate, options);
  out.distance_time = out.time;
  if (!std::isfinite(out.time) || out.distance.empty) return out;
  const std::unique_ptr<Solver> sp = makeContactSolver(model, q_start, goal, max_rate, max_accel, capture, out.time, options);
  if (!sp) {
    out.time = kInf;
    out.message = "T_lo exceeds t_max: no arrival within the window";
    return out;
  }
  Solver& solver = *sp;
  if (options.max_seconds < 1e7) {
    solver.deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(options.max_seconds));
  }
  const double t_cap = solver.cs_.t_cap;
  // Stage 2: a witness (the distance witness, improved by a local descent of its arrival time).
  VecX g = out.distance.witness;
  double Tw = kInf;
  if (g.size() == model.N) {
    Tw = solver.witnessTime(g, t_cap);
    solver.descendTime(g, Tw, t_cap, 60 + 20 * model.N);
  }
  // Stage 3: the best-first branch and bound (its own box budget).
  const Solver::ContactOutcome oc =
      solver.phiSearch(g, Tw, std::max<std::size_t>(1, options.max_contact_boxes), options.relative_gap);
  out.time = std::max(out.time, oc.lower);
  out.contact = true;
  out.upper = oc.upper;
  out.witness = oc.witness;
  out.witness_rates = oc.witness_rates;
  out.contact_boxes = oc.boxes;
  out.certified = oc.certified;
  char buf[200];
  std::snprintf(buf, sizeof buf, "contact bound %.6g s (distance bound %.6g s), relaxation witness %.6g s, %zu boxes",
                out.time, out.distance_time, oc.upper, oc.boxes);
  out.message = std::string(buf) +
                (oc.certified ? ": certified"
                              : oc.capped ? (solver.timed_out ? ": time limit (bound proven)" : ": box budget (bound proven)")
                              : oc.memory ? ": box memory cap (bound proven)"
                              : oc.stuck  ? ": unresolved tiny box (bound proven)"
                              : oc.stalled ? ": no progress within the first boxes, stopped (bound proven)"
                                          : ": not certified (bound proven)");
  return out;
}

TimeLowerBound certifiedTimeLowerBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                                  double max_rate, double max_accel, double v_rel_max,
                                                  const ChebyshevBoundOptions& options) {
  return certifiedTimeLowerBoundWithContact(model, q_start, goal, max_rate, max_accel, captureDisc(v_rel_max), options);
}

double relaxedArrivalTime(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                          double max_accel, const CaptureSet& capture, const VecX& posture, double t_cap) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);
  checkCapture(capture);
  checkSize("relaxedArrivalTime: q_start", q_start.size(), model.N);
  checkSize("relaxedArrivalTime: posture", posture.size(), model.N);
  const std::unique_ptr<Solver> sp = makeContactSolver(model, q_start, goal, max_rate, max_accel, capture, 0.0, {});
  return sp ? sp->pointTime(posture, t_cap) : kInf;
}

double contactBoxBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                       double max_accel, const CaptureSet& capture, const VecX& phi_lo, const VecX& phi_hi, double t_cap) {
  minimumJointTime(0.0, max_rate, max_accel, max_rate);
  checkCapture(capture);
  checkSize("contactBoxBound: q_start", q_start.size(), model.N);
  checkSize("contactBoxBound: phi_lo", phi_lo.size(), model.N);
  checkSize("contactBoxBound: phi_hi", phi_hi.size(), model.N);
  const std::unique_ptr<Solver> sp = makeContactSolver(model, q_start, goal, max_rate, max_accel, capture, 0.0, {});
  return sp ? sp->phiBoxBound(phi_lo, phi_hi, t_cap) : kInf;
}

}  // namespace symdock
