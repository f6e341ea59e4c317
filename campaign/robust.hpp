// symdock campaign — robust plans: the fastest (time objective) or gentlest (impact objective) plan
// whose docked rate under a problem's dispersions is PROVEN by a campaign of the onboard tracker on
// dispersed true chains (docs/physics.md §14).
//
// The planner (planRobust):
//   1. plans the nominal problem (plan(), no margins); a nominal plan that fails keeps its status;
//   2. flies `sizing_runs` dispersed runs [0, sizing_runs) of the nominal plan and fits, per margin
//      channel (the contact speed against the window's upper side, against its lower side when the
//      window has one, the clearance when the problem has collision pairs, the contact speed of
//      the late captures, which arrive by the Eq. 43 feedback after T, and the feedback time after
//      T those captures need), a sensitivity model of the flown quantity's deviation from the
//      planned one: linear in the run's scatter draws (Draw::x) plus a Gaussian residual (SlackModel);
//   3. sizes each channel's margin so that the model's probability of a miss, integrated over
//      `model_draws` fresh draws of the dispersions, is at most its share of the failure budget
//      certificateMissBudget (the certificate then passes with probability kCertificatePass), and never below the
//      deviation that at most (1 - docked) / 4 of the runs seen exceeded; then re-plans with those
//      margins (PlanOptions::speed_margin_lo / _hi, clearance_margin, and the onboard plan's Eq. 43
//      speed ValidationOptions::feedback_speed and time ValidationOptions::extra_time for the late
//      captures);
//   4. flies the certificate campaign: `runs` fresh runs of the same seed (by default
//      certificateRuns(docked, confidence, misses)), after every run used so far. The plan is
//      certified when the lower end of the two-sided Wilson interval of its docked
//      rate at `confidence` is at least `docked`; the margins were chosen before those runs were
//      drawn, so the proof is not biased by the choice;
//   5. otherwise the certificate's runs join the model's data, the failure budget is quartered, and
//      steps 3-4 repeat, at most max_rounds rounds in all. A plan that is still not certified is
//      returned with PlanStatus::NotCertified (kExitNotCertified) and its certificate says how close
//      it came; so is a problem whose margins would close the capture window, or whose re-plan fails.
// Docked, for every run: TrackerFlight::docked (campaign/flight.hpp), the onboard tracker flying
// makeFlightPlanData of the PLANNED (nominal) problem, which is what `export --format flight-c`
// ships, in the dispersed truth.
// Determinism: every run is drawRun(problem, dispersions, seed, r) and the model's draws are runs
// r >= kRobustModelDrawOffset of the same seed, so the result is a function of the problem, the
// options and the seed (any `jobs`), under plan()'s determinism condition (plan.hpp).
#pragma once

#include "campaign/dispersions.hpp"
#include "planner/plan.hpp"
#include "planner/robust_certificate.hpp"
#include "problems/problem.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace symdock {

/// The runs of the model's fresh draws start at this index of the certificate's seed (far beyond any
/// campaign's runs).
inline constexpr std::uint64_t kRobustModelDrawOffset = std::uint64_t{1} << 48;

struct RobustOptions {
  double docked = 0.997;      ///< P, in [0.5, 0.9999]
  double confidence = 0.95;   ///< of the two-sided Wilson interval, in [0.5, 0.9999]
  Dispersions dispersions;    ///< the defaults, or loadDispersions / the problem's planning.robust
  std::uint64_t seed = 1;     ///< of every run's draws
  std::size_t runs = 0;       ///< the certificate campaign's runs; 0: certificateRuns(docked, confidence, misses)
  std::size_t misses = 2;     ///< the default campaign's size allows this many misses (<= kMaxCertificateMisses)
  std::size_t sizing_runs = 512;   ///< runs of the nominal plan that size the first margins (>= 16)
  int max_rounds = 3;              ///< certificate campaigns at most (>= 1)
  std::size_t model_draws = 4096;  ///< fresh draws the model's miss probability is integrated over (>= 64)
  int jobs = 1;                    ///< threads of the campaigns, in [1, kMaxCampaignJobs]
};

/// The robust options of a problem's planning.robust (docked, confidence, seed, and the dispersions:
/// inline, or the named file relative to the problem file's folder; the defaults without either).
/// Throws UsageError without planning.robust, ProblemError naming
/// planning.robust.dispersions.<field> (inline) or the dispersion file and its field.
RobustOptions robustOptions(const DockingProblem& problem);

/// What a front end asks of the robust planner (`plan --robust P --confidence C --dispersions F
/// --robust-seed S --jobs J`, symdock.plan(robust=, confidence=, dispersions=, robust_seed=, jobs=)).
struct RobustRequest {
  std::optional<double> docked;           ///< P; none: the problem's planning.robust, if any
  std::optional<double> confidence;
  std::optional<Dispersions> dispersions;
  std::optional<std::uint64_t> seed;
  int jobs = 1;
};

/// The robust options of a request for `problem`: the problem's planning.robust (robustOptions)
/// overridden by the request's fields; none for a nominal plan (no docked rate asked and no
/// planning.robust). Throws UsageError for robust fields without a docked rate to prove, or values
/// outside RobustOptions' ranges (checked before any work), ProblemError for the problem's
/// dispersions.
std::optional<RobustOptions> robustOptionsOf(const DockingProblem& problem, const RobustRequest& request);

/// The most misses a certificate's default size may allow.
inline constexpr std::size_t kMaxCertificateMisses = 100;
/// The probability with which a certificate campaign of a plan whose runs miss at the model's
/// budget passes (docs/physics.md §14.3).
inline constexpr double kCertificatePass = 0.9;

/// The smallest n for which n - misses docked runs of n give a Wilson lower end >= docked at
/// `confidence` (0.997 at 0.95: 1,277 without a miss, 2,427 with two). Throws UsageError outside
/// RobustOptions' ranges.
std::size_t certificateRuns(double docked, double confidence, std::size_t misses = 0);
/// The most misses a campaign of `runs` runs may have and still prove docked at `confidence`
/// (`runs` when even none would not).
std::size_t certificateMisses(std::size_t runs, double docked, double confidence);
/// The per-run miss probability q at which `runs` runs have at most `misses` misses with
/// probability `pass` (q to 1e-6 relative; 1 - pass^(1/runs) for no miss).
double certificateMissBudget(std::size_t runs, std::size_t misses, double pass);

/// The sensitivity model of one margin channel (docs/physics.md §14.2): the deviation d of a flown
/// quantity from the planned one, d = intercept + coef . z(x) + e, z the standardised scatter draws,
/// e ~ N(0, sigma^2). Linear when the fit has at least 4 samples per feature (plus 20), otherwise
/// intercept and sigma only (a Gaussian: heavier-tailed than the truncated scatters, so conservative).
struct SlackModel {
  double intercept = 0.0;
  std::vector<double> coef;          ///< per kept feature (empty: the Gaussian model)
  std::vector<std::size_t> feature;  ///< index into Draw::x of each kept feature
  std::vector<double> mean, scale;   ///< standardisation of each kept feature
  double sigma = 0.0;                ///< residual standard deviation (unbiased)
  std::size_t samples = 0;
  /// intercept + coef . z(x).
  double predict(const std::vector<double>& x) const;
  /// P(u + d < 0) averaged over `draws` (feature vectors of fresh runs): the probability that a plan
  /// with planned slack u misses.
  double missProbability(double u, const std::vector<std::vector<double>>& draws) const;
  /// The smallest planned slack u with missProbability(u) <= q (bisection; q in (0, 1)).
  double slackFor(double q, const std::vector<std::vector<double>>& draws) const;
};

/// Fits a SlackModel to deviations d[i] of runs with scatter draws x[i] (x and d of one size >= 2).
SlackModel fitSlackModel(const std::vector<std::vector<double>>& x, const std::vector<double>& d);

/// The robust planner (file comment). `options` are the nominal plan's (its objective, sampling,
/// validation drive, budget: max_seconds bounds the whole robust planner, BudgetError when it ends
/// first). The result is the robust plan's PlanResult with `robust` set: status Planned only when
/// certified. Throws UsageError for options outside their ranges.
PlanResult planRobust(const DockingProblem& problem, const PlanOptions& options, const RobustOptions& robust);

}  // namespace symdock
