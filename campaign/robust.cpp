#include "campaign/robust.hpp"

#include "campaign/flight.hpp"
#include "campaign/montecarlo.hpp"
#include "campaign/runner.hpp"
#include "campaign/statistics.hpp"
#include "handoff/checksum.hpp"
#include "planner/collision.hpp"
#include "planner/flight_tracker.hpp"
#include "problems/deadline.hpp"
#include "problems/errors.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <boost/math/distributions/binomial.hpp>

#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

namespace symdock {

namespace {

void checkOptions(const RobustOptions& ro) {
  certificateRuns(ro.docked, ro.confidence, ro.misses);  // the ranges of docked, confidence and misses
  if (ro.sizing_runs < 16) throw UsageError(fmt::format("robust.sizing_runs: must be >= 16, got {}", ro.sizing_runs));
  if (ro.max_rounds < 1) throw UsageError(fmt::format("robust.max_rounds: must be >= 1, got {}", ro.max_rounds));
  if (ro.model_draws < 64) throw UsageError(fmt::format("robust.model_draws: must be >= 64, got {}", ro.model_draws));
  if (ro.runs > kMaxMontecarloRuns) {
    throw UsageError(fmt::format("robust.runs: must be at most {}, got {}", kMaxMontecarloRuns, ro.runs));
  }
  if (ro.runs > 0 && certificateMisses(ro.runs, ro.docked, ro.confidence) >= ro.runs) {
    throw UsageError(fmt::format("robust.runs: {} runs cannot prove docked >= {:g} at {:g} even without a miss", ro.runs,
                                 ro.docked, ro.confidence));
  }
  if (ro.jobs < 1 || ro.jobs > kMaxCampaignJobs) {
    throw UsageError(fmt::format("robust.jobs: must be in [1, {}], got {}", kMaxCampaignJobs, ro.jobs));
  }
}

}  // namespace

RobustOptions robustOptions(const DockingProblem& problem) {
  if (!problem.planning.robust) throw UsageError(fmt::format("{}: planning.robust: not given", problem.source));
  const RobustSpec& spec = *problem.planning.robust;
  RobustOptions ro;
  ro.docked = spec.docked;
  ro.confidence = spec.confidence;
  ro.seed = spec.seed;
  if (!spec.dispersions_file.empty()) {
    std::filesystem::path f(spec.dispersions_file);
    if (f.is_relative() && !problem.source.empty()) f = std::filesystem::path(problem.source).parent_path() / f;
    ro.dispersions = loadDispersions(f.string());
  } else if (!spec.dispersions_yaml.empty()) {
    try {
      ro.dispersions = parseDispersions(spec.dispersions_yaml, problem.source);
    } catch (const ProblemError& e) {
      // The fields of the inline mapping, by their path in the problem file (the mapping's own line
      // numbers are not the file's).
      std::string reason = e.reason();
      if (const auto at = reason.rfind(" (line "); at != std::string::npos) reason.erase(at);
      throw ProblemError(e.file(), "planning.robust.dispersions." + e.field(), reason);
    }
  }
  return ro;
}

std::optional<RobustOptions> robustOptionsOf(const DockingProblem& problem, const RobustRequest& request) {
  if (!request.docked && !problem.planning.robust) {
    if (request.confidence || request.dispersions || request.seed || request.jobs != 1) {
      throw UsageError("robust: a confidence, dispersions, seed or jobs need a docked rate to prove (or planning.robust "
                       "in the problem)");
    }
    return std::nullopt;
  }
  RobustOptions ro = problem.planning.robust ? robustOptions(problem) : RobustOptions{};
  if (request.docked) ro.docked = *request.docked;
  if (request.confidence) ro.confidence = *request.confidence;
  if (request.dispersions) ro.dispersions = *request.dispersions;
  if (request.seed) ro.seed = *request.seed;
  ro.jobs = request.jobs;
  checkOptions(ro);
  return ro;
}

std::size_t certificateRuns(double docked, double confidence, std::size_t misses) {
  if (!(docked >= 0.5 && docked <= 0.9999)) {
    throw UsageError(fmt::format("robust.docked: must be in [0.5, 0.9999], got {:g}", docked));
  }
  if (!(confidence >= 0.5 && confidence <= 0.9999)) {
    throw UsageError(fmt::format("robust.confidence: must be in [0.5, 0.9999], got {:g}", confidence));
  }
  if (misses > kMaxCertificateMisses) {
    throw UsageError(fmt::format("robust.misses: must be at most {}, got {}", kMaxCertificateMisses, misses));
  }
  // Grown geometrically to a size that passes, then the smallest one: the Wilson lower end of
  // n - misses of n increases with n.
  const auto passes = [&](std::size_t n) { return n > misses && wilsonInterval(n - misses, n, confidence).low >= docked; };
  std::size_t n = misses + 1;
  while (!passes(n)) n = n < 64 ? n + 1 : n + n / 64;
  while (n > misses + 1 && passes(n - 1)) --n;
  return n;
}

std::size_t certificateMisses(std::size_t runs, double docked, double confidence) {
  std::size_t k = 0;
  while (k + 1 < runs && wilsonInterval(runs - k - 1, runs, confidence).low >= docked) ++k;
  return wilsonInterval(runs - k, runs, confidence).low >= docked ? k : runs;
}

double certificateMissBudget(std::size_t runs, std::size_t misses, double pass) {
  // P(Binomial(runs, q) <= misses) decreases with q: bisection on q in (0, 1).
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-6 * lo; ++i) {
    const double q = 0.5 * (lo + hi);
    (boost::math::cdf(boost::math::binomial_distribution<double>(static_cast<double>(runs), q),
                      static_cast<double>(misses)) >= pass ? lo : hi) = q;
  }
  return lo;
}

// ---------------------------------------------------------------------------------------------
// The sensitivity model

double SlackModel::predict(const std::vector<double>& x) const {
  double y = intercept;
  for (std::size_t k = 0; k < coef.size(); ++k) y += coef[k] * (x[feature[k]] - mean[k]) / scale[k];
  return y;
}

double SlackModel::missProbability(double u, const std::vector<std::vector<double>>& draws) const {
  if (draws.empty()) throw std::invalid_argument("SlackModel::missProbability: no draws");
  double sum = 0.0;
  for (const std::vector<double>& x : draws) {
    const double m = u + predict(x);  // the flown slack's mean for this draw
    sum += sigma > 0.0 ? 0.5 * std::erfc(m / (sigma * std::sqrt(2.0))) : (m < 0.0 ? 1.0 : 0.0);
  }
  return sum / static_cast<double>(draws.size());
}

double SlackModel::slackFor(double q, const std::vector<std::vector<double>>& draws) const {
  if (!(q > 0.0 && q < 1.0)) throw std::invalid_argument("SlackModel::slackFor: q must be in (0, 1)");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const std::vector<double>& x : draws) {
    const double p = predict(x);
    lo = std::min(lo, -p);
    hi = std::max(hi, -p);
  }
  // missProbability decreases in u: ~1 at lo - 12 sigma, ~0 at hi + 12 sigma.
  const double pad = 12.0 * sigma + 1e-12 * std::max(1.0, std::abs(hi));
  lo -= pad;
  hi += pad;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (missProbability(mid, draws) <= q ? hi : lo) = mid;
  }
  return hi;
}

SlackModel fitSlackModel(const std::vector<std::vector<double>>& x, const std::vector<double>& d) {
  if (x.size() != d.size() || d.size() < 2) throw std::invalid_argument("fitSlackModel: need >= 2 samples with features");
  const std::size_t n = d.size(), p = x.front().size();
  SlackModel m;
  m.samples = n;
  double mean_d = 0.0;
  for (double v : d) mean_d += v;
  mean_d /= static_cast<double>(n);
  // The features that vary over the samples.
  for (std::size_t k = 0; k < p; ++k) {
    double mu = 0.0;
    for (const auto& xi : x) mu += xi[k];
    mu /= static_cast<double>(n);
    double var = 0.0;
    for (const auto& xi : x) var += (xi[k] - mu) * (xi[k] - mu);
    var /= static_cast<double>(n);
    if (var > 1e-30 * std::max(1.0, mu * mu)) {
      m.feature.push_back(k);
      m.mean.push_back(mu);
      m.scale.push_back(std::sqrt(var));
    }
  }
  const std::size_t f = m.feature.size();
  m.intercept = mean_d;
  double rss = 0.0;
  std::size_t dof = n - 1;
  if (f > 0 && n >= 4 * f + 20) {
    Eigen::MatrixXd Z(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(f));
    Eigen::VectorXd y(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < f; ++k) {
        Z(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = (x[i][m.feature[k]] - m.mean[k]) / m.scale[k];
      }
      y(static_cast<Eigen::Index>(i)) = d[i] - mean_d;
    }
    const Eigen::VectorXd beta = Z.colPivHouseholderQr().solve(y);
    m.coef.assign(beta.data(), beta.data() + beta.size());
    rss = (y - Z * beta).squaredNorm();
    dof = n - f - 1;
  } else {
    m.feature.clear();
    m.mean.clear();
    m.scale.clear();
    for (double v : d) rss += (v - mean_d) * (v - mean_d);
  }
  m.sigma = dof > 0 ? std::sqrt(rss / static_cast<double>(dof)) : 0.0;
  return m;
}

// ---------------------------------------------------------------------------------------------
// The robust planner

namespace {

/// A run that times out is flown again, for the model only, with this many times its plan's extra
/// time after T, to see how long its feedback needed (RunSample::late_time).
constexpr double kLateTimeHorizon = 4.0;

/// What the model keeps of a run: its draws and the deviations of its flown quantities from the
/// plan's (NaN where the run does not inform a channel).
struct RunSample {
  std::vector<double> x;
  double speed = std::numeric_limits<double>::quiet_NaN();      ///< v_n,flown - v_n,planned (on-time captures)
  double clearance = std::numeric_limits<double>::quiet_NaN();  ///< clearance flown - planned
  double late_speed = std::numeric_limits<double>::quiet_NaN(); ///< v_n,flown - the Eq. 43 speed (late captures)
  /// The pure-feedback time after T the run needed [s]: t_capture - T of a late true capture, or of
  /// the re-flight of a run that timed out (flown again with PlanUnderTest::onboard_long for the
  /// model only); +inf when even that did not capture.
  double late_time = std::numeric_limits<double>::quiet_NaN();
  double late_time_speed = 0.0;  ///< the Eq. 43 speed the run was flown with [m/s]
  bool docked = false;
  TrackerFlight flight;
};

/// A plan under test: its trajectory, the onboard plan it flies, and its planned quantities.
struct PlanUnderTest {
  const Trajectory* trajectory = nullptr;
  FlightPlanData onboard;
  FlightPlanData onboard_long;  ///< the same plan with kLateTimeHorizon times its extra time (timed-out runs' re-flights)
  double v_n = 0.0, clearance = 0.0;
};

/// Flies runs [first, first + count) of `plan` on `jobs` threads (each run a function of its index).
std::vector<RunSample> flyRuns(const DockingProblem& problem, const RobustOptions& ro, const PlanUnderTest& plan,
                               std::size_t first, std::size_t count, const Deadline& deadline) {
  std::vector<RunSample> out(count);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count || failed.load()) return;
      try {
        if (deadline.expired()) throwExpired(deadline, "the robust certificate's flights");
        Draw d = drawRun(problem, ro.dispersions, ro.seed, first + i);
        RunSample& s = out[i];
        s.flight = flyTracker(d.problem, plan.onboard, *plan.trajectory, d.simulator);
        s.x = std::move(d.x);
        s.docked = s.flight.docked;
        if (s.flight.on_time && s.flight.true_captured) s.speed = s.flight.v.normal_speed - plan.v_n;
        if (!s.flight.on_time && s.flight.true_captured) s.late_speed = s.flight.v.normal_speed - plan.onboard.speed;
        const double T = plan.trajectory->duration();
        s.late_time_speed = plan.onboard.speed;
        if (!s.flight.on_time && s.flight.true_captured) {
          s.late_time = s.flight.v.time - T;
        } else if (!s.flight.captured && s.flight.v.status == DockingStatus::Timeout) {
          const TrackerFlight again = flyTracker(d.problem, plan.onboard_long, *plan.trajectory, d.simulator);
          s.late_time = again.true_captured ? again.v.time - T : std::numeric_limits<double>::infinity();
        }
        if (std::isfinite(s.flight.v.min_clearance)) s.clearance = s.flight.v.min_clearance - plan.clearance;
        s.flight.v.t.clear();  // the traces are not kept
        s.flight.v.end_a.clear();
        s.flight.v.base_attitude.clear();
        s.flight.v.tracker_log.clear();
        s.flight.v.sample_t.clear();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
    }
  };
  const int threads = std::max(1, std::min<int>(ro.jobs, static_cast<int>(std::max<std::size_t>(count, 1))));
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}


}  // namespace

namespace {

/// The current plan's slack on each channel (docs/physics.md §14.2) and what bounds the margins.
struct PlanSlack {
  double speed_hi = 0.0;   ///< v_max - v_n,plan
  double speed_lo = 0.0;   ///< v_n,plan - v_min
  double clearance = 0.0;  ///< the plan's min clearance
  double late = 0.0;       ///< v_max - the onboard Eq. 43 speed
  /// The slack the plan options guarantee without robust margins: a plan with margin m keeps at
  /// least base + m on its channel (its realised slack may be larger: window and clearance re-plans).
  double base_hi = 0.0, base_lo = 0.0, base_clearance = 0.0;
  bool signed_speed = false, has_pairs = false;
  double v_max = 0.0;
  double min_feedback_speed = 0.0;  ///< the Eq. 43 speed stays above the window's lower side plus its margin
  double default_speed = 0.0;       ///< the Eq. 43 speed without a margin (control.speed V_e)
  double extra_time = 0.0;          ///< the current plan's pure-feedback time after T [s]
};

struct Sizing {
  RobustMargins margins;
  double predicted = 0.0;  ///< the model's miss probability of the new margins
};

/// The deviation exceeded by at most a `tail` fraction of `pool_size` runs, as a slack: the
/// empirical floor of every channel (docs/physics.md §14.3).
double seenSlack(std::vector<double> d, std::size_t pool_size, double tail) {
  const std::size_t k = std::min(d.size(), static_cast<std::size_t>(tail * static_cast<double>(pool_size)) + 1);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k - 1), d.end());
  return -d[k - 1];
}

/// The feedback-time channel (docs/physics.md §14.2): a late capture needs holds of Eq. 43 feedback
/// after T, and a plan whose extra time is shorter times out. The time a run needed is scaled up by
/// the ratio of the speed it was flown with to the next plan's (m.feedback_speed, set by the late
/// speed channel before this one), since a slower feedback covers the same distance in more holds.
/// The channel costs no plan time, so it is sized for 1e-3 of the budget rather than a share of
/// it, never below the empirical floor, and it never shortens the current extra time. Adds its
/// miss probability to `predicted`.
void sizeFeedbackTime(const std::vector<RunSample>& pool, const std::vector<std::vector<double>>& draws,
                      const PlanSlack& now, double budget, double tail, RobustMargins& m, double& predicted) {
  const double v_next = m.feedback_speed > 0.0 ? m.feedback_speed : now.default_speed;
  std::vector<std::vector<double>> xs;
  std::vector<double> d;
  for (const RunSample& s : pool) {
    if (!std::isfinite(s.late_time)) continue;  // on time (NaN), or not captured even with the long horizon (inf)
    xs.push_back(s.x);
    d.push_back(-s.late_time * std::max(1.0, s.late_time_speed / v_next));
  }
  if (d.size() < 2) return;
  const double weight = static_cast<double>(d.size()) / static_cast<double>(pool.size());
  const SlackModel model = fitSlackModel(xs, d);
  const double q = 1e-3 * budget / weight;
  double u = std::max(q < 1.0 ? model.slackFor(q, draws) : 0.0, seenSlack(d, pool.size(), tail));
  u = std::min(u, kMaxRobustExtraTime);
  if (u > now.extra_time) m.extra_time = u;
  predicted += weight * model.missProbability(std::max(u, now.extra_time), draws);
}

/// The margins of the next round (file comment, step 3): one SlackModel per channel over the pool;
/// a channel whose miss probability is already below 1e-3 of the budget keeps its margin, the others
/// share the rest equally. A channel whose slack u_plan is below the slack u it needs gets the margin
/// u - base (PlanSlack::base_*), so that the next plan keeps u even when this plan's slack came from
/// a re-plan rather than from a margin. Late captures are weighted by their
/// share of the runs, and their channel lowers the Eq. 43 speed.
Sizing sizeMargins(const std::vector<RunSample>& pool, const std::vector<std::vector<double>>& draws, const PlanSlack& now,
                   RobustMargins m, double budget, double tail) {
  std::vector<std::vector<double>> xs_speed, xs_clear, xs_late;
  std::vector<double> d_hi, d_lo, d_clear, d_late;
  for (const RunSample& s : pool) {
    if (std::isfinite(s.speed)) {
      xs_speed.push_back(s.x);
      d_hi.push_back(-s.speed);
      d_lo.push_back(s.speed);
    }
    if (now.has_pairs && std::isfinite(s.clearance)) {
      xs_clear.push_back(s.x);
      d_clear.push_back(s.clearance);
    }
    if (std::isfinite(s.late_speed)) {
      xs_late.push_back(s.x);
      d_late.push_back(-s.late_speed);
    }
  }
  enum class Kind { Hi, Lo, Clearance, Late };
  struct Channel {
    Kind kind;
    SlackModel model;
    double u_plan = 0.0, weight = 1.0;
    double u_seen = 0.0;  ///< the slack that covers all but the `tail` fraction of the pool's runs
    double miss(double u, const std::vector<std::vector<double>>& x) const { return weight * model.missProbability(u, x); }
  };
  // The empirical floor (docs/physics.md §14.3): no plan gets less slack than the deviation
  // exceeded by at most a `tail` fraction of the runs seen, where the flights' tail is heavier than
  // the linear model's.
  const auto seen = [&](const std::vector<double>& d) { return seenSlack(d, pool.size(), tail); };
  std::vector<Channel> ch;
  const auto add = [&](Kind kind, const std::vector<std::vector<double>>& x, const std::vector<double>& d, double u_plan,
                       double weight) { ch.push_back({kind, fitSlackModel(x, d), u_plan, weight, seen(d)}); };
  if (d_hi.size() >= 2) add(Kind::Hi, xs_speed, d_hi, now.speed_hi, 1.0);
  if (now.signed_speed && d_lo.size() >= 2) add(Kind::Lo, xs_speed, d_lo, now.speed_lo, 1.0);
  if (d_clear.size() >= 2) add(Kind::Clearance, xs_clear, d_clear, now.clearance, 1.0);
  if (d_late.size() >= 2) {
    add(Kind::Late, xs_late, d_late, now.late, static_cast<double>(d_late.size()) / static_cast<double>(pool.size()));
  }
  double negligible = 0.0;
  std::vector<const Channel*> open;
  for (const Channel& c : ch) {
    const double p = c.miss(c.u_plan, draws);
    if (p <= 1e-3 * budget && c.u_plan >= c.u_seen) {
      negligible += p;
    } else {
      open.push_back(&c);
    }
  }
  Sizing out;
  out.predicted = negligible;
  for (const Channel* c : open) {
    const double share = (budget - negligible) / static_cast<double>(open.size()) / c->weight;
    const double u =
        std::max({share < 1.0 ? c->model.slackFor(share, draws) : c->u_plan, c->u_seen, c->u_plan});
    out.predicted += c->miss(u, draws);
    const double lack = u - c->u_plan;
    // The margin that keeps u on a channel whose options guarantee `base` (never less than the
    // lack added to the current margin).
    const auto raise = [&](double& margin, double base) {
      if (lack > 0.0) margin = std::max(margin + lack, u - base);
    };
    switch (c->kind) {
      case Kind::Hi: raise(m.speed_hi, now.base_hi); break;
      case Kind::Lo: raise(m.speed_lo, now.base_lo); break;
      case Kind::Clearance: raise(m.clearance, now.base_clearance); break;
      case Kind::Late: {
        const double cap = now.v_max - u;
        if (lack > 0.0 && cap > now.min_feedback_speed) m.feedback_speed = cap;
        break;
      }
    }
  }
  sizeFeedbackTime(pool, draws, now, budget, tail, m, out.predicted);
  out.margins = m;
  return out;
}

}  // namespace

namespace {

/// A certificate campaign's runs, counted (file comment, step 4).
RobustRound tally(const std::vector<RunSample>& runs, const DockingProblem& problem, double confidence) {
  RobustRound rr;
  rr.runs = runs.size();
  for (const RunSample& s : runs) {
    rr.docked_runs += s.docked;
    s.flight.countFailure(rr.failures, problem);
  }
  rr.wilson_low = wilsonInterval(rr.docked_runs, rr.runs, confidence).low;
  return rr;
}

/// The certificate's campaign fields become those of its latest round.
void adopt(RobustCertificate& cert, const RobustRound& rr) {
  cert.rounds.push_back(rr);
  cert.runs = rr.runs;
  cert.docked_runs = rr.docked_runs;
  cert.wilson_low = rr.wilson_low;
  cert.first_run = rr.first_run;
  cert.margins = rr.margins;
  cert.duration = rr.duration;
}

/// The progress line of a finished round.
std::string roundLine(int round, const RobustRound& rr, double cost_percent, const RobustOptions& ro) {
  const RobustFailures& fl = rr.failures;
  return fmt::format("robust: round {}: T = {:.4f} s (+{:.2f} %), docked {} of {} certificate runs, Wilson {:g} % lower "
                     "end {:.5f} (required {:g}){}",
                     round + 1, rr.duration, cost_percent, rr.docked_runs, rr.runs, 100.0 * ro.confidence, rr.wilson_low,
                     ro.docked,
                     fl.total() == 0 ? std::string()
                                     : fmt::format("; not docked: {} not captured, {} captured on the sensed positions "
                                                   "only, {} clearance, {} above and {} below the window",
                                                   fl.not_captured, fl.false_capture, fl.clearance, fl.speed_above,
                                                   fl.speed_below));
}

}  // namespace

PlanResult planRobust(const DockingProblem& problem, const PlanOptions& options, const RobustOptions& ro) {
  checkOptions(ro);
  const auto t0 = std::chrono::steady_clock::now();
  const Deadline deadline(options.max_seconds, options.stop);  // inf: no budget; the stop flag: Ctrl-C
  const std::size_t n_cert = ro.runs > 0 ? ro.runs : certificateRuns(ro.docked, ro.confidence, ro.misses);
  const auto report = [&options](const std::string& line) {
    if (options.on_stage) options.on_stage(3, line);
  };
  RobustCertificate cert;
  cert.docked = ro.docked;
  cert.confidence = ro.confidence;
  cert.seed = ro.seed;
  cert.dispersions_json = dispersionsJson(ro.dispersions).dump();
  cert.dispersions_sha256 = sha256Hex(cert.dispersions_json);

  // The validation options a plan with margins `m` is flown with: the onboard plan's Eq. 43 speed
  // after T, and that speed (the problem's V_e unless the margins lower it).
  const auto validationWith = [&](const RobustMargins& m) {
    ValidationOptions vo = options.validation;
    if (m.feedback_speed > 0.0) vo.feedback_speed = m.feedback_speed;
    if (m.extra_time > 0.0) vo.extra_time = m.extra_time;
    return vo;
  };
  const auto feedbackSpeed = [&](const RobustMargins& m) {
    return m.feedback_speed > 0.0 ? m.feedback_speed : problem.control.speed;
  };
  // Every plan of the robust planner shares one budget (PlanOptions::max_seconds). The resolved-rate
  // comparison depends on the problem alone, not on the plan: the nominal plan flies it and the
  // re-plans reuse it.
  std::optional<ResolvedRateComparison> comparison, comparison_limited;
  bool compared = false;
  // The bound depends on the problem and the bound options alone (not on the margins): the nominal
  // plan proves it and the re-plans reuse it (PlanOptions::known_bound).
  std::optional<DockingTimeBound> proved;
  const auto planWith = [&](const RobustMargins& m) {
    PlanOptions po = options;
    if (proved) po.known_bound = &*proved;
    po.validation = validationWith(m);
    po.speed_margin_lo += m.speed_lo;
    po.speed_margin_hi += m.speed_hi;
    po.clearance_margin += m.clearance;
    if (deadline.limited()) {
      if (deadline.expired()) throwExpired(deadline, "the robust planner's plans");
      po.max_seconds = deadline.remaining();
    }
    const bool first = !compared;
    if (!first) po.compare_resolved_rate = false;
    PlanResult r = plan(problem, po);
    if (!proved && r.bound) proved = r.bound;
    if (first) {
      compared = true;
      comparison = r.resolved_rate;
      comparison_limited = r.resolved_rate_limited;
    } else {
      r.resolved_rate = comparison;
      r.resolved_rate_limited = comparison_limited;
    }
    return r;
  };
  PlanResult current = planWith({});
  if (current.status != PlanStatus::Planned) return current;  // the nominal plan's own failure
  cert.nominal_duration = current.optimization->trajectory.duration();

  // The margin channels (docs/physics.md §14.2) and the margins the plan options already carry.
  const TargetSpec& tg = problem.target;
  const double width = tg.capture_speed_max - tg.capture_speed_min;
  const bool signed_speed = tg.docking_axis.has_value() || tg.capture_speed_min > 0.0;
  const bool has_pairs = CollisionModel(problem).numPairs() > 0;
  const double base_hi = options.window_margin * width + options.speed_margin_hi;
  const double base_lo = (signed_speed ? options.window_margin * width : 0.0) + options.speed_margin_lo;
  const double default_extra_time = feedbackTimeAfterT(options.validation, problem.control.sampling_time);
  const auto slackNow = [&](const PlanResult& r, const RobustMargins& m) {
    PlanSlack now;
    now.speed_hi = tg.capture_speed_max - r.optimization->contact.normal_speed;
    now.speed_lo = r.optimization->contact.normal_speed - tg.capture_speed_min;
    now.clearance = r.optimization->min_clearance;
    now.v_max = tg.capture_speed_max;
    now.late = tg.capture_speed_max - feedbackSpeed(m);
    now.signed_speed = signed_speed;
    now.has_pairs = has_pairs;
    now.min_feedback_speed = tg.capture_speed_min + base_lo + m.speed_lo;
    now.default_speed = problem.control.speed;
    now.extra_time = m.extra_time > 0.0 ? m.extra_time : default_extra_time;
    now.base_hi = base_hi;
    now.base_lo = base_lo;
    now.base_clearance = problem.planning.clearance + options.clearance_margin;
    return now;
  };

  std::vector<std::vector<double>> draws(ro.model_draws);
  for (std::size_t j = 0; j < ro.model_draws; ++j) {
    draws[j] = drawRun(problem, ro.dispersions, ro.seed, kRobustModelDrawOffset + j).x;
  }
  const auto underTest = [&](const PlanResult& r, const RobustMargins& m) {
    PlanUnderTest u;
    u.trajectory = &r.optimization->trajectory;
    u.onboard = makeFlightPlanData(problem, r.optimization->trajectory, validationWith(m));
    ValidationOptions longer = validationWith(m);
    longer.extra_time = std::min(kLateTimeHorizon * u.onboard.extra_time, kMaxRobustExtraTime);
    u.onboard_long = makeFlightPlanData(problem, r.optimization->trajectory, longer);
    u.v_n = r.optimization->contact.normal_speed;
    u.clearance = r.optimization->min_clearance;
    return u;
  };
  const auto finish = [&](PlanResult r, PlanStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    cert.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.robust = cert;
    r.total_time = cert.time;
    report(r.message);
    return r;
  };

  std::vector<RunSample> pool = flyRuns(problem, ro, underTest(current, RobustMargins{}), 0, ro.sizing_runs, deadline);
  cert.sizing_runs = ro.sizing_runs;
  {
    std::size_t docked = 0;
    for (const RunSample& s : pool) docked += s.docked;
    report(fmt::format("robust: the nominal plan (T = {:.4f} s) docked {} of {} sizing runs", cert.nominal_duration, docked,
                       pool.size()));
  }
  std::size_t next_run = ro.sizing_runs;
  // The model's miss probability of a round: the per-run miss rate at which the certificate
  // campaign passes with probability kCertificatePass (docs/physics.md §14.3).
  const std::size_t allowed = certificateMisses(n_cert, ro.docked, ro.confidence);
  double budget = certificateMissBudget(n_cert, allowed, kCertificatePass);
  RobustMargins m_cur;
  for (int round = 0; round < ro.max_rounds; ++round) {
    // One sensitivity model per channel, over every run so far; each channel gets an equal share
    // of the round's failure budget.
    const Sizing sz = sizeMargins(pool, draws, slackNow(current, m_cur), m_cur, budget, 0.25 * (1.0 - ro.docked));
    const RobustMargins m = sz.margins;
    const double predicted = sz.predicted;
    if (base_lo + m.speed_lo + base_hi + m.speed_hi >= width) {
      return finish(std::move(current), PlanStatus::NotCertified,
                    fmt::format("not certified: the speed margins the dispersions need ({:.3f} and {:.3f} mm/s below and "
                                "above) close the capture window [{:g}, {:g}] mm/s",
                                1e3 * (base_lo + m.speed_lo), 1e3 * (base_hi + m.speed_hi), 1e3 * tg.capture_speed_min,
                                1e3 * tg.capture_speed_max));
    }
    if (!(m == m_cur)) {
      report(fmt::format("robust: round {}: re-planning with speed margins {:.4f} / {:.4f} mm/s, clearance margin {:.4f} mm, "
                         "feedback speed after T {:.4f} mm/s for {:.2f} s (predicted miss probability {:.2g})",
                         round + 1, 1e3 * m.speed_lo, 1e3 * m.speed_hi, 1e3 * m.clearance,
                         1e3 * feedbackSpeed(m), m.extra_time > 0.0 ? m.extra_time : default_extra_time, predicted));
      PlanResult next = planWith(m);
      if (next.status != PlanStatus::Planned) {
        cert.margins = m;
        return finish(std::move(next), PlanStatus::NotCertified,
                      fmt::format("not certified: the plan with the margins the dispersions need failed ({}): {}",
                                  toString(next.status), next.message));
      }
      current = std::move(next);
      m_cur = m;
    }
    // The certificate campaign: fresh runs, drawn after the margins were chosen.
    const std::vector<RunSample> runs =
        flyRuns(problem, ro, underTest(current, m_cur), next_run, n_cert, deadline);
    RobustRound rr = tally(runs, problem, ro.confidence);
    rr.margins = m_cur;
    rr.duration = current.optimization->trajectory.duration();
    rr.first_run = next_run;
    rr.predicted_failure = predicted;
    next_run += n_cert;
    adopt(cert, rr);
    report(roundLine(round, rr, cert.costPercent(), ro));
    if (rr.wilson_low >= ro.docked) {
      cert.certified = true;
      return finish(std::move(current), PlanStatus::Planned,
                    fmt::format("planned, validated and certified: docked {} of {} dispersed runs, Wilson {:g} % lower end "
                                "{:.5f} >= {:g}",
                                rr.docked_runs, rr.runs, 100.0 * ro.confidence, rr.wilson_low, ro.docked));
    }
    pool.insert(pool.end(), runs.begin(), runs.end());
    budget /= 4.0;
  }
  return finish(std::move(current), PlanStatus::NotCertified,
                fmt::format("not certified after {} round(s): the last plan docked {} of {} runs, Wilson {:g} % lower end "
                            "{:.5f} < {:g}",
                            ro.max_rounds, cert.docked_runs, cert.runs, 100.0 * ro.confidence, cert.wilson_low, ro.docked));
}

}  // namespace symdock
