#include "planner/lower_bound.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace symdock {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kHalfPi = 0.5 * std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kTrigInflation = 1e-15;  // outward, on every sin/cos bound
constexpr double kPhiInflation = 1e-12;   // relative to the magnitudes summed into phi_i
constexpr double kMarginFactor = 1e-11;   // relative to l (1 + sum r) + |target|: the enclosures

/// Outward bounds of cos over [a, b].
inline void cosInterval(double a, double b, double& lo, double& hi) {
  if (!(b - a < kTwoPi)) {
    lo = -1.0;
    hi = 1.0;
    return;
  }
  const double ca = std::cos(a), cb = std::cos(b);
  lo = std::min(ca, cb);
  hi = std::max(ca, cb);
  if (std::ceil(a / kTwoPi) * kTwoPi <= b) hi = 1.0;                 // a maximum 2 pi k inside
  if (kPi + std::ceil((a - kPi) / kTwoPi) * kTwoPi <= b) lo = -1.0;  // a minimum pi + 2 pi k inside
  lo = std::max(-1.0, lo - kTrigInflation);
  hi = std::min(1.0, hi + kTrigInflation);
}

/// Outward bounds of sin over [a, b].
inline void sinInterval(double a, double b, double& lo, double& hi) {
  if (!(b - a < kTwoPi)) {
    lo = -1.0;
    hi = 1.0;
    return;
  }
  const double sa = std::sin(a), sb = std::sin(b);
  lo = std::min(sa, sb);
  hi = std::max(sa, sb);
  if (kHalfPi + std::ceil((a - kHalfPi) / kTwoPi) * kTwoPi <= b) hi = 1.0;
  if (-kHalfPi + std::ceil((a + kHalfPi) / kTwoPi) * kTwoPi <= b) lo = -1.0;
  lo = std::max(-1.0, lo - kTrigInflation);
  hi = std::min(1.0, hi + kTrigInflation);
}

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

/// The branch and bound of the file comment. All work arrays are allocated once here.
class Solver {
 public:
  Solver(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi, const GoalSet& goal,
         const Vec2& p_mid, const Vec2& half_segment, const ChebyshevBoundOptions& options)
      : model_(model), N_(model.N), q0_(q0), box_lo_(box_lo), box_hi_(box_hi), p_mid_(p_mid), s_(half_segment),
        tol_p_(goal.position_tolerance), options_(options), data_(model) {
    has_axis_ = goal.axis.has_value() && goal.axis_tolerance < kPi;
    alpha_ = goal.axis.value_or(0.0);
    atol_ = goal.axis_tolerance;
    scale_ = std::abs(model.l_star);
    for (int i = 0; i < N_; ++i) scale_ += model.l(i) + std::abs(model.Ml(i));
    target_mag_ = std::abs(p_mid_.x()) + std::abs(p_mid_.y()) + std::abs(s_.x()) + std::abs(s_.y()) + tol_p_;
    feas_tol_ = 1e-12 * std::max(1.0, model.total_length);
    const std::size_t n = static_cast<std::size_t>(N_);
    for (auto* v : {&rho_, &c_, &r_, &cphi_, &sphi_, &clo_, &chi_, &slo_, &shi_, &Jxc_, &Jyc_, &ylo_, &yhi_, &sens_, &w_old_,
                    &lo_, &hi_}) {
      v->assign(n, 0.0);
    }
    dirs_.reserve(n + 3 + 45);
    slab_any_ = has_axis_;
    for (auto* v : {&dp_plo_, &dp_phi_, &dp_o_}) v->assign(n, 0.0);
    dp_M_.assign(n, 0);
    dp_off_.assign(n, 0);
    // Grid sizes: delta >= hull_rel_ * mean(c_k w_k) gives at most N^2 / hull_rel_ + 2 N cells in
    // all and N / hull_rel_ + 2 in one level (sum_i width(Phi_i) <= N sum_k c_k w_k).
    const std::size_t level_cells = static_cast<std::size_t>(n / hull_rel_) + 8;
    const std::size_t all_cells = std::min(kMaxCells, n * level_cells + 8);
    dp_arg_.reserve(all_cells);
    dp_cs_.reserve(2 * all_cells);
    for (auto* v : {&dp_a_, &dp_b_}) v->reserve(level_cells);
    dp_dq_.reserve(level_cells);
    dp_done_.reserve(level_cells);
    dp_w_.reserve(level_cells);
    cand_.reserve(n);
    stride_ = 2 * n + 1;
    stack_.reserve((n * 64 + 16) * stride_);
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

  /// Depth-first exclusion proof of C(d) ∩ box.
  Trial trial(double d, std::size_t box_limit, std::chrono::steady_clock::time_point trial_deadline) {
    stack_.clear();
    stack_.resize(stride_);
    for (int k = 0; k < N_; ++k) {
      stack_[static_cast<std::size_t>(k)] = std::max(box_lo_(k), q0_(k) - d);
      stack_[static_cast<std::size_t>(N_ + k)] = std::min(box_hi_(k), q0_(k) + d);
    }
    stack_[2 * static_cast<std::size_t>(N_)] = 0.0;
    const int project_every = std::max(2, N_ / 2);
    hull_delta_ = std::max(1e-9, options_.relative_gap * d / 40.0);
    while (!stack_.empty()) {
      const std::size_t top = stack_.size() - stride_;
      for (int k = 0; k < N_; ++k) {
        lo_[static_cast<std::size_t>(k)] = stack_[top + static_cast<std::size_t>(k)];
        hi_[static_cast<std::size_t>(k)] = stack_[top + static_cast<std::size_t>(N_ + k)];
      }
      const int depth = static_cast<int>(stack_[top + 2 * static_cast<std::size_t>(N_)]);
      stack_.resize(top);
      ++boxes;
      if (boxes > box_limit || ((boxes & 15) == 0 && (timeUp() || std::chrono::steady_clock::now() > trial_deadline))) {
        return Trial::Capped;
      }
      if (!processBox()) continue;      // the cheap tests: centred forms, contraction, axis
      if (hullExcludes(hullDelta())) continue;  // the support DP, sliced by phi_1
      bool tiny = true;
      for (int k = 0; k < N_; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        if (hi_[kk] - lo_[kk] > 1e-11 * (1.0 + std::abs(lo_[kk]))) tiny = false;
      }
      if (tiny || (depth > 0 && depth % project_every == 0)) {
        cubeBounds(d);
        for (int k = 0; k < N_; ++k) {
          x_(k) = 0.5 * (lo_[static_cast<std::size_t>(k)] + hi_[static_cast<std::size_t>(k)]);
        }
        if (project(x_, 30)) {
          found = x_;
          return Trial::Found;
        }
        if (tiny) {  // G may touch the box from just outside the cube: project without the cube
          cubeBounds(kInf);
          for (int k = 0; k < N_; ++k) {
            x_(k) = 0.5 * (lo_[static_cast<std::size_t>(k)] + hi_[static_cast<std::size_t>(k)]);
          }
          if (project(x_, 30)) {
            found = x_;
            return Trial::Found;
          }
        }
      }
      if (tiny) return Trial::Unresolved;
      int split = -1;
      double best = -1.0;
      for (int k = 0; k < N_; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double w = hi_[kk] - lo_[kk];
        const double score = w * (sens_[kk] + 1e-6 * scale_);
        if (w > 0.0 && score > best) {
          best = score;
          split = k;
        }
      }
      const std::size_t sk = static_cast<std::size_t>(split);
      const double mid = 0.5 * (lo_[sk] + hi_[sk]);
      // Two children; the one nearer q0 along the split coordinate is processed first.
      const bool lower_first = std::abs(q0_(split) - 0.5 * (lo_[sk] + mid)) <= std::abs(q0_(split) - 0.5 * (mid + hi_[sk]));
      for (int child = 0; child < 2; ++child) {
        const bool is_lower = (child == 0) != lower_first;  // pushed first = processed second
        const std::size_t at = stack_.size();
        stack_.resize(at + stride_);
        for (int k = 0; k < N_; ++k) {
          const std::size_t kk = static_cast<std::size_t>(k);
          stack_[at + kk] = lo_[kk];
          stack_[at + static_cast<std::size_t>(N_) + kk] = hi_[kk];
        }
        if (is_lower) {
          stack_[at + static_cast<std::size_t>(N_) + sk] = mid;
        } else {
          stack_[at + sk] = mid;
        }
        stack_[at + 2 * static_cast<std::size_t>(N_)] = depth + 1;
      }
    }
    return Trial::Excluded;
  }

  std::size_t hull_calls = 0;  ///< support-function dynamic programmes run
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  bool timed_out = false;
  bool timeUp() {
    if (!timed_out && std::chrono::steady_clock::now() > deadline) timed_out = true;
    return timed_out;
  }

  /// Support bounds of u . endA over the box lo_, hi_ sliced by the end link's angle phi_1, by
  /// dynamic programming along the chain from the base (phi_N) outwards on a grid of step delta in
  /// each phi_i (file comment, "hull test"). On return dp_a_[m], m < dp_M_[0], bounds
  /// max { u . endA(q) : q in the box, phi_1(q) in cell m = [dp_o_[0] + m delta, ... + delta] }
  /// (-inf: no such q); the grids are kept for traceback().
  void supportSlices(double ux, double uy, double delta) {
    ++hull_calls;
    const int N = N_;
    double acc_lo = 0.0, acc_hi = 0.0;
    for (int i = N - 1; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      acc_lo += model_.c(i) * lo_[ii];
      acc_hi += model_.c(i) * hi_[ii];
      dp_plo_[ii] = acc_lo;
      dp_phi_[ii] = acc_hi;
    }
    std::size_t off = 0;
    int max_m = 1;
    for (int i = 0; i < N; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      dp_o_[ii] = dp_plo_[ii] - 0.5 * delta - 4.0 * kEps * (std::abs(dp_plo_[ii]) + 1.0);
      dp_M_[ii] = static_cast<int>(std::ceil((dp_phi_[ii] - dp_plo_[ii]) / delta)) + 2;
      dp_off_[ii] = off;
      off += static_cast<std::size_t>(dp_M_[ii]);
      max_m = std::max(max_m, dp_M_[ii]);
    }
    if (dp_arg_.size() < off) dp_arg_.resize(off);
    if (dp_cs_.size() < 2 * off) dp_cs_.resize(2 * off);
    if (dp_a_.size() < static_cast<std::size_t>(max_m)) {
      dp_a_.resize(static_cast<std::size_t>(max_m));
      dp_b_.resize(static_cast<std::size_t>(max_m));
      dp_dq_.resize(static_cast<std::size_t>(max_m));
    }
    const double cd = std::cos(delta), sd = std::sin(delta);
    // Upper bound of h_i(phi) = ux l_i cos phi + uy M_i l_i sin phi over each cell of level i
    // (value at the centre + Lipschitz constant A_i times delta / 2, outward rounding pads).
    auto cellMax = [&](int i, double* out) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double ax = ux * model_.l(i), ay = uy * model_.Ml(i);
      const double A = std::hypot(ax, ay);
      const double o = dp_o_[ii];
      const int M = dp_M_[ii];
      const double pad = A * (0.5 * delta * (1.0 + 1e-9) + 1e-12 + 8.0 * kEps * (std::abs(o) + M * delta));
      double* cs = dp_cs_.data() + 2 * dp_off_[ii];
      double cc = 0.0, ss = 0.0;
      for (int m = 0; m < M; ++m) {
        if ((m & 127) == 0) {  // re-anchor the rotation recurrence
          const double ph = o + (m + 0.5) * delta;
          cc = std::cos(ph);
          ss = std::sin(ph);
        } else {
          const double nc = cc * cd - ss * sd;
          ss = ss * cd + cc * sd;
          cc = nc;
        }
        out[m] = ax * cc + ay * ss + pad;
        cs[2 * m] = cc;
        cs[2 * m + 1] = ss;
      }
    };
    constexpr double kNegInf = -std::numeric_limits<double>::infinity();
    double* prev = dp_b_.data();
    double* cur = dp_a_.data();
    // Levels N-1 (base) .. 0 (end link): level i from level i+1, phi_{i+1} = phi_i - c_i q_i.
    if (N % 2 == 1) std::swap(prev, cur);  // N - 1 swaps follow: level 0 ends in dp_a_
    cellMax(N - 1, prev);
    int* dq = dp_dq_.data();
    for (int i = N - 2; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i), ip = ii + 1;
      const double c = model_.c(i), a = lo_[ii], b = hi_[ii];
      const int Mp = dp_M_[ip], M = dp_M_[ii];
      const int lo_off = static_cast<int>(std::floor((dp_o_[ii] - c * b - dp_o_[ip]) / delta - 1e-6));
      const int hi_off = static_cast<int>(std::ceil((dp_o_[ii] + delta - c * a - dp_o_[ip]) / delta + 1e-6)) - 1;
      cellMax(i, cur);
      int head = 0, tail = 0, next = 0;
      int* arg = dp_arg_.data() + dp_off_[ii];
      for (int m = 0; m < M; ++m) {
        const int wlo = std::max(0, m + lo_off), whi = std::min(Mp - 1, m + hi_off);
        if (next < wlo) next = wlo;
        for (; next <= whi; ++next) {
          while (tail > head && prev[dq[tail - 1]] <= prev[next]) --tail;
          dq[tail++] = next;
        }
        while (tail > head && dq[head] < wlo) ++head;
        if (tail > head && prev[dq[head]] > kNegInf) {
          cur[m] += prev[dq[head]];
          arg[m] = dq[head];
        } else {
          cur[m] = kNegInf;
          arg[m] = -1;
        }
      }
      std::swap(prev, cur);
    }
    // prev == dp_a_ now holds level 0.
    const double extra = ux * model_.l_star + 1e-11 * scale_ * (1.0 + N * delta);
    for (int m = 0; m < dp_M_[0]; ++m) prev[m] += extra;
  }

  /// endA at the cell centres of a maximiser traced back from cell m of level 0.
  Vec2 traceback(int m) const {
    double X = model_.l_star, Y = 0.0;
    for (int i = 0; i < N_ && m >= 0; ++i) {
      const std::size_t at = dp_off_[static_cast<std::size_t>(i)] + static_cast<std::size_t>(m);
      X += model_.l(i) * dp_cs_[2 * at];
      Y += model_.Ml(i) * dp_cs_[2 * at + 1];
      if (i + 1 < N_) m = dp_arg_[at];
    }
    return {X, Y};
  }

  double hullDelta() const {
    double w = 0.0;
    for (int k = 0; k < N_; ++k) w += model_.c(k) * (hi_[static_cast<std::size_t>(k)] - lo_[static_cast<std::size_t>(k)]);
    return std::max(hull_delta_, hull_rel_ * w / N_);
  }

  /// Hull test of the box lo_, hi_, slice by slice of phi_1: a slice is settled when some direction
  /// u has min over the target set of u . t above its support bound (or it misses the axis slabs);
  /// the box is excluded when every slice is. Directions: Frank-Wolfe per slice (a point w_m of
  /// the hull of the slice's support points moves towards the target), each round using the
  /// direction target - w_m of the open slice nearest to the target.
  bool hullExcludes(double delta) {
    const int N = N_;
    double total = 0.0, acc_w = 0.0;  // cap the grid size (a coarser grid is as sound, only weaker)
    for (int i = N - 1; i >= 0; --i) {
      acc_w += model_.c(i) * (hi_[static_cast<std::size_t>(i)] - lo_[static_cast<std::size_t>(i)]);
      total += acc_w / delta + 4.0;
    }
    if (total > static_cast<double>(kMaxCells)) delta *= 1.01 * total / static_cast<double>(kMaxCells);
    forwardKinematics(model_, data_, Eigen::Map<const VecX>(c_.data(), N));
    Vec2 dir = p_mid_ - data_.p_A;
    const double tmargin = kMarginFactor * (scale_ + target_mag_);
    const double tiny = 1e-12 * scale_;
    int open = -1;  // unsettled slices (-1: not yet counted)
    for (int it = 0; it < hull_rounds_; ++it) {
      const double nd = dir.norm();
      if (!(nd > tiny)) return false;
      const double ux = dir.x() / nd, uy = dir.y() / nd;
      supportSlices(ux, uy, delta);
      const int M0 = dp_M_[0];
      if (open < 0) {  // first round: slices outside the axis slabs are settled
        if (dp_done_.size() < static_cast<std::size_t>(M0)) {
          dp_done_.resize(static_cast<std::size_t>(M0));
          dp_w_.resize(static_cast<std::size_t>(M0));
        }
        open = 0;
        for (int m = 0; m < M0; ++m) {
          bool out = false;
          if (slab_any_) {
            const double x = dp_o_[0] + m * delta;
            const double tol = atol_ + kPhiInflation * (1.0 + std::abs(x) + std::abs(alpha_));
            const double klo = std::ceil((x - alpha_ - tol) / kTwoPi), khi = (x + delta - alpha_ + tol) / kTwoPi;
            out = !(klo <= khi);
          }
          dp_done_[static_cast<std::size_t>(m)] = out ? 1 : 0;
          if (!out) ++open;
        }
      }
      const double tmin = ux * p_mid_.x() + uy * p_mid_.y() - std::abs(ux * s_.x() + uy * s_.y()) -
                          tol_p_ * (std::abs(ux) + std::abs(uy)) - tmargin;
      double nearest = std::numeric_limits<double>::infinity();
      for (int m = 0; m < M0; ++m) {
        const std::size_t mm = static_cast<std::size_t>(m);
        if (dp_done_[mm]) continue;
        if (!(dp_a_[mm] >= tmin)) {  // settled (also -inf)
          dp_done_[mm] = 1;
          --open;
          continue;
        }
        const Vec2 sp = traceback(m);
        Vec2& w = dp_w_[mm];
        if (it == 0) {
          w = sp;
        } else {
          const Vec2 dsw = sp - w;
          const double den = dsw.squaredNorm();
          if (den > 0.0) w += std::clamp((p_mid_ - w).dot(dsw) / den, 0.0, 1.0) * dsw;
        }
        const Vec2 v = p_mid_ - w;
        const double dv = v.norm();
        if (dv < nearest) {
          nearest = dv;
          dir = v;
        }
      }
      if (open == 0) return true;
    }
    return false;
  }

 private:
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

  /// Exclusion / contraction of the box lo_, hi_ (in place). False: the box holds no goal posture.
  bool processBox() {
    for (int pass = 0; pass < 4; ++pass) {
      for (int k = 0; k < N_; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        if (!(lo_[kk] <= hi_[kk])) return false;
        w_old_[kk] = hi_[kk] - lo_[kk];
      }
      if (!axisPass()) return false;
      if (!positionPass()) return false;
      double shrink = 0.0;
      for (int k = 0; k < N_; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        if (w_old_[kk] > 0.0) shrink = std::max(shrink, 1.0 - (hi_[kk] - lo_[kk]) / w_old_[kk]);
      }
      if (shrink < 0.25) break;
    }
    return true;
  }

  /// phi_1 = c^T q in alpha + [-tol, tol] + 2 pi Z: exclusion and (one slab) contraction.
  bool axisPass() {
    slab_ok_ = false;
    if (!has_axis_) return true;
    double Slo = 0.0, Shi = 0.0, mag = 0.0;
    for (int k = 0; k < N_; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double ck = model_.c(k);
      Slo += ck * lo_[kk];
      Shi += ck * hi_[kk];
      mag += ck * std::max(std::abs(lo_[kk]), std::abs(hi_[kk]));
    }
    const double m = kPhiInflation * (1.0 + mag + std::abs(alpha_));
    Slo -= m;
    Shi += m;
    const double kmin = std::ceil((Slo - alpha_ - atol_) / kTwoPi);
    const double kmax = std::floor((Shi - alpha_ + atol_) / kTwoPi);
    slab_ok_ = false;
    if (kmin > kmax) return false;
    if (kmin < kmax) return true;  // two or more slabs overlap: no contraction
    const double Tlo = alpha_ - atol_ + kTwoPi * kmin - m, Thi = alpha_ + atol_ + kTwoPi * kmin + m;
    slab_ok_ = true;
    slab_mid_ = alpha_ + kTwoPi * kmin;
    slab_half_ = atol_ + 2.0 * m;
    for (int k = 0; k < N_; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double ck = model_.c(k);
      const double rest_lo = Slo - ck * lo_[kk], rest_hi = Shi - ck * hi_[kk];
      double nlo = (Tlo - rest_hi) / ck, nhi = (Thi - rest_lo) / ck;
      nlo -= 4.0 * kEps * std::abs(nlo) + m;
      nhi += 4.0 * kEps * std::abs(nhi) + m;
      lo_[kk] = std::max(lo_[kk], nlo);
      hi_[kk] = std::min(hi_[kk], nhi);
      if (!(lo_[kk] <= hi_[kk])) return false;
    }
    return true;
  }

  /// Centred form of endA over the box: exclusion by separating directions of the 2-D zonotope,
  /// then contraction along each direction. Fills sens_.
  bool positionPass() {
    const int N = N_;
    double sum_r = 0.0;
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      c_[kk] = lo_[kk] + 0.5 * (hi_[kk] - lo_[kk]);
      r_[kk] = 0.5 * (hi_[kk] - lo_[kk]) * (1.0 + 1e-12) + 4.0 * kEps * std::max(std::abs(lo_[kk]), std::abs(hi_[kk]));
      sum_r += r_[kk];
    }
    // phi at the centre and its (exact, inflated) intervals, inner to outer.
    double acc_c = 0.0, acc_lo = 0.0, acc_hi = 0.0, mag = 0.0;
    for (int i = N - 1; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const double ci = model_.c(i);
      acc_c += ci * c_[ii];
      acc_lo += ci * lo_[ii];
      acc_hi += ci * hi_[ii];
      mag += ci * std::max(std::abs(lo_[ii]), std::abs(hi_[ii]));
      const double m = kPhiInflation * (1.0 + mag);
      cphi_[ii] = std::cos(acc_c);
      sphi_[ii] = std::sin(acc_c);
      cosInterval(acc_lo - m, acc_hi + m, clo_[ii], chi_[ii]);
      sinInterval(acc_lo - m, acc_hi + m, slo_[ii], shi_[ii]);
    }
    // Per-link affine forms (file comment): for link i, cos phi_i = cos phi_i(c) - sin phi_i(c) delta_i
    // + e with |e| <= rho_i^2 / 2 max|cos| over the phi_i interval (Taylor), delta_i = phi_i - phi_i(c)
    // in [-rho_i, rho_i], rho_i = sum_{j>=i} c_j r_j; or the constant form (interval midpoint,
    // half-width), whichever error is smaller; sin likewise. The linear parts give the generators
    // G_k = c_k sum_{i<=k} (Taylor links' slopes) (= J_v(c) when every link is Taylor, Eq. 11).
    double X = model_.l_star, Y = 0.0, Rx = 0.0, Ry = 0.0;
    {
      double rho = 0.0;
      for (int i = N - 1; i >= 0; --i) {
        rho += model_.c(i) * r_[static_cast<std::size_t>(i)];
        rho_[static_cast<std::size_t>(i)] = rho;
      }
    }
    double gx = 0.0, gy = 0.0, kx = 0.0, ky = 0.0;
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double lk = model_.l(k), Mk = model_.Ml(k), ck = model_.c(k), Ma = std::abs(Mk);
      const double half_rho2 = 0.5 * rho_[kk] * rho_[kk];
      const double ecx_t = half_rho2 * std::max(std::abs(clo_[kk]), std::abs(chi_[kk]));
      const double ecx_c = 0.5 * (chi_[kk] - clo_[kk]);
      if (ecx_t <= ecx_c) {  // X: Taylor
        X += lk * cphi_[kk];
        Rx += lk * ecx_t;
        gx += lk * sphi_[kk];
        kx += lk * rho_[kk];
      } else {
        X += lk * 0.5 * (clo_[kk] + chi_[kk]);
        Rx += lk * ecx_c;
        kx += lk;
      }
      const double esy_t = half_rho2 * std::max(std::abs(slo_[kk]), std::abs(shi_[kk]));
      const double esy_c = 0.5 * (shi_[kk] - slo_[kk]);
      if (esy_t <= esy_c) {  // Y: Taylor
        Y += Mk * sphi_[kk];
        Ry += Ma * esy_t;
        gy += Mk * cphi_[kk];
        ky += Ma * rho_[kk];
      } else {
        Y += Mk * 0.5 * (slo_[kk] + shi_[kk]);
        Ry += Ma * esy_c;
        ky += Ma;
      }
      Jxc_[kk] = -ck * gx;
      Jyc_[kk] = ck * gy;
      sens_[kk] = std::abs(Jxc_[kk]) + std::abs(Jyc_[kk]) + ck * (kx + ky);
    }
    const double margin = kMarginFactor * (scale_ * (1.0 + sum_r) + target_mag_);
    // Natural interval extension (tight for large boxes): X in l* + sum l_i [cos phi_i], Y likewise.
    {
      double xlo = model_.l_star, xhi = model_.l_star, ylo = 0.0, yhi = 0.0;
      for (int k = 0; k < N; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double lk = model_.l(k), Mk = model_.Ml(k);
        xlo += lk * clo_[kk];
        xhi += lk * chi_[kk];
        ylo += Mk >= 0.0 ? Mk * slo_[kk] : Mk * shi_[kk];
        yhi += Mk >= 0.0 ? Mk * shi_[kk] : Mk * slo_[kk];
      }
      const double hx = std::abs(s_.x()) + tol_p_ + margin, hy = std::abs(s_.y()) + tol_p_ + margin;
      if (xlo > p_mid_.x() + hx || xhi < p_mid_.x() - hx || ylo > p_mid_.y() + hy || yhi < p_mid_.y() - hy) return false;
    }
    const double ex = X - p_mid_.x(), ey = Y - p_mid_.y();
    const double wx = Rx + tol_p_ + margin, wy = Ry + tol_p_ + margin;
    // Directions: the axes, the normal of the target segment, the normals of the generators.
    dirs_.clear();
    dirs_.push_back({1.0, 0.0, 0.0});
    dirs_.push_back({0.0, 1.0, 0.0});
    const double sn = s_.norm();
    if (sn > 0.0) dirs_.push_back({-s_.y() / sn, s_.x() / sn, 0.0});
    const double jtiny = 1e-12 * scale_;
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double n = std::hypot(Jxc_[kk], Jyc_[kk]);
      if (n > jtiny) dirs_.push_back({-Jyc_[kk] / n, Jxc_[kk] / n, 0.0});
    }
    // Axis slab (one slab overlaps the box): phi_1(c) + c^T y in slab, exact. The 3-D directions
    // (u, mu) are the facet normals of the zonotope with generators r_k (J_k(c), L c_k).
    double ea = 0.0, ah = 0.0;
    if (slab_ok_) {
      ea = acc_c - slab_mid_;
      ah = slab_half_ + kPhiInflation * (1.0 + mag);
      cand_.clear();
      for (int k = 0; k < N; ++k) cand_.push_back(k);
      constexpr int kMaxCandidates = 10;
      if (N > kMaxCandidates) {
        auto weight = [&](int k) {
          const std::size_t kk = static_cast<std::size_t>(k);
          return r_[kk] * (std::abs(Jxc_[kk]) + std::abs(Jyc_[kk]) + scale_ * model_.c(k));
        };
        std::nth_element(cand_.begin(), cand_.begin() + kMaxCandidates, cand_.end(),
                         [&](int a, int b) { return weight(a) > weight(b); });
        cand_.resize(kMaxCandidates);
      }
      for (std::size_t i = 0; i < cand_.size(); ++i) {
        for (std::size_t j = i + 1; j < cand_.size(); ++j) {
          const std::size_t a = static_cast<std::size_t>(cand_[i]), b = static_cast<std::size_t>(cand_[j]);
          const double ga[3] = {Jxc_[a], Jyc_[a], scale_ * model_.c(cand_[i])};
          const double gb[3] = {Jxc_[b], Jyc_[b], scale_ * model_.c(cand_[j])};
          const double n[3] = {ga[1] * gb[2] - ga[2] * gb[1], ga[2] * gb[0] - ga[0] * gb[2], ga[0] * gb[1] - ga[1] * gb[0]};
          const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          if (nn > jtiny * scale_) dirs_.push_back({n[0] / nn, n[1] / nn, scale_ * n[2] / nn});
        }
      }
    }
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      ylo_[kk] = -r_[kk];
      yhi_[kk] = r_[kk];
    }
    for (const auto& u : dirs_) {
      const double mu = u[2];
      const double ue = u[0] * ex + u[1] * ey + mu * ea;
      const double h = std::abs(u[0]) * wx + std::abs(u[1]) * wy + std::abs(u[0] * s_.x() + u[1] * s_.y()) + std::abs(mu) * ah;
      const double Tlo = -ue - h, Thi = -ue + h;
      double Slo = 0.0, Shi = 0.0;
      for (int k = 0; k < N; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double a = u[0] * Jxc_[kk] + u[1] * Jyc_[kk] + mu * model_.c(k);
        const double t1 = a * ylo_[kk], t2 = a * yhi_[kk];
        Slo += std::min(t1, t2);
        Shi += std::max(t1, t2);
      }
      if (Slo > Thi || Shi < Tlo) return false;
      const double m = margin * (1.0 + std::abs(mu));
      for (int k = 0; k < N; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double a = u[0] * Jxc_[kk] + u[1] * Jyc_[kk] + mu * model_.c(k);
        if (!(std::abs(a) > jtiny)) continue;
        const double t1 = a * ylo_[kk], t2 = a * yhi_[kk];
        const double rest_lo = Slo - std::min(t1, t2), rest_hi = Shi - std::max(t1, t2);
        const double zlo = Tlo - rest_hi - m, zhi = Thi - rest_lo + m;
        double nlo = (a > 0.0 ? zlo : zhi) / a, nhi = (a > 0.0 ? zhi : zlo) / a;
        nlo -= 4.0 * kEps * std::abs(nlo);
        nhi += 4.0 * kEps * std::abs(nhi);
        if (nlo > ylo_[kk]) ylo_[kk] = nlo;
        if (nhi < yhi_[kk]) yhi_[kk] = nhi;
        if (!(ylo_[kk] <= yhi_[kk])) return false;
      }
    }
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double nlo = c_[kk] + ylo_[kk], nhi = c_[kk] + yhi_[kk];
      const double ulp = 4.0 * kEps * (std::abs(c_[kk]) + r_[kk]);
      lo_[kk] = std::max(lo_[kk], nlo - ulp);
      hi_[kk] = std::min(hi_[kk], nhi + ulp);
      if (!(lo_[kk] <= hi_[kk])) return false;
    }
    return true;
  }

  const SymmetricModel& model_;
  int N_;
  VecX q0_, box_lo_, box_hi_;
  Vec2 p_mid_, s_;
  double tol_p_;
  ChebyshevBoundOptions options_;
  bool has_axis_ = false;
  double alpha_ = 0.0, atol_ = 0.0;
  double scale_ = 0.0, target_mag_ = 0.0, feas_tol_ = 0.0;
  std::vector<double> rho_, c_, r_, cphi_, sphi_, clo_, chi_, slo_, shi_, Jxc_, Jyc_, ylo_, yhi_, sens_, w_old_, lo_, hi_;
  std::vector<std::array<double, 3>> dirs_;  ///< (u_X, u_Y, mu): multipliers of the X, Y, phi_1 rows
  std::vector<int> cand_;
  bool slab_ok_ = false;  ///< exactly one axis slab overlaps the current box
  double slab_mid_ = 0.0, slab_half_ = 0.0;
  // Support DP (hull test).
  static constexpr std::size_t kMaxCells = 1'000'000;  ///< per DP (delta grows beyond)
  static constexpr double hull_rel_ = 0.02;  ///< grid step relative to the mean c_k-weighted joint width
  static constexpr int hull_rounds_ = 12;    ///< directions per hull test at most
  bool slab_any_ = false;                    ///< the axis condition is active
  double hull_delta_ = 1e-4;                 ///< smallest grid step of the current trial [rad]
  std::vector<double> dp_plo_, dp_phi_, dp_o_;  ///< per level: phi_i range and grid origin
  std::vector<int> dp_M_;                       ///< per level: cells
  std::vector<std::size_t> dp_off_;             ///< per level: offset into dp_arg_, dp_cs_
  std::vector<double> dp_a_, dp_b_;             ///< the two DP value rows (level 0 ends in dp_a_)
  std::vector<int> dp_arg_, dp_dq_;             ///< argmax per cell (traceback); deque
  std::vector<double> dp_cs_;                   ///< cos, sin at every cell centre
  std::vector<char> dp_done_;                   ///< settled phi_1 slices
  std::vector<Vec2> dp_w_;                      ///< per slice: Frank-Wolfe point of its hull
  std::size_t stride_ = 0;
  std::vector<double> stack_;  ///< DFS boxes: lo (N), hi (N), depth
  SymmetricData data_;
  VecX x_, step_, pb_lo_, pb_hi_;
  std::vector<char> frozen_;
};

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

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
  VecX lo = goal.lower, hi = goal.upper;
  for (int k = 0; k < N; ++k) {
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
    if (!(lo(k) <= hi(k)) || !std::isfinite(lo(k)) || !std::isfinite(hi(k))) {
      return emptySet("joint " + std::to_string(k + 1) + " has an empty range");
    }
  }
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
    out.support_programs = solver.hull_calls;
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
      d = (first || ub - d_lo <= 4.0 * gap * ub) ? (1.0 - gap) * ub : 0.5 * (d_lo + ub);
      d = std::max(d, d_lo + 0.5 * options.absolute_gap);
    }
    // Budget: every trial may use half of what is left (a capped trial still leaves room for
    // easier trials below it, so that a capped run returns a useful proven bound).
    const std::size_t left = options.max_boxes > solver.boxes ? options.max_boxes - solver.boxes : 0;
    if (left < 64 || solver.timed_out) {
      budget_out = true;
      break;
    }
    const std::size_t limit = solver.boxes + std::max<std::size_t>(left / 2, std::min<std::size_t>(left, 64));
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

}  // namespace symdock
