// `symdock montecarlo`: row counts, run r's draws depending only on (seed, r) (--jobs 1 vs 2, a
// shorter campaign is a prefix, another seed differs), the summary's Wilson intervals against the
// closed form and its percentiles against the rows, the dispersion file's validation, the encoder
// bias and sampling-jitter dispersions (appended draws: the earlier columns keep their values).
#include "cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using symdock::testing::cells;
using symdock::testing::lineCount;
using symdock::testing::lines;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
using symdock::testing::scratchDir;

namespace {

const std::string kProblem = std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml";

/// The line without its last cell (compute_time, a wall clock).
std::string dropLast(const std::string& line) { return line.substr(0, line.rfind(',')); }

std::size_t columnIndex(const std::string& header, const std::string& name) {
  const auto c = cells(header);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i] == name || c[i].rfind(name + " [", 0) == 0) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

/// Closed-form Wilson score interval, z = 1.959963984540054 (the 97.5 % standard normal quantile).
std::pair<double, double> wilson(double k, double n) {
  const double z = 1.959963984540054, p = k / n;
  const double c = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double h = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

double type7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

/// A dispersion file and the field its one-line error must name.
struct BadDispersion {
  std::string yaml, field;
};

/// Each bad file is refused with exit 3 and one line naming its field (files written into d).
void expectRejected(const fs::path& d, const std::vector<BadDispersion>& bad) {
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const fs::path f = d / ("bad" + std::to_string(i) + ".yaml");
    std::ofstream(f) << bad[i].yaml;
    const auto r = runSymdock("montecarlo '" + kProblem + "' --runs 2 --dispersions '" + f.string() + "'");
    EXPECT_EQ(r.code, 3) << bad[i].yaml << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(": " + bad[i].field + ": "), std::string::npos) << r.err;
  }
}

}  // namespace

TEST(MonteCarlo, DrawsDependOnlyOnSeedAndRun) {
  const fs::path d = scratchDir("montecarlo", "determinism");
  // Harsh dispersions so that some runs do not dock (the rates are then not trivially 1).
  std::ofstream(d / "disp.yaml") << "sensor_noise: 0.003\ninitial_joints_deg: {distribution: gaussian, sigma: 5, truncate: 3}\n"
                                    "sampling_time: {distribution: uniform, half_width: 0.3}\n";
  const std::string disp = " --dispersions '" + (d / "disp.yaml").string() + "'";
  const auto a = runSymdock("montecarlo '" + kProblem + "' --runs 60 --jobs 1" + disp + " --out '" + (d / "a").string() + "'");
  const auto b = runSymdock("montecarlo '" + kProblem + "' --runs 60 --jobs 2 --json" + disp + " --out '" + (d / "b").string() + "'");
  const auto c = runSymdock("montecarlo '" + kProblem + "' --runs 20 --jobs 2" + disp + " --out '" + (d / "c").string() + "'");
  const auto e = runSymdock("montecarlo '" + kProblem + "' --runs 20 --seed 2" + disp + " --out '" + (d / "e").string() + "'");
  for (const auto* r : {&a, &b, &c, &e}) ASSERT_EQ(r->code, 0) << r->err;
  const auto ra = lines(readFile(d / "a" / "runs.csv")), rb = lines(readFile(d / "b" / "runs.csv"));
  const auto rc = lines(readFile(d / "c" / "runs.csv")), re = lines(readFile(d / "e" / "runs.csv"));
  ASSERT_EQ(ra.size(), 61u);
  ASSERT_EQ(rc.size(), 21u);
  for (std::size_t i = 0; i < ra.size(); ++i) EXPECT_EQ(dropLast(ra[i]), dropLast(rb[i])) << i;
  for (std::size_t i = 0; i < rc.size(); ++i) EXPECT_EQ(dropLast(ra[i]), dropLast(rc[i])) << i;  // a prefix
  for (std::size_t i = 1; i < re.size(); ++i) EXPECT_NE(dropLast(ra[i]), dropLast(re[i])) << i;  // another seed
  EXPECT_EQ(readFile(d / "a" / "summary.json"), readFile(d / "b" / "summary.json"));
  EXPECT_EQ(readFile(d / "a" / "summary.json") + "", b.out);
  for (const char* svg : {"hist_time.svg", "hist_normal_speed.svg", "hist_impulse.svg", "hist_clearance.svg",
                          "scatter_speed_impulse.svg"}) {
    EXPECT_EQ(readFile(d / "a" / svg), readFile(d / "b" / svg)) << svg;
  }

  // The summary against the rows: counts, Wilson intervals (closed form), percentiles (type 7).
  const auto j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["runs"], 60);
  for (const std::string m : {"tracker", "resolved_rate"}) {
    const std::size_t cap = columnIndex(ra[0], m + "_captured"), dock = columnIndex(ra[0], m + "_docked");
    const std::size_t time = columnIndex(ra[0], m + "_time");
    double k_cap = 0, k_dock = 0;
    std::vector<double> times;
    for (std::size_t i = 1; i < ra.size(); ++i) {
      const auto row = cells(ra[i]);
      k_cap += row[cap] == "1";
      k_dock += row[dock] == "1";
      if (row[cap] == "1") times.push_back(std::stod(row[time]));
    }
    const auto& s = j["methods"][m];
    EXPECT_EQ(s["captured"].get<double>(), k_cap) << m;
    EXPECT_EQ(s["docked"].get<double>(), k_dock) << m;
    const auto w = wilson(k_cap, 60), wd = wilson(k_dock, 60);
    EXPECT_NEAR(s["capture_rate_wilson95"][0].get<double>(), w.first, 1e-9) << m;
    EXPECT_NEAR(s["capture_rate_wilson95"][1].get<double>(), w.second, 1e-9) << m;
    EXPECT_NEAR(s["docked_rate_wilson95"][0].get<double>(), wd.first, 1e-9) << m;
    EXPECT_NEAR(s["docked_rate_wilson95"][1].get<double>(), wd.second, 1e-9) << m;
    ASSERT_FALSE(times.empty());
    EXPECT_NEAR(s["time"]["p50"].get<double>(), type7(times, 0.5), 1e-8) << m;
    EXPECT_NEAR(s["time"]["p95"].get<double>(), type7(times, 0.95), 1e-8) << m;
  }
  // The closed form itself at a known point: 40 of 40 -> [n / (n + z^2), 1].
  EXPECT_NEAR(wilson(40, 40).first, 40.0 / (40.0 + 1.959963984540054 * 1.959963984540054), 1e-15);
  fs::remove_all(d);
}

TEST(MonteCarlo, DispersionFileValidation) {
  const fs::path d = scratchDir("montecarlo", "dispersions");
  const std::vector<BadDispersion> bad = {
      {"mass: {distribution: gaussian, sigma: -0.1}\n", "mass.sigma"},
      {"mass: {distribution: gaussian, sigma: 0.3, truncate: 3}\n", "mass"},
      {"inertia: {distribution: uniform}\n", "inertia.half_width"},
      {"com: {distribution: cauchy, sigma: 1}\n", "com.distribution"},
      {"masses: {distribution: none}\n", "masses"},
      {"sensor_noise: -1\n", "sensor_noise"},
      {"drive: hydraulic\n", "drive"},
      {"servo_gain: {distribution: gaussian, sigma: 0.1, half_width: 2}\n", "servo_gain.half_width"},
      {"target_velocity: {distribution: gaussian, sigma: 0.1, truncate: 20}\n", "target_velocity.truncate"},
  };
  expectRejected(d, bad);
  // An empty file means every default; no dispersion at all repeats the nominal flight in every run.
  std::ofstream(d / "empty.yaml") << "";
  EXPECT_EQ(runSymdock("montecarlo '" + kProblem + "' --runs 2 --dispersions '" + (d / "empty.yaml").string() + "'").code, 0);
  std::ofstream(d / "none.yaml") << "mass: {distribution: none}\ninertia: {distribution: none}\ncom: {distribution: none}\n"
                                    "initial_joints_deg: {distribution: none}\ntarget_velocity: {distribution: none}\n"
                                    "sampling_time: {distribution: none}\nservo_gain: {distribution: none}\n"
                                    "torque_limit: {distribution: none}\nsensor_noise: 0\nencoder_bias_deg: {distribution: none}\n"
                                    "sampling_jitter: {distribution: none}\n";
  const auto r = runSymdock("montecarlo '" + kProblem + "' --runs 3 --dispersions '" + (d / "none.yaml").string() + "' --out '" +
                            (d / "none").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(readFile(d / "none" / "runs.csv"));
  ASSERT_EQ(rows.size(), 4u);
  // Identical apart from the run index, the noise and jitter seeds (drawn, unused at std 0 and half
  // width 0) and the compute time.
  auto core = [&](const std::string& row) {
    auto c = cells(row);
    c.erase(c.begin() + static_cast<long>(columnIndex(rows[0], "jitter_seed")));
    c.erase(c.begin() + static_cast<long>(columnIndex(rows[0], "noise_seed")));
    c.erase(c.begin());
    c.pop_back();
    std::string s;
    for (const auto& x : c) s += x + ",";
    return s;
  };
  EXPECT_EQ(core(rows[1]), core(rows[2]));
  EXPECT_EQ(core(rows[1]), core(rows[3]));
  EXPECT_EQ(runSymdock("montecarlo '" + kProblem + "' --runs 0").code, 2);
  EXPECT_EQ(runSymdock("montecarlo '" + kProblem + "'").code, 2);  // --runs is required
  fs::remove_all(d);
}

TEST(MonteCarlo, EncoderBiasAndSamplingJitter) {
  const fs::path d = scratchDir("montecarlo", "sensor_errors");
  // Holds of at most dT (1.02)(1.2) < 1.25 dT: within what the onboard plan accepts (max_hold).
  std::ofstream(d / "on.yaml") << "encoder_bias_deg: {distribution: uniform, half_width: 2}\n"
                                  "sampling_jitter: {distribution: uniform, half_width: 0.2}\n";
  std::ofstream(d / "off.yaml") << "encoder_bias_deg: {distribution: none}\nsampling_jitter: {distribution: none}\n";
  auto run = [&](const std::string& disp, const std::string& extra, const std::string& out) {
    return runSymdock("montecarlo '" + kProblem + "' --dispersions '" + (d / disp).string() + "' " + extra + " --out '" +
                      (d / out).string() + "'");
  };
  const auto on = run("on.yaml", "--runs 12 --jobs 2 --json", "on");
  const auto on1 = run("on.yaml", "--runs 5 --jobs 1", "on1");
  const auto off = run("off.yaml", "--runs 12", "off");
  const auto dflt = runSymdock("montecarlo '" + kProblem + "' --runs 12 --json --out '" + (d / "default").string() + "'");
  for (const auto* r : {&on, &on1, &off, &dflt}) ASSERT_EQ(r->code, 0) << r->err;
  const auto ron = lines(readFile(d / "on" / "runs.csv")), ron1 = lines(readFile(d / "on1" / "runs.csv"));
  const auto roff = lines(readFile(d / "off" / "runs.csv"));
  ASSERT_EQ(ron.size(), 13u);
  ASSERT_EQ(ron1.size(), 6u);
  ASSERT_EQ(roff.size(), 13u);
  // The columns: one bias per joint, then the jitter seed, after the noise seed.
  const std::string& h = ron[0];
  const std::size_t noise = columnIndex(h, "noise_seed"), jitter = columnIndex(h, "jitter_seed");
  EXPECT_EQ(columnIndex(h, "encoder_bias_1"), noise + 1);
  EXPECT_EQ(columnIndex(h, "encoder_bias_3"), noise + 3);
  EXPECT_EQ(jitter, noise + 4);
  EXPECT_EQ(cells(h)[noise + 1], "encoder_bias_1 [deg]");
  // A split of the runs gives identical rows (run r depends only on (seed, r)).
  for (std::size_t i = 0; i < ron1.size(); ++i) EXPECT_EQ(dropLast(ron[i]), dropLast(ron1[i])) << i;
  std::set<std::string> biases, seeds;
  bool tracker_differs = false, resolved_rate_differs = false;
  const std::size_t tracker_err = columnIndex(h, "tracker_final_error"), rr_err = columnIndex(h, "resolved_rate_final_error");
  for (std::size_t i = 1; i < ron.size(); ++i) {
    const auto a = cells(ron[i]), b = cells(roff[i]);
    // The drawn parameters before the appended draws are the same with and without them.
    for (std::size_t k = 0; k <= noise; ++k) EXPECT_EQ(a[k], b[k]) << i << " " << cells(h)[k];
    for (std::size_t j = 1; j <= 3; ++j) {
      const double bias = std::stod(a[noise + j]);
      EXPECT_LE(std::abs(bias), 2.0);
      biases.insert(a[noise + j]);
      EXPECT_EQ(b[noise + j], "0");
    }
    seeds.insert(a[jitter]);
    tracker_differs = tracker_differs || a[tracker_err] != b[tracker_err];
    resolved_rate_differs = resolved_rate_differs || a[rr_err] != b[rr_err];
    EXPECT_EQ(a[columnIndex(h, "tracker_status")], "captured") << i;
    EXPECT_EQ(a[columnIndex(h, "resolved_rate_status")], "captured") << i;
  }
  EXPECT_EQ(biases.size(), 36u);
  EXPECT_EQ(seeds.size(), 12u);
  EXPECT_TRUE(tracker_differs);  // the flights see them
  EXPECT_TRUE(resolved_rate_differs);
  // The summary's effective dispersions, and the defaults.
  const auto j = nlohmann::json::parse(on.out);
  EXPECT_EQ(j["dispersions"]["encoder_bias_deg"]["distribution"], "uniform");
  EXPECT_EQ(j["dispersions"]["encoder_bias_deg"]["half_width"], 2.0);
  EXPECT_EQ(j["dispersions"]["sampling_jitter"]["half_width"], 0.2);
  const auto jd = nlohmann::json::parse(dflt.out);
  EXPECT_EQ(jd["dispersions"]["encoder_bias_deg"]["distribution"], "gaussian");
  EXPECT_EQ(jd["dispersions"]["encoder_bias_deg"]["sigma"], 0.1);
  EXPECT_EQ(jd["dispersions"]["encoder_bias_deg"]["truncate"], 3.0);
  EXPECT_EQ(jd["dispersions"]["sampling_jitter"]["distribution"], "uniform");
  EXPECT_EQ(jd["dispersions"]["sampling_jitter"]["half_width"], 0.05);

  // Bad values name the field.
  const std::vector<BadDispersion> bad = {
      {"sampling_jitter: {distribution: gaussian, sigma: 0.01}\n", "sampling_jitter.distribution"},
      {"sampling_jitter: {distribution: uniform, half_width: 0.6}\n", "sampling_jitter.half_width"},
      {"sampling_jitter: {distribution: uniform, half_width: -0.1}\n", "sampling_jitter.half_width"},
      {"encoder_bias_deg: {distribution: gaussian, sigma: 5, truncate: 3}\n", "encoder_bias_deg"},
      {"encoder_bias_deg: {distribution: uniform, half_width: 11}\n", "encoder_bias_deg"},
      {"encoder_bias_deg: 0.1\n", "encoder_bias_deg"},
      {"encoder_bias: {distribution: none}\n", "encoder_bias"},
  };
  expectRejected(d, bad);
  fs::remove_all(d);
}
