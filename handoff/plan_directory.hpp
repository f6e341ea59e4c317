// symdock — a plan as files: the `plan --json` report and the plan directory that `symdock plan
// --out DIR` writes (docs/file-formats.md "The plan directory"):
//   plan.json       planJson() (the same object as `plan --json`)
//   trajectory.csv  the plan at 0.02 s steps plus t = T: t, q, qdot, qddot, end A and its velocity
//                   (the symmetric joint vector, end A of the symmetric model)
//   plan.svg        workspace, obstacles, snapshots, planned and validated end A paths, target
//   plan_data.json  PlanData (handoff/plan_data.hpp): what `export` reads
//   problem.yaml    the problem file's bytes, verbatim (plan_data.json records their SHA-256)
//   tracker_log.csv the validation's flight tracker log: one row per sdf_step call (trackerLogCsv,
//                   docs/flight.md §6), the input of the flight replays
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/output_set.hpp"
#include "handoff/plan_data.hpp"

#include "dynamics/simulation.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <optional>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

inline constexpr const char* kPlanJsonFile = "plan.json";
inline constexpr const char* kPlanTrajectoryFile = "trajectory.csv";
inline constexpr const char* kPlanSvgFile = "plan.svg";
inline constexpr const char* kPlanTrackerLogFile = "tracker_log.csv";

/// How a plan was made, beyond the problem and the result: recorded in plan.json and plan_data.json.
struct PlanRunInfo {
  std::string planner;  ///< the sampling planner (SamplingOptions::planner)
  std::uint64_t seed = 1;
  int nodes = 31;       ///< collocation nodes K
  Drive drive = Drive::Kinematic;  ///< the validation and comparison drive
  /// The problem's target position was overridden (`plan --target`): plan_data.json records it as
  /// target_override (the problem passed in holds the overridden position).
  bool target_overridden = false;
};
/// What a user asks of the planner: `symdock plan`'s options and symdock.plan's arguments.
struct PlanRequest {
  std::optional<PlanningSpec::Objective> objective;  ///< none: the problem's planning.objective
  std::string planner = "RRTConnect";                ///< one of plannerNames()
  std::uint64_t seed = 1;                            ///< the sampling seed
  int nodes = 31;                                    ///< collocation nodes K, in [3, kMaxPlanNodes]
  Drive drive = Drive::Kinematic;                    ///< the validation and comparison drive
  bool straight_first = true;                        ///< SamplingOptions::straight_first
};
inline constexpr int kMaxPlanNodes = 1000;

/// The PlanOptions of a request for `problem`. Throws UsageError naming an unknown planner or nodes
/// outside [3, kMaxPlanNodes].
PlanOptions planOptions(const DockingProblem& problem, const PlanRequest& request);

/// The run info of plan(problem, options): planner, seed, nodes and the validation drive.
PlanRunInfo planRunInfo(const PlanOptions& options, bool target_overridden = false);

/// The `plan --json` report of a plan() result (docs/commands.md "symdock plan"; the field names and
/// their order are a contract): problem, status, message, objective, duration, contact,
/// min_clearance, lower bound, the stages (sampling, bound, optimization, validation), the
/// resolved-rate comparison, robust (robustJson, null for a nominal plan), drive, total_time. Numbers are roundSig()ed; absent parts are null.
Json planJson(const DockingProblem& problem, const PlanResult& result, Drive drive);

/// The "robust" object of `plan --json` and plan.json (docs/commands.md "symdock plan"): the
/// certificate's fields in RobustCertificate's order, cost_percent, the dispersions as JSON.
Json robustJson(const RobustCertificate& certificate);

/// The plan data of a planned result (plan_data.json). Throws UsageError unless result.status is
/// Planned. `problem_bytes` are the problem file's bytes (their SHA-256 is recorded).
PlanData planDataOf(const DockingProblem& problem, const std::string& problem_bytes, const PlanResult& result,
                    const PlanRunInfo& info);

/// One row of trajectory.csv: the trajectory at t and the symmetric model's end A and its velocity.
struct PlanSample {
  double t = 0.0;        ///< [s]
  VecX q, qdot, qddot;   ///< the symmetric joint vector [rad], [rad/s], [rad/s^2]
  Vec2 end_a, v_a;       ///< end A of the symmetric model [m] and its velocity J_v qdot [m/s]
};
/// trajectory.csv's rows: a trajectory of `problem`'s symmetric model at 0.02 s steps plus t = T.
std::vector<PlanSample> planSamples(const DockingProblem& problem, const Trajectory& trajectory);
/// trajectory.csv of a trajectory of `problem`'s symmetric model: planSamples() as text (times to
/// 10 significant digits, the other numbers to 12).
std::string planTrajectoryCsv(const DockingProblem& problem, const Trajectory& trajectory);
/// DIR/trajectory.csv read back, the numbers as written: its header must be planTrajectoryCsv's for
/// `joints` symmetric joints. Throws UsageError when it is missing, Error(kExitProblem)
/// "<file>: <where>: <reason>" for another header, a short row or a cell that is not a number.
std::vector<PlanSample> readPlanTrajectory(const std::filesystem::path& dir, int joints);
/// plan.svg of a result with an optimised trajectory (throws UsageError without one).
std::string planSvg(const DockingProblem& problem, const PlanResult& result);

/// The six files of the plan directory, rendered (name, content), in the order of the file
/// comment. Throws UsageError unless result.status is Planned.
std::vector<std::pair<std::string, std::string>> renderPlanDirectory(const DockingProblem& problem,
                                                                     const std::string& problem_bytes,
                                                                     const PlanResult& result, const PlanRunInfo& info);

/// The output set of a plan directory: OutputSet::directory(dir, "plan.json"), which checks now
/// that DIR can be written (before a plan of minutes). Throws OutputError.
OutputSet planDirectoryOutput(const std::filesystem::path& dir);
/// Renders the plan directory and writes it into `out` (commit(): every file atomically, all or
/// none). Throws UsageError unless result.status is Planned, OutputError when a write fails.
void savePlanDirectory(OutputSet& out, const DockingProblem& problem, const std::string& problem_bytes,
                       const PlanResult& result, const PlanRunInfo& info);
/// The same into DIR (created if needed): planDirectoryOutput(dir), then savePlanDirectory(out, ...).
void savePlanDirectory(const std::filesystem::path& dir, const DockingProblem& problem, const std::string& problem_bytes,
                       const PlanResult& result, const PlanRunInfo& info);

/// A plan directory read back: plan_data.json (readPlanData) and problem.yaml checked against the
/// SHA-256 it records (readPlanProblem), with the target override applied.
struct PlanDirectory {
  PlanData data;
  DockingProblem problem;
  std::string problem_bytes;
};
PlanDirectory readPlanDirectory(const std::filesystem::path& dir);

}  // namespace symdock
