// symdock — the report of a docking flight (what `symdock simulate` prints with --json, and the
// files of `simulate --out DIR`, docs/file-formats.md "Simulate output"):
//   summary.json  simulateJson() (the same object as `simulate --json`)
//   trace.csv     the flight's trace: joints, psi_1, ends A and B, v_A, commands, momenta, energy, target
//   trace.svg     the structure's motion, end A and B paths, the docking ellipse, the target
//   speed.svg     end A speed: instantaneous, sampled |dP_A| / dT, and V_e (paper Fig. 6)
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/output_set.hpp"

#include "dynamics/controllers.hpp"
#include "problems/problem.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

/// The controller label of an open-loop replay of constant joint rates (simulateOpenLoop).
inline constexpr const char* kOpenLoopController = "open-loop";
inline constexpr const char* kSimulateSummaryFile = "summary.json";

/// The `simulate --json` object of a flight of `problem` (docs/commands.md "symdock simulate"; the
/// field names and their order are a contract). `controller` is toString(ControllerKind) or
/// kOpenLoopController.
Json simulateJson(const DockingProblem& problem, const std::string& controller, const DockingResult& result);

/// One column of trace.csv: its name and unit (the header cell is "name [unit]"), the number format
/// of its cells and its values, one per trace point.
struct TraceColumn {
  std::string name, unit;
  const char* format;  ///< a fmt format string for one double, e.g. "{:.12g}"
  std::vector<double> values;
};
/// The columns of trace.csv in file order: t, theta_1..theta_{n-1}, psi_1, end_a_x, end_a_y,
/// end_b_x, end_b_y, v_a_x, v_a_y, cmd_1..cmd_{n-1}, L, p_x, p_y, T, W, target_x, target_y (Python's
/// SimulationResult.trace has the same names and the full doubles).
std::vector<TraceColumn> simulateTraceColumns(const DockingResult& result);
/// trace.csv of a flight: one row per trace point (samples and substeps), the cells of
/// simulateTraceColumns.
std::string simulateTraceCsv(const DockingResult& result);
/// trace.svg: the structure every few seconds, end A and B paths, the docking ellipse, the target.
std::string simulateTraceSvg(const DockingProblem& problem, const std::string& controller, const DockingResult& result);
/// speed.svg: instantaneous and sampled end A speed against V_e.
std::string simulateSpeedSvg(const DockingProblem& problem, const std::string& controller, const DockingResult& result);

/// The four files of `simulate --out DIR`, rendered (name, content), in the order of the file comment.
std::vector<std::pair<std::string, std::string>> renderSimulateDirectory(const DockingProblem& problem,
                                                                         const std::string& controller,
                                                                         const DockingResult& result);
/// OutputSet::directory(dir, "summary.json"): checks now that DIR can be written. Throws OutputError.
OutputSet simulateDirectoryOutput(const std::filesystem::path& dir);
/// Renders the four files and writes them into `out` (all or none). Throws OutputError.
void saveSimulateDirectory(OutputSet& out, const DockingProblem& problem, const std::string& controller,
                           const DockingResult& result);
/// The same into DIR (created if needed).
void saveSimulateDirectory(const std::filesystem::path& dir, const DockingProblem& problem, const std::string& controller,
                           const DockingResult& result);

}  // namespace symdock
