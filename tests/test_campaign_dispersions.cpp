// campaign/dispersions.hpp: every bad dispersion file refused with a ProblemError naming the file
// and the field; the draws of run r a function of (seed, r) alone (not of the order of the calls).
#include "campaign/dispersions.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include "cli_runner.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

const std::string kTable1 = SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml";

struct BadDispersion {
  std::string yaml, field;
};

}  // namespace

namespace {

/// The drawn parameters as runs.csv's cells (after "run").
std::vector<std::string> cellsOf(const Draw& d) { return splitCsv(csvLine(d.drawn)); }

}  // namespace

TEST(CampaignDispersions, EveryBadFieldIsNamed) {
  const fs::path d = symdock::testing::scratchDir("campaign", "dispersions");
  const std::vector<BadDispersion> bad = {
      {"mass: {distribution: gaussian, sigma: -0.1}\n", "mass.sigma"},
      {"mass: {distribution: gaussian, sigma: 0.3, truncate: 3}\n", "mass"},  // relative bound > 0.5
      {"mass: {distribution: gaussian}\n", "mass.sigma"},
      {"mass: {distribution: gaussian, sigma: abc}\n", "mass.sigma"},
      {"mass: {distribution: gaussian, sigma: .nan}\n", "mass.sigma"},
      {"mass: {distribution: none, sigma: 1}\n", "mass"},
      {"mass: {sigma: 0.1}\n", "mass.distribution"},
      {"mass: {distribution: gaussian, sigma: 0.1, width: 2}\n", "mass.width"},
      {"inertia: {distribution: uniform}\n", "inertia.half_width"},
      {"inertia: {distribution: uniform, half_width: 0.1, sigma: 1}\n", "inertia"},
      {"inertia: {distribution: uniform, half_width: 0.6}\n", "inertia.half_width"},
      {"com: {distribution: cauchy, sigma: 1}\n", "com.distribution"},
      {"com: {distribution: uniform, half_width: 0.6}\n", "com"},
      {"initial_joints_deg: {distribution: uniform, half_width: 91}\n", "initial_joints_deg"},
      {"target_velocity: {distribution: gaussian, sigma: 0.1, truncate: 20}\n", "target_velocity.truncate"},
      {"target_velocity: {distribution: uniform, half_width: 1.5}\n", "target_velocity"},
      {"servo_gain: {distribution: gaussian, sigma: 0.1, half_width: 2}\n", "servo_gain.half_width"},
      {"masses: {distribution: none}\n", "masses"},
      {"sensor_noise: -1\n", "sensor_noise"},
      {"sensor_noise: [1, 2]\n", "sensor_noise"},
      {"drive: hydraulic\n", "drive"},
      {"sampling_jitter: {distribution: gaussian, sigma: 0.01}\n", "sampling_jitter.distribution"},
      {"sampling_jitter: {distribution: uniform, half_width: -0.1}\n", "sampling_jitter.half_width"},
      {"encoder_bias_deg: {distribution: uniform, half_width: 11}\n", "encoder_bias_deg"},
      {"encoder_bias_deg: 0.1\n", "encoder_bias_deg"},
      {"- mass\n", "(root)"},
      {"mass: {distribution: [\n", "(yaml)"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const fs::path f = d / ("bad" + std::to_string(i) + ".yaml");
    std::ofstream(f) << bad[i].yaml;
    try {
      (void)loadDispersions(f.string());
      ADD_FAILURE() << "accepted: " << bad[i].yaml;
    } catch (const ProblemError& e) {
      EXPECT_EQ(e.field(), bad[i].field) << bad[i].yaml << e.what();
      EXPECT_EQ(e.file(), f.string());
      EXPECT_EQ(e.code(), kExitProblem);
    }
  }
  try {
    (void)loadDispersions((d / "missing.yaml").string());
    ADD_FAILURE() << "a missing file accepted";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.file(), (d / "missing.yaml").string());
    EXPECT_EQ(e.field(), "<file>");
  }
  fs::remove_all(d);
}

TEST(CampaignDispersions, EmptyFileAndExplicitValues) {
  const fs::path d = symdock::testing::scratchDir("campaign", "dispersions_ok");
  std::ofstream(d / "empty.yaml") << "";
  const Dispersions defaults = loadDispersions((d / "empty.yaml").string());
  EXPECT_EQ(dispersionsJson(defaults), dispersionsJson(Dispersions{}));
  std::ofstream(d / "some.yaml") << "mass: {distribution: uniform, half_width: 0.1}\ndrive: torque\nsensor_noise: 0\n"
                                    "servo_gain: {distribution: none}\n";
  const Dispersions s = loadDispersions((d / "some.yaml").string());
  EXPECT_EQ(s.mass.kind, Scatter::Kind::Uniform);
  EXPECT_EQ(s.mass.half_width, 0.1);
  EXPECT_EQ(s.drive, Drive::Torque);
  EXPECT_EQ(s.sensor_noise, 0.0);
  EXPECT_EQ(s.servo_gain.kind, Scatter::Kind::None);
  EXPECT_EQ(s.inertia.kind, Scatter::Kind::Gaussian);  // not given: the default
  fs::remove_all(d);
}

// A zero-width scatter is a valid file value (sigma: 0, half_width: 0) and draws exactly zero: a
// uniform range of zero width never reaches the sampler (boost's requires min < max and loops
// forever on an empty range).
TEST(CampaignDispersions, ZeroWidthScattersDrawZero) {
  const fs::path d = symdock::testing::scratchDir("campaign", "dispersions_zero");
  std::ofstream(d / "zero.yaml") << "mass: {distribution: gaussian, sigma: 0}\nsampling_time: {distribution: uniform, half_width: 0}\n"
                                    "sampling_jitter: {distribution: uniform, half_width: 0}\n";
  const Dispersions z = loadDispersions((d / "zero.yaml").string());
  boost::random::mt19937_64 engine(3);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(z.mass.draw(engine), 0.0);
    EXPECT_EQ(z.sampling_time.draw(engine), 0.0);
    EXPECT_EQ(z.sampling_jitter.draw(engine), 0.0);
  }
  const DockingProblem nominal = loadProblem(kTable1);
  const Draw flat = drawRun(nominal, z, 7, 5);
  EXPECT_EQ(flat.problem.control.sampling_time, nominal.control.sampling_time);
  EXPECT_EQ(flat.problem.chain.links[2].mass, nominal.chain.links[2].mass);
  fs::remove_all(d);
}

TEST(CampaignDispersions, DrawsDependOnlyOnSeedAndRun) {
  const DockingProblem nominal = loadProblem(kTable1);
  const Dispersions disp;
  // Run 5 of seed 7 drawn first, after other runs and seeds, and again: the same draws.
  const Draw first = drawRun(nominal, disp, 7, 5);
  for (std::uint64_t r = 0; r < 5; ++r) (void)drawRun(nominal, disp, 7, r);
  (void)drawRun(nominal, disp, 8, 5);
  const Draw again = drawRun(nominal, disp, 7, 5);
  EXPECT_EQ(cellsOf(first), cellsOf(again));
  EXPECT_EQ(first.problem.chain.links[0].mass, again.problem.chain.links[0].mass);
  EXPECT_EQ(first.problem.initial.joints, again.problem.initial.joints);
  EXPECT_EQ(first.problem.control.noise.seed, again.problem.control.noise.seed);
  EXPECT_EQ(first.simulator.servo.time_constant, again.simulator.servo.time_constant);
  // Another run, another seed, and a seed that differs only in its upper 32 bits: other draws.
  EXPECT_NE(cellsOf(drawRun(nominal, disp, 7, 6)), cellsOf(first));
  EXPECT_NE(cellsOf(drawRun(nominal, disp, 8, 5)), cellsOf(first));
  EXPECT_NE(cellsOf(drawRun(nominal, disp, 7 + (std::uint64_t{1} << 32), 5)), cellsOf(first));
  EXPECT_NE(cellsOf(drawRun(nominal, disp, 7, 5 + (std::uint64_t{1} << 32))), cellsOf(first));
  // The cells: mass, inertia, com per link; theta0 per joint; target vx, vy; dT; servo factor;
  // max torque; noise seed; encoder bias per joint; jitter seed.
  const std::size_t links = nominal.chain.links.size(), joints = links - 1;
  EXPECT_EQ(cellsOf(first).size(), 3 * links + joints + 6 + joints + 1);
  // No dispersion at all: the nominal values.
  Dispersions none;
  for (Scatter* s : {&none.mass, &none.inertia, &none.com, &none.initial_joints_deg, &none.target_velocity,
                     &none.sampling_time, &none.servo_gain, &none.torque_limit, &none.encoder_bias_deg, &none.sampling_jitter}) {
    *s = Scatter{};
  }
  const Draw flat = drawRun(nominal, none, 7, 5);
  EXPECT_EQ(flat.problem.chain.links[1].mass, nominal.chain.links[1].mass);
  EXPECT_EQ(flat.problem.initial.joints, nominal.initial.joints);
  EXPECT_EQ(flat.problem.control.sampling_time, nominal.control.sampling_time);
  EXPECT_EQ(flat.problem.control.encoder_bias.size(), nominal.control.encoder_bias.size());
}

TEST(CampaignDispersions, TheLastDrawsLeaveTheEarlierOnes) {
  // The encoder bias and the jitter seed are drawn last: with or without them, the earlier cells
  // (up to the noise seed) keep their values.
  const DockingProblem nominal = loadProblem(kTable1);
  Dispersions with, without;
  with.encoder_bias_deg = Scatter::uniform(2.0);
  without.encoder_bias_deg = Scatter{};
  without.sampling_jitter = Scatter{};
  const std::size_t links = nominal.chain.links.size(), joints = links - 1;
  const std::size_t through_noise_seed = 3 * links + joints + 6;
  for (std::uint64_t r = 0; r < 4; ++r) {
    const std::vector<std::string> a = cellsOf(drawRun(nominal, with, 3, r)), b = cellsOf(drawRun(nominal, without, 3, r));
    for (std::size_t k = 0; k < through_noise_seed; ++k) EXPECT_EQ(a[k], b[k]) << r << " " << k;
    for (std::size_t j = 0; j < joints; ++j) {
      EXPECT_EQ(b[through_noise_seed + j], "0");
      EXPECT_LE(std::abs(std::stod(a[through_noise_seed + j])), 2.0);
    }
  }
}
