// symdock handoff — the typed records of a Monte Carlo campaign and their renderers: a run (a row of
// runs.csv, a line of the campaign journal) and the summary (summary.json, `montecarlo --json`,
// Python's montecarlo() dict). The columns and fields: docs/file-formats.md "runs.csv" and
// "summary.json". The campaign that fills them: campaign/montecarlo.hpp.
#pragma once

#include "dynamics/controllers.hpp"
#include "handoff/json_numbers.hpp"
#include "handoff/record_codec.hpp"

#include <fmt/format.h>

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace symdock {

/// The flown methods in column order: the plan's onboard tracker, the paper's resolved-rate law and
/// its limited variant.
inline constexpr std::size_t kMontecarloMethods = 3;
inline constexpr std::array<const char*, kMontecarloMethods> kMontecarloMethodNames = {"tracker", "resolved_rate",
                                                                                       "resolved_rate_limited"};

/// The drawn parameters of one run (campaign/dispersions.hpp drawRun): the dispersed true chain,
/// start, target and clock.
struct DrawnParameters {
  std::vector<double> mass, inertia, com;  ///< per link [kg], [kg m^2], [-] (CoM from end A, of the length)
  std::vector<double> theta0_deg;          ///< initial joint angles, per joint [deg]
  double target_vx = 0.0, target_vy = 0.0; ///< [m/s]
  double sampling_time = 0.0;              ///< dT [s]
  double servo_gain_factor = 1.0;          ///< the servo gains' factor
  std::optional<double> max_torque;        ///< [N m]; none without a torque limit
  std::uint64_t noise_seed = 0;            ///< of the camera noise
  std::vector<double> encoder_bias_deg;    ///< per joint [deg]
  std::uint64_t jitter_seed = 0;           ///< of the sampling clock's jitter
  /// A record of `links` links (links - 1 joints), every number 0.
  static DrawnParameters sized(int links);
};

/// One method's flight in one run.
struct FlightRecord {
  DockingStatus status = DockingStatus::Timeout;
  bool captured = false;       ///< the sensed |P_T - P_A| below the tolerance at a sample
  bool true_captured = false;  ///< captured, and the true error then below the tolerance
  bool docked = false;         ///< true_captured, clearance >= 0, joints within limits, v_n in the window
  double time = 0.0;           ///< capture (or stop) time [s]
  double final_error = 0.0;    ///< true |P_T - P_A| then [m]
  std::optional<double> normal_speed, tangential_speed, impulse;  ///< [m/s], [m/s], [N s]; captured runs only
  double min_clearance = std::numeric_limits<double>::infinity();  ///< of the true chain [m]
  double frame_rotation_deg = 0.0;          ///< the reference frame's largest rotation [deg]
  std::optional<double> peak_rate_change;   ///< [rad/s^2]; resolved-rate methods only
};

/// One run of a Monte Carlo campaign: a row of runs.csv.
struct MonteCarloRun {
  std::size_t run = 0;
  DrawnParameters draw;
  std::array<FlightRecord, kMontecarloMethods> flights;  ///< in kMontecarloMethodNames order
  double compute_time = 0.0;  ///< [s] of this run (a wall clock: the one cell that differs between runs of one index)
  /// A record for a campaign of `links` links (readCsvLine's target).
  static MonteCarloRun sized(int links);
};

/// The fields of a record in column order (handoff/record_codec.hpp).
template <class D, class V>
  requires std::same_as<std::remove_const_t<D>, DrawnParameters>
void visitFields(D& d, V& v) {
  for (std::size_t i = 0; i < d.mass.size(); ++i) {
    v.number(fmt::format("mass_{}", i + 1), "kg", d.mass[i]);
    v.number(fmt::format("inertia_{}", i + 1), "kg m^2", d.inertia[i]);
    v.number(fmt::format("com_{}", i + 1), "", d.com[i]);
  }
  for (std::size_t j = 0; j < d.theta0_deg.size(); ++j) v.number(fmt::format("theta0_{}", j + 1), "deg", d.theta0_deg[j]);
  v.number("target_vx", "m/s", d.target_vx);
  v.number("target_vy", "m/s", d.target_vy);
  v.number("sampling_time", "s", d.sampling_time);
  v.number("servo_gain_factor", "", d.servo_gain_factor);
  v.optional("max_torque", "N m", d.max_torque);
  v.integer("noise_seed", "", d.noise_seed);
  for (std::size_t j = 0; j < d.encoder_bias_deg.size(); ++j) {
    v.number(fmt::format("encoder_bias_{}", j + 1), "deg", d.encoder_bias_deg[j]);
  }
  v.integer("jitter_seed", "", d.jitter_seed);
}

/// DockingStatus as text and back (toString's names). Throws CorruptError naming `column` for
/// another text.
DockingStatus parseDockingStatus(const std::string& text, std::string_view column);

/// A DockingStatus field visited as its text.
template <class S, class V>
void visitStatus(S& status, V& v, const std::string& name) {
  if constexpr (std::is_const_v<S>) {
    v.text(name, std::string(toString(status)));
  } else {
    std::string t = toString(status);
    v.text(name, t);
    status = parseDockingStatus(t, name);
  }
}

template <class F, class V>
  requires std::same_as<std::remove_const_t<F>, FlightRecord>
void visitFields(F& f, V& v, const std::string& m) {
  visitStatus(f.status, v, m + "_status");
  v.flag(m + "_captured", f.captured);
  v.flag(m + "_true_captured", f.true_captured);
  v.flag(m + "_docked", f.docked);
  v.number(m + "_time", "s", f.time);
  v.number(m + "_final_error", "m", f.final_error);
  v.optional(m + "_v_n", "m/s", f.normal_speed);
  v.optional(m + "_v_t", "m/s", f.tangential_speed);
  v.optional(m + "_impulse", "N s", f.impulse);
  v.number(m + "_min_clearance", "m", f.min_clearance);
  v.number(m + "_frame_rotation", "deg", f.frame_rotation_deg);
  v.optional(m + "_peak_rate_change", "rad/s^2", f.peak_rate_change);
}

template <class R, class V>
  requires std::same_as<std::remove_const_t<R>, MonteCarloRun>
void visitFields(R& r, V& v) {
  v.integer("run", "", r.run);
  visitFields(r.draw, v);
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) visitFields(r.flights[k], v, kMontecarloMethodNames[k]);
  v.fixed("compute_time", "s", 4, r.compute_time);
}

/// runs.csv's text: the header of a campaign of `links` links, then one line per run.
std::string runsCsv(const std::vector<MonteCarloRun>& runs, int links);

/// Percentiles of a sample (type 7; NaN where there is no finite value): summary.json's
/// {p5, p50, p95, min, max}.
struct Percentiles {
  double p5 = std::nan(""), p50 = std::nan(""), p95 = std::nan(""), min = std::nan(""), max = std::nan("");
};

/// A proportion k / n with its 95 % Wilson score interval.
struct Rate {
  std::size_t count = 0;
  double rate = 0.0;
  double low = 0.0, high = 1.0;
};

/// One method's part of the summary.
struct MethodSummary {
  Rate captured, true_captured, docked;
  std::map<std::string, std::size_t> statuses;     ///< runs per status text
  std::optional<std::size_t> within_accel_limit;   ///< runs within max_accel; none for the tracker
  Percentiles peak_rate_change, time, normal_speed, impulse, min_clearance, final_error, frame_rotation_deg;
};

/// A robust plan's certificate as the summary quotes it (the plan directory's robust record).
struct RobustBrief {
  bool certified = false;
  double docked = 0.0, wilson_low = 0.0;
  std::uint64_t seed = 0;
  double nominal_duration = 0.0;
};

/// The plan the campaign flew.
struct NominalPlanBrief {
  std::string objective;
  double duration = 0.0, normal_speed = 0.0, impulse = 0.0;
  double window_min = 0.0, window_max = 0.0;  ///< target.capture_speed [m/s]
  std::string source;                         ///< the plan directory flown; empty: planned by the campaign
  std::optional<RobustBrief> robust;          ///< none for a nominal plan
};

/// summary.json.
struct MonteCarloSummary {
  std::string problem;
  bool interrupted = false;
  std::size_t runs = 0, requested_runs = 0;
  std::uint64_t seed = 1;
  Json dispersions;  ///< the effective dispersions (the dispersion file's fields: campaign/dispersions.hpp)
  NominalPlanBrief nominal_plan;
  std::array<MethodSummary, kMontecarloMethods> methods;  ///< in kMontecarloMethodNames order
};

/// summary.json's object (docs/file-formats.md "summary.json"): numbers to 10 significant digits,
/// NaN as null.
Json montecarloSummaryJson(const MonteCarloSummary& summary);

}  // namespace symdock
