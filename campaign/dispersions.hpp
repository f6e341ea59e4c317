// symdock campaign — the dispersions of a Monte Carlo campaign and the draws of one run.
//
// The dispersion file (YAML, every field optional; docs/file-formats.md) gives a Scatter per
// quantity. A scatter is {distribution: gaussian, sigma: S, truncate: K} (N(0, S^2) truncated to
// |x| <= K S by rejection), {distribution: uniform, half_width: H} (U(-H, H)) or
// {distribution: none}. The fields and their defaults are the members of Dispersions below;
// relative scatters must keep factors positive: K S <= 0.5 and H <= 0.5.
//
// Reproducibility: run r's draws come from boost::random::mt19937_64 seeded by std::seed_seq{seed
// (two 32-bit halves), r (two halves)}, in a fixed order (per link: mass, inertia, com; per joint;
// target vx, vy; dT; servo; torque; noise seed; per joint encoder bias; jitter seed: the last two
// come last, so the earlier draws keep their values for given (seed, r)), with Boost.Random's
// distributions, whose algorithms are Boost's (std::normal_distribution differs between standard
// libraries). So a run's draws depend only on (seed, r) and the Boost version.
#pragma once

#include "handoff/montecarlo_records.hpp"
#include "dynamics/simulation.hpp"
#include "problems/problem.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace symdock {

/// The scatter x of one dispersed quantity.
struct Scatter {
  enum class Kind { None, Gaussian, Uniform } kind = Kind::None;
  double sigma = 0.0, truncate = 3.0;  ///< Gaussian: N(0, sigma^2) truncated to |x| <= truncate sigma
  double half_width = 0.0;             ///< Uniform: U(-half_width, half_width)

  static Scatter gaussian(double s, double k = 3.0) { return {Kind::Gaussian, s, k, 0.0}; }
  static Scatter uniform(double h) { return {Kind::Uniform, 0.0, 3.0, h}; }
  /// Draws one value: 0 for None (without advancing the engine).
  double draw(boost::random::mt19937_64& engine) const;
  /// The largest |x| a draw can give (truncate sigma, half_width or 0).
  double bound() const;
  /// As in the dispersion file: {"distribution": ..., and its parameters}.
  nlohmann::ordered_json json() const;
};

/// What a Monte Carlo campaign disperses, with the defaults.
struct Dispersions {
  Scatter mass = Scatter::gaussian(0.02);              ///< relative, per link: m_i (1 + x)
  Scatter inertia = Scatter::gaussian(0.03);           ///< relative, per link: I_i (1 + x)
  Scatter com = Scatter::uniform(0.01);                ///< absolute, per link: com_from_a + x, clamped to [0, 1]
  Scatter initial_joints_deg = Scatter::gaussian(0.5); ///< per joint [deg], clamped to the joint limits
  Scatter target_velocity = Scatter::gaussian(0.0005); ///< per axis [m/s], added to target.velocity
  /// Relative, per run: control.sampling_time (1 + x), the nominal dT that the controllers know and
  /// hold for (a clock-rate error).
  Scatter sampling_time = Scatter::uniform(0.02);
  Scatter servo_gain = Scatter::gaussian(0.1);     ///< relative: kp, kd (1 + x), or the default gains' bandwidth
  Scatter torque_limit = Scatter::gaussian(0.05);  ///< relative: max_torque (1 + x), when the problem has one
  double sensor_noise = 0.0005;  ///< std of the sensed end A and target [m] (control.noise.std), a fresh noise seed per run
  Drive drive = Drive::Kinematic;
  /// Per joint [deg]: a constant encoder offset, added to the problem's control.encoder_bias_deg;
  /// the controllers read theta + b, the truth stays theta. Bound <= 10 deg.
  Scatter encoder_bias_deg = Scatter::gaussian(0.1);
  /// Relative, per sample: the hold of sample k is dT (1 + x_k), x_k ~ U(-H, H) from a fresh jitter
  /// seed per run (replaces the problem's control.sampling_jitter). Uniform or none.
  Scatter sampling_jitter = Scatter::uniform(0.05);
};

/// Reads a dispersion file: an empty file is every default. Throws ProblemError naming the file and
/// the field ("mass.sigma", "sampling_jitter.distribution", ...) for an unreadable file, unknown
/// keys and bad values.
Dispersions loadDispersions(const std::string& file);
/// The same for YAML (or JSON) text; `source` names it in messages.
Dispersions parseDispersions(const std::string& yaml_text, const std::string& source);

/// The effective dispersions as JSON (the "dispersions" of montecarlo's summary.json).
nlohmann::ordered_json dispersionsJson(const Dispersions& dispersions);

/// One run's dispersed problem.
struct Draw {
  DockingProblem problem;           ///< the nominal problem with the drawn parameters
  SimulatorOptions simulator;       ///< simulatorOptions(problem, drive) with the drawn servo gains
  DrawnParameters drawn;            ///< the drawn parameters (runs.csv's columns after "run")
  /// Every scatter draw x in draw order (per link: mass, inertia, com; per joint; target vx, vy; dT;
  /// servo; torque; per joint encoder bias), 0 for a scatter of kind None: the features of the robust
  /// planner's sensitivity model (campaign/robust.hpp). The noise and jitter seeds are not in it.
  std::vector<double> x;
};

/// The draws of run `r` of the campaign `seed` (the file comment): a function of (seed, r) alone.
Draw drawRun(const DockingProblem& nominal, const Dispersions& dispersions, std::uint64_t seed, std::uint64_t r);

}  // namespace symdock
