// symdock — the metadata object every export format carries (docs/file-formats.md "Metadata": the
// field names and their order are a contract).
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/plan_data.hpp"
#include "handoff/sample_table.hpp"

#include "problems/problem.hpp"

#include <string>

namespace symdock {

inline constexpr const char* kExportSchema = "symdock.export";
inline constexpr int kExportVersion = 1;

/// The metadata's opening fields, shared by every format and the flight-c folder: schema,
/// schema_version, format, symdock_version, problem (name, sha256), objective, planner, seed,
/// nodes, drive, target, and for a robust plan robust (its certificate's inputs and counts).
Json exportMetadataHead(const DockingProblem& problem, const PlanData& data, const std::string& format);

/// A robust plan's certificate inputs in the metadata ("robust", when the plan had a certificate):
/// its dispersions' SHA-256 against the recorded dispersions, its counts and seeds' consistency.
/// Throws CorruptError naming `where` and the field.
void checkRobustMetadata(const Json& metadata, const std::string& where);

/// The metadata of an export of the plan `data` of `problem` sampled at `rate` Hz into `table`:
/// schema, plan provenance, sizes, columns and units, frames, limits (limitsOf(problem)), the plan's
/// validation summary, `created` (ISO 8601 UTC creation time), `epoch` (UTC of t = 0, ISO 8601
/// without zone letter) and the table's crc32. `format` is the --format spelling.
Json exportMetadata(const DockingProblem& problem, const PlanData& data, const SampleTable& table, double rate,
                    const std::string& format, const std::string& created, const std::string& epoch);

}  // namespace symdock
