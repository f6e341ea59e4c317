// symdock — a wall-clock budget of one command, and its stop request (docs/commands.md "Budgets").
//
// A Deadline is made once from a number of seconds (`--max-seconds S`, Python's max_seconds=) on
// the steady clock, and optionally a stop flag that a front end sets (the CLI's SIGINT handler,
// Python's Ctrl-C: a lock-free atomic, so a signal handler may store to it), and passed down by
// const reference. The stages check expired() at their boundaries and inside their loops (OMPL's
// termination condition and the sampler's motion checks, the bound's box searches, Ipopt's
// intermediate callback, between the integrator's outputs); when it has expired they stop and
// throwExpired() throws BudgetError (exit code kExitBudget) naming the budget and the stage, or
// InterruptedError (kExitInterrupted) naming the stage when the stop flag ended it. A default
// Deadline never expires. Deadlines make an outcome depend on the machine: tests use iteration
// and box budgets.
#pragma once

#include "problems/errors.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace symdock {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;

  /// No budget: never expires.
  Deadline() = default;
  /// `seconds` from now; seconds must be > 0 (inf: no budget). Throws std::invalid_argument. With
  /// `stop`, it also expires once *stop is true (the flag must outlive the Deadline).
  explicit Deadline(double seconds, const std::atomic<bool>* stop = nullptr)
      : seconds_(seconds), start_(Clock::now()), stop_(stop) {
    if (!(seconds > 0.0)) throw std::invalid_argument("Deadline: seconds must be > 0");
  }
  /// No budget, but it expires once *stop is true (nullptr: never).
  explicit Deadline(const std::atomic<bool>* stop) : stop_(stop) {}

  bool limited() const { return std::isfinite(seconds_); }  ///< a time budget
  /// It can expire: a time budget or a stop flag (the stages install their checks only then).
  bool watched() const { return limited() || stop_ != nullptr; }
  /// The stop flag was set (expired() for that reason, not the budget's).
  bool stopped() const { return stop_ != nullptr && stop_->load(std::memory_order_relaxed); }
  const std::atomic<bool>* stopFlag() const { return stop_; }
  double seconds() const { return seconds_; }  ///< the budget [s] (inf: none)
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  /// Seconds left, >= 0 (inf without a budget).
  double remaining() const {
    if (!limited()) return std::numeric_limits<double>::infinity();
    const double left = seconds_ - elapsed();
    return left > 0.0 ? left : 0.0;
  }
  bool expired() const { return stopped() || (limited() && elapsed() >= seconds_); }
  /// `limit` capped by the time left (for a stage's own time limit, e.g. OMPL's or the bound's), and
  /// never below 1 ns, so that the capped limit stays a valid (> 0) option.
  double cap(double limit) const {
    if (!limited()) return limit;
    const double left = remaining() > 1e-9 ? remaining() : 1e-9;
    return left < limit ? left : limit;
  }

 private:
  double seconds_ = std::numeric_limits<double>::infinity();
  Clock::time_point start_ = Clock::now();
  const std::atomic<bool>* stop_ = nullptr;
};

/// The error of `deadline` ending during `stage`, e.g. "the time budget of 2 s ended during
/// sampling, after 2.003 s"; with `sim_time`, a flight's stage says where it was: "... during the
/// validation flight at t = 10.400 s, after 2.003 s". Front ends prefix the name of their option
/// (--max-seconds, max_seconds).
inline BudgetError budgetError(const Deadline& deadline, const std::string& stage,
                               double sim_time = std::numeric_limits<double>::quiet_NaN()) {
  char head[64], at[48], after[48];
  std::snprintf(head, sizeof head, "the time budget of %g s ended during ", deadline.seconds());
  at[0] = '\0';
  if (!std::isnan(sim_time)) std::snprintf(at, sizeof at, " at t = %.3f s", sim_time);
  std::snprintf(after, sizeof after, ", after %.3f s", deadline.elapsed());
  return BudgetError(std::string(head) + stage + at + after);
}

/// Throws the error of an expired `deadline` during `stage`: InterruptedError ("interrupted during
/// sampling, after 0.312 s"; "... during the flight at t = 10.400 s, after ...") when its stop flag
/// was set, else budgetError(deadline, stage, sim_time).
[[noreturn]] inline void throwExpired(const Deadline& deadline, const std::string& stage,
                                      double sim_time = std::numeric_limits<double>::quiet_NaN()) {
  if (deadline.stopped()) {
    char at[48], after[48];
    at[0] = '\0';
    if (!std::isnan(sim_time)) std::snprintf(at, sizeof at, " at t = %.3f s", sim_time);
    std::snprintf(after, sizeof after, ", after %.3f s", deadline.elapsed());
    throw InterruptedError("interrupted during " + stage + at + after);
  }
  throw budgetError(deadline, stage, sim_time);
}

}  // namespace symdock
