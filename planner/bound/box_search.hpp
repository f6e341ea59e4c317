// symdock — the branch-and-bound engine of the certified lower bound (planner/bound/lower_bound.hpp;
// docs/physics.md §11.6): boxes [lo, hi] in R^n, evaluated (tested, contracted, bounded) when they are created and
// bisected when they are taken from the queue. The evaluator decides everything about the
// mathematics; the engine owns the queue, the splitting and the budgets.
//
// Evaluator interface (duck-typed):
//   bool evaluate(double* lo, double* hi, BoxNode& node)  -- node.key enters as the parent's key
//       (the root: the caller's root_key), node.depth is set; contract [lo, hi] in place, set
//       node.key (best-first: the box's proven bound), node.split (the coordinate to bisect) and
//       node.lower_first (depth-first: the lower child is taken first); false: discard the box.
//   bool finished(const BoxNode& top, std::size_t boxes) -- before taking the best box: stop now
//       (it stays open, see openKey()).
//   BoxVisit visit(const double* lo, const double* hi, BoxNode& node) -- the box just taken:
//       Expand (bisect at the midpoint of node.split), Drop, Stop (end the search), or Requeue
//       (best-first: node.key was raised, put the box back unexpanded).
//   optional, best-first: bool refine(double* lo, double* hi, BoxNode& node) -- raises a coarse key
//       and clears node.coarse; false: discard. evaluate may leave a key coarse (node.coarse: a
//       valid bound that more work would raise; when the search
//       certifies, every box below the finishing level is expanded whatever its key, and the work
//       is wasted). When the budget ends the search, the open boxes are refined smallest key
//       first until the smallest is not coarse (visit can also refine and Requeue on the way).
// Order: DepthFirst (the last box created first: a stack; children pushed so that the
// lower_first one is taken first) or BestFirst (smallest key first, deeper first on ties).
// Budgets: at most max_boxes evaluations (deterministic), an optional wall-clock deadline and stop flag
// (both checked before every bisection; time_point::max() and nullptr: none) and a memory cap on the
// stored boxes (a box that does not fit is not lost: its key still bounds openKey()). No allocation
// per box once the pool grew.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace symdock::lb {

struct BoxNode {
  double key = 0.0;
  int depth = 0;
  int split = -1;
  bool lower_first = true;
  bool coarse = false;  ///< the key is a valid but unrefined bound (see refine above)
};

enum class BoxVisit { Expand, Drop, Stop, Requeue };
enum class SearchEnd { Exhausted, Finished, Stopped, Budget };
enum class SearchOrder { DepthFirst, BestFirst };

class BoxSearch {
 public:
  using Clock = std::chrono::steady_clock;
  BoxSearch(int n, SearchOrder order, double max_bytes = 96e6)
      : n_(static_cast<std::size_t>(n)), order_(order),
        max_slots_(std::max<std::size_t>(4096, static_cast<std::size_t>(max_bytes / (8.0 * (2.0 * n + 3.0))))),
        lo_(n_), hi_(n_), clo_(n_), chi_(n_) {}

  std::size_t boxes() const { return boxes_; }  ///< evaluations of the last run
  bool memoryCapped() const { return memory_; }
  /// Best-first: the smallest key of the boxes still open after run() (+inf: none), including boxes
  /// the memory cap did not store.
  double openKey() const { return std::min(heap_.empty() ? kNone : heap_.front().order, lost_); }

  template <class Evaluator>
  SearchEnd run(const double* root_lo, const double* root_hi, double root_key, Evaluator& ev, std::size_t max_boxes,
                Clock::time_point deadline = Clock::time_point::max(), const std::atomic<bool>* stop = nullptr) {
    heap_.clear();
    free_.clear();
    pool_.clear();
    boxes_ = 0;
    seq_ = 0;
    memory_ = false;
    lost_ = kNone;
    const bool clock = deadline != Clock::time_point::max();
    std::copy(root_lo, root_lo + n_, lo_.begin());
    std::copy(root_hi, root_hi + n_, hi_.begin());
    BoxNode root;
    root.key = root_key;
    ++boxes_;
    if (ev.evaluate(lo_.data(), hi_.data(), root)) push(lo_.data(), hi_.data(), root);
    while (!heap_.empty()) {
      const Item top = heap_.front();
      BoxNode node = nodeAt(top.slot);
      // Best-first: nothing below a box the memory cap lost can be proven.
      if ((order_ == SearchOrder::BestFirst && node.key >= lost_) || ev.finished(node, boxes_)) return SearchEnd::Finished;
      if (boxes_ + 2 > max_boxes || (clock && Clock::now() > deadline) ||  // room for both children
          (stop && stop->load(std::memory_order_relaxed))) {
        if constexpr (requires(double* p, BoxNode& b) { ev.refine(p, p, b); }) refineOpen(ev);
        return SearchEnd::Budget;
      }
      popTop();
      const BoxVisit v = ev.visit(lo_.data(), hi_.data(), node);
      if (v == BoxVisit::Stop) return SearchEnd::Stopped;
      if (v == BoxVisit::Requeue) {
        push(lo_.data(), hi_.data(), node);
        continue;
      }
      if (v == BoxVisit::Drop || node.split < 0) continue;
      const std::size_t k = static_cast<std::size_t>(node.split);
      const double mid = 0.5 * (lo_[k] + hi_[k]);
      // Children: lower then upper; depth-first pushes the one taken first last.
      BoxNode child[2];
      bool keep[2];
      for (int c = 0; c < 2; ++c) {
        std::vector<double>& clo = c == 0 ? clo_ : lo_;  // the upper child reuses lo_, hi_ in place
        std::vector<double>& chi = c == 0 ? chi_ : hi_;
        if (c == 0) {
          std::copy(lo_.begin(), lo_.end(), clo_.begin());
          std::copy(hi_.begin(), hi_.end(), chi_.begin());
          chi_[k] = mid;
        } else {
          lo_[k] = mid;
        }
        child[c].key = node.key;
        child[c].depth = node.depth + 1;
        ++boxes_;
        keep[c] = ev.evaluate(clo.data(), chi.data(), child[c]);
        if (order_ == SearchOrder::BestFirst && keep[c]) push(clo.data(), chi.data(), child[c]);
      }
      if (order_ == SearchOrder::DepthFirst) {
        const int first = node.lower_first ? 1 : 0;  // pushed first = taken second
        for (int c : {first, 1 - first}) {
          if (keep[c]) push(c == 0 ? clo_.data() : lo_.data(), c == 0 ? chi_.data() : hi_.data(), child[c]);
        }
      }
    }
    return memory_ ? SearchEnd::Budget : SearchEnd::Exhausted;  // a lost box was never settled
  }

 private:
  static constexpr double kNone = std::numeric_limits<double>::infinity();

  /// Removes the top of the queue into lo_, hi_ (its slot is free again).
  void popTop() {
    const std::uint32_t slot = heap_.front().slot;
    std::pop_heap(heap_.begin(), heap_.end(), worse_);
    heap_.pop_back();
    free_.push_back(slot);
    const double* p = pool_.data() + slot * stride();
    std::copy(p, p + n_, lo_.begin());
    std::copy(p + n_, p + 2 * n_, hi_.begin());
  }
  /// Best-first: refine the coarse keys, smallest first, until the smallest key is refined.
  template <class Evaluator>
  void refineOpen(Evaluator& ev) {
    while (order_ == SearchOrder::BestFirst && !heap_.empty()) {
      const Item top = heap_.front();
      BoxNode node = nodeAt(top.slot);
      if (!node.coarse) return;
      popTop();
      if (ev.refine(lo_.data(), hi_.data(), node)) push(lo_.data(), hi_.data(), node);
    }
  }
  struct Item {
    double order;  // best-first: the key; depth-first: minus the creation count
    int depth;
    std::uint32_t slot;
  };
  static bool worseItem(const Item& a, const Item& b) {
    return a.order > b.order || (a.order == b.order && a.depth < b.depth);
  }
  decltype(&worseItem) worse_ = &worseItem;

  std::size_t stride() const { return 2 * n_ + 3; }
  BoxNode nodeAt(std::uint32_t slot) const {
    const double* p = pool_.data() + slot * stride() + 2 * n_;
    BoxNode b;
    b.key = p[0];
    b.depth = static_cast<int>(p[1]);
    b.split = static_cast<int>(p[2]) >> 2;
    b.lower_first = (static_cast<int>(p[2]) & 1) != 0;
    b.coarse = (static_cast<int>(p[2]) & 2) != 0;
    return b;
  }
  void push(const double* lo, const double* hi, const BoxNode& b) {
    std::uint32_t slot;
    if (!free_.empty()) {
      slot = free_.back();
      free_.pop_back();
    } else {
      if (pool_.size() / stride() >= max_slots_) {
        memory_ = true;
        lost_ = std::min(lost_, b.key);
        return;
      }
      slot = static_cast<std::uint32_t>(pool_.size() / stride());
      pool_.resize(pool_.size() + stride());
    }
    double* p = pool_.data() + slot * stride();
    std::copy(lo, lo + n_, p);
    std::copy(hi, hi + n_, p + n_);
    p[2 * n_] = b.key;
    p[2 * n_ + 1] = b.depth;
    p[2 * n_ + 2] = b.split * 4 + (b.coarse ? 2 : 0) + (b.lower_first ? 1 : 0);
    const double order = order_ == SearchOrder::BestFirst ? b.key : -static_cast<double>(++seq_);
    heap_.push_back({order, b.depth, slot});
    std::push_heap(heap_.begin(), heap_.end(), worse_);
  }

  std::size_t n_;
  SearchOrder order_;
  std::size_t max_slots_;
  std::vector<double> lo_, hi_, clo_, chi_, pool_;
  std::vector<std::uint32_t> free_;
  std::vector<Item> heap_;
  std::size_t boxes_ = 0, seq_ = 0;
  bool memory_ = false;
  double lost_ = kNone;
};

}  // namespace symdock::lb
