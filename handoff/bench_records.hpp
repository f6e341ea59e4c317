// symdock handoff — the typed record of a bench run and its renderer: a row of results.csv and a
// line of the campaign journal (docs/file-formats.md "results.csv"). The campaign that fills it:
// campaign/bench.hpp.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/record_codec.hpp"

#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace symdock {

/// One run of a bench campaign: a method on a problem with a seed.
struct BenchRecord {
  std::string problem;         ///< the problem's name
  std::size_t links = 0;
  std::string method;          ///< one of benchMethods() (campaign/bench.hpp)
  std::uint64_t seed = 1;      ///< sampling seed (plans) and noise seed
  std::string drive;           ///< "kinematic" or "torque"
  std::string status;          ///< the controller's DockingStatus or the plan's PlanStatus, as text
  bool docked = false;
  std::string failure;         ///< why it did not dock ("" when docked)
  std::optional<double> time, final_error;                  ///< [s], [m] of the flight
  std::optional<double> normal_speed, tangential_speed, impulse;  ///< [m/s], [m/s], [N s]; captured runs only
  std::optional<double> min_clearance;                      ///< of the true chain [m]
  std::optional<double> joint_excursion;                    ///< [deg]; resolved-rate runs only
  std::string sampling_status;                              ///< plans only ("" otherwise)
  std::optional<double> path_length, waypoints, goal_states;  ///< [rad], counts; plans only
  double sampling_time = std::nan("");                      ///< [s] (a wall clock); NaN without sampling
  double compute_time = 0.0;                                ///< [s] (a wall clock)
};

/// The fields of a record in column order (handoff/record_codec.hpp).
template <class R, class V>
  requires std::same_as<std::remove_const_t<R>, BenchRecord>
void visitFields(R& r, V& v) {
  v.text("problem", r.problem);
  v.integer("links", "", r.links);
  v.text("method", r.method);
  v.integer("seed", "", r.seed);
  v.text("drive", r.drive);
  v.text("status", r.status);
  v.flag("docked", r.docked);
  v.text("failure", r.failure);
  v.optional("time", "s", r.time);
  v.optional("final_error", "m", r.final_error);
  v.optional("v_n", "m/s", r.normal_speed);
  v.optional("v_t", "m/s", r.tangential_speed);
  v.optional("impulse", "N s", r.impulse);
  v.optional("min_clearance", "m", r.min_clearance);
  v.optional("joint_excursion", "deg", r.joint_excursion);
  v.text("sampling_status", r.sampling_status);
  v.optional("path_length", "rad", r.path_length);
  v.optional("waypoints", "", r.waypoints);
  v.optional("goal_states", "", r.goal_states);
  v.fixed("sampling_time", "s", 6, r.sampling_time);
  v.fixed("compute_time", "s", 4, r.compute_time);
}

/// results.csv's text: the header, then one line per run.
std::string resultsCsv(const std::vector<BenchRecord>& runs);

/// One method's part of a bench summary (NaN where no run docked).
struct BenchMethodSummary {
  std::string method;
  std::size_t runs = 0, docked = 0;
  double median_time = std::nan(""), worst_time = std::nan("");  ///< [s] of the docked runs
  double median_normal_speed = std::nan(""), median_impulse = std::nan("");  ///< [m/s], [N s] of the docked runs
  double min_clearance = std::nan("");        ///< [m] over every run
  double median_compute_time = std::nan("");  ///< [s] (a wall clock)
};

/// `symdock bench --json` (docs/commands.md "symdock bench").
struct BenchSummary {
  bool interrupted = false;
  std::size_t problems = 0, runs = 0, planned_runs = 0;
  std::vector<BenchMethodSummary> methods;     ///< in benchMethods() order, the methods that ran
  std::vector<std::string> only_planner_docks; ///< the problems where a plan docks and no controller does
  double wall_time = 0.0;                      ///< [s]
  std::optional<std::string> out;              ///< the output directory written, if any
};

/// The summary's JSON object: numbers to 10 significant digits (the wall time to 4), NaN as null.
Json benchSummaryJson(const BenchSummary& summary);

}  // namespace symdock
