// campaign/robust.hpp: the certificate's logic on cases with known answers (docs/physics.md §14):
// the certificate size against the Wilson interval's closed form, the sensitivity model against a
// synthetic linear law and the normal distribution, a zero dispersion that needs no margin, a
// dispersion that cannot be met refused, the robust Table 1 plan certified and confirmed by an
// independent campaign of 10,000 runs with another seed, determinism over threads, and the problem
// file's planning.robust.
#include "campaign/flight.hpp"
#include "campaign/montecarlo.hpp"
#include "handoff/checksum.hpp"
#include "handoff/plan_directory.hpp"
#include "campaign/robust.hpp"
#include "campaign/statistics.hpp"
#include "planner/flight_tracker.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace symdock;

namespace {

DockingProblem table1() { return loadProblem(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml"); }

PlanOptions quiet() {
  PlanOptions po;
  po.compare_resolved_rate = false;
  return po;
}

Dispersions noDispersions() {
  Dispersions d;
  d.mass = d.inertia = d.com = d.initial_joints_deg = d.target_velocity = Scatter{};
  d.sampling_time = d.servo_gain = d.torque_limit = d.encoder_bias_deg = d.sampling_jitter = Scatter{};
  d.sensor_noise = 0.0;
  return d;
}

}  // namespace

TEST(RobustCertificate, RunsFollowTheWilsonLowerEndOfAllDocked) {
  // n of n docked: the Wilson lower end is n / (n + z^2); z = 1.959964 at 95 %.
  const double z2 = 1.959963984540054 * 1.959963984540054;
  for (const double P : {0.9, 0.99, 0.997, 0.999}) {
    const std::size_t n = certificateRuns(P, 0.95);
    EXPECT_GE(wilsonInterval(n, n, 0.95).low, P);
    EXPECT_LT(wilsonInterval(n - 1, n - 1, 0.95).low, P);
    EXPECT_NEAR(static_cast<double>(n), std::ceil(P * z2 / (1.0 - P)), 1.0) << P;
  }
  EXPECT_EQ(certificateRuns(0.997, 0.95), 1277u);  // "about 1,280 runs"
  EXPECT_THROW(certificateRuns(1.0, 0.95), UsageError);
  EXPECT_THROW(certificateRuns(0.997, 0.3), UsageError);
  EXPECT_THROW(certificateRuns(0.997, 0.95, kMaxCertificateMisses + 1), UsageError);
}

TEST(RobustCertificate, ASizeThatAllowsMissesAndItsMissBudget) {
  for (const std::size_t k : {0u, 1u, 2u, 5u}) {
    const std::size_t n = certificateRuns(0.997, 0.95, k);
    EXPECT_GE(wilsonInterval(n - k, n, 0.95).low, 0.997) << k;
    EXPECT_LT(wilsonInterval(n - 1 - k, n - 1, 0.95).low, 0.997) << k;
    EXPECT_EQ(certificateMisses(n, 0.997, 0.95), k);
  }
  EXPECT_EQ(certificateRuns(0.997, 0.95, 2), 2427u);
  EXPECT_EQ(certificateMisses(200, 0.997, 0.95), 200u);  // 200 of 200 prove only 0.981
  // No miss: (1 - q)^n = pass. One miss: (1 - q)^n + n q (1 - q)^(n - 1) = pass.
  const double q0 = certificateMissBudget(1277, 0, 0.9);
  EXPECT_NEAR(q0, 1.0 - std::pow(0.9, 1.0 / 1277.0), 1e-3 * q0);
  const double q1 = certificateMissBudget(1885, 1, 0.9), n1 = 1885.0;
  EXPECT_NEAR(std::pow(1.0 - q1, n1) + n1 * q1 * std::pow(1.0 - q1, n1 - 1.0), 0.9, 2e-4);
  EXPECT_GT(certificateMissBudget(2427, 2, 0.9), 5.0 * q0);  // two misses allowed: a budget 5.5 times larger
  RobustOptions ro;
  ro.runs = 200;  // cannot prove 0.997 even without a miss: refused before any work
  EXPECT_THROW(planRobust(table1(), quiet(), ro), UsageError);
}

TEST(RobustSlackModel, RecoversALinearLawAndItsResidual) {
  boost::random::mt19937_64 eng(7);
  boost::random::normal_distribution<double> n01(0.0, 1.0);
  boost::random::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<double>> x;
  std::vector<double> d;
  for (int i = 0; i < 2000; ++i) {
    const std::vector<double> xi = {u(eng), u(eng), 0.0, u(eng)};  // a constant feature is dropped
    x.push_back(xi);
    d.push_back(1.0 + 2.0 * xi[0] - 0.5 * xi[1] + 0.1 * n01(eng));
  }
  const SlackModel m = fitSlackModel(x, d);
  ASSERT_EQ(m.feature.size(), 3u);
  EXPECT_NEAR(m.sigma, 0.1, 0.005);
  EXPECT_NEAR(m.predict({0.5, -0.5, 0.0, 0.3}), 1.0 + 1.0 + 0.25, 0.02);
  EXPECT_NEAR(m.predict({0.0, 0.0, 0.0, -1.0}), 1.0, 0.02);
}

TEST(RobustSlackModel, GaussianMissProbabilityAndItsInverse) {
  // Fewer samples than the linear model needs: intercept and sigma only, d ~ N(mu, s^2).
  std::vector<std::vector<double>> x;
  std::vector<double> d;
  boost::random::mt19937_64 eng(11);
  boost::random::normal_distribution<double> n(0.3, 0.2);
  for (int i = 0; i < 40; ++i) {
    x.push_back(std::vector<double>(30, static_cast<double>(i)));
    d.push_back(n(eng));
  }
  const SlackModel m = fitSlackModel(x, d);
  ASSERT_TRUE(m.coef.empty());
  const std::vector<std::vector<double>> draws(64, std::vector<double>(30, 0.0));
  for (const double uu : {-0.5, 0.0, 0.4}) {
    const double expect = 0.5 * std::erfc((uu + m.intercept) / (m.sigma * std::sqrt(2.0)));
    EXPECT_NEAR(m.missProbability(uu, draws), expect, 1e-12);
  }
  for (const double q : {0.1, 1e-3, 1e-5}) {
    const double uq = m.slackFor(q, draws);
    EXPECT_NEAR(m.missProbability(uq, draws) / q, 1.0, 1e-6) << q;
  }
}

TEST(RobustPlan, AZeroDispersionNeedsNoMargin) {
  RobustOptions ro;
  ro.docked = 0.9;  // 64 of 64: a Wilson lower end of 0.943
  ro.dispersions = noDispersions();
  ro.runs = 64;
  ro.sizing_runs = 32;
  ro.model_draws = 64;
  const PlanResult r = planRobust(table1(), quiet(), ro);
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  ASSERT_TRUE(r.robust);
  const RobustCertificate& c = *r.robust;
  EXPECT_TRUE(c.certified);
  EXPECT_EQ(c.margins, RobustMargins{});
  EXPECT_EQ(c.docked_runs, c.runs);
  EXPECT_EQ(c.runs, 64u);
  EXPECT_EQ(c.rounds.size(), 1u);
  EXPECT_EQ(c.duration, c.nominal_duration);
  EXPECT_EQ(c.first_run, 32u);  // after the sizing runs
  EXPECT_NEAR(c.wilson_low, 64.0 / (64.0 + 1.959963984540054 * 1.959963984540054), 1e-9);
}

TEST(RobustPlan, AFeedbackTimeTooShortForTheLateCapturesIsLengthened) {
  // fold_four_link's dispersed runs arrive late about one in five times and need holds of Eq. 43
  // feedback after T. With one hold (dT = 0.4 s) after T, the nominal plan times out in those that
  // need more; the feedback-time channel lengthens the onboard plan's extra time instead, at no
  // cost in T from it, and what flies in the certificate is that time.
  const DockingProblem p = loadProblem(SYMDOCK_PROBLEMS_DIR "/fold_four_link.yaml");
  PlanOptions po = quiet();
  po.validation.extra_time = 0.4;
  RobustOptions ro;
  ro.docked = 0.95;
  ro.runs = 300;
  ro.sizing_runs = 160;
  ro.model_draws = 256;
  const PlanResult r = planRobust(p, po, ro);
  ASSERT_TRUE(r.robust);
  const RobustCertificate& c = *r.robust;
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  EXPECT_GT(c.margins.extra_time, 0.4);
  EXPECT_LE(c.margins.extra_time, kMaxRobustExtraTime);
  EXPECT_EQ(c.rounds.back().failures.not_captured, 0u);
  // The onboard plan of the certificate carries it (what an export ships).
  ValidationOptions vo = po.validation;
  vo.extra_time = c.margins.extra_time;
  if (c.margins.feedback_speed > 0.0) vo.feedback_speed = c.margins.feedback_speed;
  EXPECT_EQ(makeFlightPlanData(p, r.optimization->trajectory, vo).extra_time, c.margins.extra_time);
  // The nominal plan with its one hold misses some of the same runs as time-outs.
  RobustFailures nominal;
  const PlanResult n = plan(p, po);
  ASSERT_EQ(n.status, PlanStatus::Planned);
  const FlightPlanData onboard = makeFlightPlanData(p, n.optimization->trajectory, po.validation);
  for (std::uint64_t k = 0; k < 100; ++k) {
    const Draw d = drawRun(p, ro.dispersions, ro.seed, c.first_run + k);
    flyTracker(d.problem, onboard, n.optimization->trajectory, d.simulator).countFailure(nominal, d.problem);
  }
  EXPECT_GT(nominal.not_captured, 0u);
}

TEST(RobustPlan, AStopRequestDuringTheFlightsEndsThemWithInterruptedError) {
  // Ctrl-C (PlanOptions::stop) once the nominal plan is validated: the sizing flights that follow
  // stop at their next run, not after the round (nor at the next plan).
  std::atomic<bool> stop{false};
  PlanOptions po = quiet();
  po.stop = &stop;
  po.on_stage = [&stop](int, const std::string& line) {
    if (line.rfind("validation:", 0) == 0) stop.store(true);
  };
  RobustOptions ro;
  try {
    (void)planRobust(table1(), po, ro);
    FAIL() << "planRobust returned";
  } catch (const InterruptedError& e) {
    EXPECT_EQ(e.code(), kExitInterrupted);
    EXPECT_NE(std::string(e.what()).find("the robust certificate's flights"), std::string::npos) << e.what();
  }
}

TEST(RobustPlan, ADispersionThatCannotBeMetIsRefused) {
  RobustOptions ro;
  ro.docked = 0.9;  // 200 runs can prove it
  ro.dispersions.target_velocity = Scatter::uniform(0.02);  // 20 mm/s of target scatter, a 30 mm/s window
  ro.runs = 200;
  ro.sizing_runs = 64;
  ro.model_draws = 256;
  const PlanResult r = planRobust(table1(), quiet(), ro);
  EXPECT_EQ(r.status, PlanStatus::NotCertified) << r.message;
  EXPECT_EQ(planExitCode(r.status), kExitNotCertified);
  ASSERT_TRUE(r.robust);
  EXPECT_FALSE(r.robust->certified);
  EXPECT_LT(r.robust->wilson_low, ro.docked);
}

TEST(RobustPlan, Table1IsCertifiedAndAnIndependentCampaignConfirmsIt) {
  RobustOptions ro;  // P = 0.997 at 95 %, the default dispersions
  ro.jobs = 2;
  const DockingProblem p = table1();
  const PlanResult r = planRobust(p, quiet(), ro);
  ASSERT_EQ(r.status, PlanStatus::Planned) << r.message;
  const RobustCertificate& c = *r.robust;
  ASSERT_TRUE(c.certified);
  EXPECT_EQ(c.runs, 2427u);  // two misses allowed
  EXPECT_GE(c.wilson_low, 0.997);
  EXPECT_GT(c.margins.speed_hi, 0.0);
  EXPECT_GT(c.duration, c.nominal_duration);
  EXPECT_EQ(c.duration, r.optimization->trajectory.duration());
  EXPECT_EQ(c.dispersions_sha256.size(), 64u);
  // Another seed, 10,000 runs of the onboard plan the export ships.
  const FlightPlanData onboard = makeFlightPlanData(p, r.optimization->trajectory);
  std::size_t docked = 0;
  const std::size_t runs = 10000;
  for (std::size_t k = 0; k < runs; ++k) {
    const Draw d = drawRun(p, ro.dispersions, 20261223, k);
    docked += flyTracker(d.problem, onboard, r.optimization->trajectory, d.simulator).docked;
  }
  const double rate = static_cast<double>(docked) / static_cast<double>(runs);
  EXPECT_GE(rate, 0.997) << docked << " of " << runs;
  EXPECT_GE(wilsonInterval(docked, runs, 0.95).low, 0.995) << docked << " of " << runs;
}

TEST(RobustPlan, TheSameCertificateOnOneAndTwoThreads) {
  RobustOptions ro;
  ro.docked = 0.9;  // 48 of 48 prove it (a Wilson lower end of 0.926)
  ro.runs = 48;
  ro.sizing_runs = 40;
  ro.model_draws = 128;
  const PlanResult one = planRobust(table1(), quiet(), ro);
  ro.jobs = 2;
  const PlanResult two = planRobust(table1(), quiet(), ro);
  ASSERT_TRUE(one.robust && two.robust);
  EXPECT_EQ(one.robust->margins, two.robust->margins);
  EXPECT_EQ(one.robust->docked_runs, two.robust->docked_runs);
  EXPECT_EQ(one.robust->rounds.size(), two.robust->rounds.size());
  EXPECT_EQ(one.optimization->trajectory.duration(), two.optimization->trajectory.duration());
}

// The re-plans take the nominal plan's bound (PlanOptions::known_bound) instead of proving it again:
// homogeneous_12_link's proof (some 37,000 boxes) runs once, and the plan keeps its value.
TEST(RobustPlan, TheReplansReuseTheNominalPlansBound) {
  RobustOptions ro;
  ro.docked = 0.9;
  ro.runs = 48;
  ro.sizing_runs = 40;
  ro.model_draws = 128;
  PlanOptions po = quiet();
  std::vector<std::string> bound_lines;
  po.on_stage = [&bound_lines](int, const std::string& line) {
    if (line.rfind("bound:", 0) == 0) bound_lines.push_back(line);
  };
  const DockingProblem p = loadProblem(SYMDOCK_PROBLEMS_DIR "/homogeneous_12_link.yaml");
  const PlanResult r = planRobust(p, po, ro);
  ASSERT_TRUE(r.robust && r.bound) << r.message;
  ASSERT_GE(r.robust->rounds.size(), 1u);  // at least one re-plan
  ASSERT_EQ(bound_lines.size(), 1u + r.robust->rounds.size());
  EXPECT_EQ(bound_lines.front().find("earlier plan"), std::string::npos) << bound_lines.front();
  for (std::size_t i = 1; i < bound_lines.size(); ++i) {
    EXPECT_NE(bound_lines[i].find("(an earlier plan's proof)"), std::string::npos) << bound_lines[i];
  }
  PlanOptions nominal = quiet();
  const PlanResult fresh = plan(p, nominal);
  ASSERT_TRUE(fresh.bound);
  EXPECT_EQ(r.bound->value, fresh.bound->value);
  EXPECT_EQ(r.bound->boxes, fresh.bound->boxes);
}

TEST(RobustProblemFile, PlanningRobustAndItsInlineDispersions) {
  const std::string head = [] {
    std::ifstream f(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }();
  ASSERT_EQ(head.find("planning:"), std::string::npos) << "the fixture appends its own planning section";
  const DockingProblem p = parseProblem(
      head + "planning:\n  robust:\n    docked: 0.99\n    seed: 5\n    dispersions:\n      target_velocity: {distribution: "
             "gaussian, sigma: 0.001}\n",
      "inline.yaml");
  ASSERT_TRUE(p.planning.robust);
  const RobustOptions ro = robustOptions(p);
  EXPECT_EQ(ro.docked, 0.99);
  EXPECT_EQ(ro.confidence, 0.95);
  EXPECT_EQ(ro.seed, 5u);
  EXPECT_EQ(ro.dispersions.target_velocity.sigma, 0.001);
  EXPECT_EQ(ro.dispersions.mass.sigma, Dispersions{}.mass.sigma);  // the others keep their defaults

  const DockingProblem bad = parseProblem(
      head + "planning:\n  robust:\n    dispersions:\n      mass: {distribution: gaussian, sigma: -1}\n", "bad.yaml");
  try {
    robustOptions(bad);
    FAIL() << "a negative sigma was accepted";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "planning.robust.dispersions.mass.sigma");
    EXPECT_EQ(e.file(), "bad.yaml");
  }
  try {
    parseProblem(head + "planning:\n  robust:\n    docked: 1.5\n", "p.yaml");
    FAIL() << "docked 1.5 was accepted";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "planning.robust.docked");
  }
}

TEST(TrackerFlight, AClockBeyondTheOnboardMaxHoldEndsInTheSafeHold) {
  // The onboard plan accepts holds up to 1.25 dT; a world whose clock holds 1.4 dT makes sdf_rate
  // command zero past it and the next sdf_step fault: a failed run, not an internal error.
  const DockingProblem p = table1();
  const PlanResult r = plan(p, quiet());
  ASSERT_EQ(r.status, PlanStatus::Planned);
  const FlightPlanData onboard = makeFlightPlanData(p, r.optimization->trajectory);
  DockingProblem truth = p;
  truth.control.sampling_time *= 1.4;
  const TrackerFlight f = flyTracker(truth, onboard, r.optimization->trajectory, SimulatorOptions{});
  EXPECT_FALSE(f.captured);
  EXPECT_FALSE(f.docked);
  EXPECT_EQ(f.v.status, DockingStatus::Timeout);
  EXPECT_NE(f.v.message.find("safe hold"), std::string::npos) << f.v.message;
  RobustFailures fl;
  f.countFailure(fl, truth);
  EXPECT_EQ(fl.not_captured, 1u);
  EXPECT_EQ(fl.total(), 1u);
  // The nominal world flies the same onboard plan to a docking.
  const TrackerFlight nominal = flyTracker(p, onboard, r.optimization->trajectory, SimulatorOptions{});
  EXPECT_TRUE(nominal.docked);
  EXPECT_TRUE(nominal.on_time);
}

TEST(RobustPlanDirectory, MontecarloOfASavedPlanFliesItsOnboardFeedbackSpeedAndTime) {
  // A robust plan's Eq. 43 speed and time after T are part of its onboard plan: plan_data.json
  // carries them and montecarlo --plan (prepareMontecarlo with options.plan) flies them, as export
  // and verify do.
  const DockingProblem p = table1();
  PlanResult r = plan(p, quiet());
  ASSERT_EQ(r.status, PlanStatus::Planned);
  RobustCertificate c;
  c.certified = true;
  c.margins.feedback_speed = 0.021;
  c.margins.extra_time = 7.5;
  c.dispersions_json = dispersionsJson(Dispersions{}).dump();
  c.dispersions_sha256 = sha256Hex(c.dispersions_json);
  r.robust = c;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "symdock_robust_saved_plan";
  std::filesystem::remove_all(dir);
  std::ifstream f(SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  savePlanDirectory(dir, p, bytes, r, planRunInfo(quiet()));
  const PlanData data = readPlanData(dir);
  ASSERT_TRUE(data.feedback_speed);
  EXPECT_EQ(*data.feedback_speed, 0.021);
  EXPECT_EQ(onboardOptions(data).feedback_speed, 0.021);
  ASSERT_TRUE(data.extra_time);
  EXPECT_EQ(*data.extra_time, 7.5);
  EXPECT_EQ(onboardOptions(data).extra_time, 7.5);
  MonteCarloOptions mo;
  mo.plan = dir.string();
  mo.runs = 1;
  const MonteCarloCampaign campaign = prepareMontecarlo(mo);
  EXPECT_EQ(campaign.onboard.speed, 0.021);
  EXPECT_EQ(campaign.onboard.extra_time, 7.5);  // the plan's feedback time after T, not the default max(2 s, 10 dT)
  EXPECT_EQ(campaign.onboard.knot_t, r.optimization->trajectory.times());
  EXPECT_TRUE(campaign.plan_robust.at("certified").get<bool>());
  std::filesystem::remove_all(dir);
}
