// symdock — the flight-c export (docs/file-formats.md "The flight-c folder", docs/flight.md §5.3):
// a folder that builds on its own for the flight computer:
//
//   symdock_flight.h sdf_host_names.h sdf_internal.h sdf_tracker.c sdf_kinematics.c
//   sdf_trajectory.c sdf_crc.c  the tracker's sources, byte-identical to flight/ (flightTrackerSources)
//   sdf_plan_data.h / .c        the plan as const C data: `extern const sdf_plan symdock_plan;`
//                               (flightPlanSource, handoff/flight_plan_source.hpp), both builds' CRC pairs
//   example/                    the example firmware for the QEMU MPS2 boards (docs/flight.md §5.4),
//                               byte-identical to flight/example/
//   Makefile                    host library (REAL = double or float), Cortex-M7 double, Cortex-M4F float,
//                               the example in QEMU (qemu-m7, qemu-m4f), the PIL firmware (pil-m7, pil-m4f)
//   README.md                   for integrators: calling sequence, build, CRCs
//   plan_data.json problem.yaml the recorded plan (the plan directory's files, verbatim)
//   export_metadata.json        the metadata: provenance, sizes, the CRCs, SHA-256 of every other file
//
// The plan source is a function of plan_data.json and problem.yaml alone (makeFlightPlanData with
// the validation's default options), so readFlightCFolder can regenerate it and refuse a folder
// whose compiled plan is not the recorded one.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/plan_data.hpp"

#include "planner/flight_tracker.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace symdock {

inline constexpr const char* kFlightCFormat = "flight-c";
inline constexpr const char* kFlightCMetadataFile = "export_metadata.json";
inline constexpr const char* kFlightCDefaultDir = "flight-c";  ///< default folder in the plan directory

/// The tracker's sources this symdock carries (name, bytes), in the order of the file comment.
std::vector<std::pair<std::string, std::string_view>> flightTrackerSources();

/// FlightReal from its spelling ("double", "float"); UsageError otherwise.
FlightReal flightRealOf(const std::string& text);

/// A rendered folder: the metadata and every file (name, bytes), export_metadata.json last.
struct FlightCFolder {
  Json meta;
  FlightPlanData plan;
  std::vector<std::pair<std::string, std::string>> files;
  std::size_t bytes() const;
};

/// Renders the folder of the plan `data` of `problem` (whose file's bytes are `problem_bytes`);
/// `real` is the Makefile's default build and the metadata's "real"; `created` the ISO 8601 UTC
/// creation time. Throws std::invalid_argument when the plan exceeds the C build's maxima.
FlightCFolder renderFlightC(const DockingProblem& problem, const std::string& problem_bytes, const PlanData& data,
                            FlightReal real, const std::string& created);

/// Writes `files` as the folder `dir`, whole or not at all: into a temporary sibling folder, then
/// renamed to `dir` (over an existing one by an atomic exchange where the file system has it).
/// An existing `dir` is replaced only when it is empty or a flight-c export folder (it holds
/// export_metadata.json of format flight-c). Throws OutputError.
void writeFlightCFolder(const std::filesystem::path& dir, const std::vector<std::pair<std::string, std::string>>& files);

/// Checks that `dir` can receive a flight-c folder (writeFlightCFolder's conditions) before the work.
void checkFlightCOutput(const std::filesystem::path& dir);

/// A flight-c folder read back and checked.
struct FlightCRead {
  Json meta;
  PlanData data;
  DockingProblem problem;  ///< problem.yaml, target override applied
  FlightPlanData plan;     ///< regenerated from plan_data.json and problem.yaml
  FlightReal real = FlightReal::Double;
  std::uint32_t crc = 0;   ///< flightPlanCrc(plan, real): the metadata's crc32
};

/// Whether `dir` looks like a flight-c folder (a directory holding export_metadata.json).
bool isFlightCFolder(const std::filesystem::path& dir);

/// Reads `dir` and checks, in order: export_metadata.json (schema symdock.export, its version,
/// format flight-c), the SHA-256 and size of every file it lists (and that every file of the folder
/// layout is listed), the tracker sources against flightTrackerSources(), the plan source against
/// the one regenerated from plan_data.json and problem.yaml, the metadata's CRC pairs against
/// flightPlanCrc, and sdf_init on the regenerated plan (double build). Throws CorruptError (exit 12)
/// naming the file and the cause.
FlightCRead readFlightCFolder(const std::filesystem::path& dir);

}  // namespace symdock
