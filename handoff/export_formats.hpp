// symdock — the six export formats (docs/file-formats.md "The six formats"): writers and readers.
// Every writer takes the metadata object (exportMetadata(), handoff/export_metadata.hpp) and the
// sample table (handoff/sample_table.hpp) and returns the file's bytes; every reader parses a file
// back into the same two things.
//
//   csv        `# key: <JSON value>` metadata lines, one header row "name [unit]", one row per sample (%.17g)
//   json       {"metadata": {...}, "columns": [{"name", "unit"}], "data": {"<column>": [...]}}
//   c-header   C99 header: #defines (SYMDOCK_PLAN_ROWS, _COLS, _JOINTS, _PERIOD, _DURATION, _CRC32,
//              _SCHEMA_VERSION), static const double symdock_plan_table[ROWS][COLS] (%.17g),
//              static const char *const symdock_plan_columns[COLS], metadata JSON in a comment
//   ros2       trajectory_msgs/msg/JointTrajectory as YAML (yaml-cpp); metadata as `# symdock-metadata:`
//              comment lines (JSON); carries t, positions, velocities, accelerations, effort only
//   hdf5       libhdf5 (H5LT): dataset "samples" (rows x cols) and one per block ("time", "positions",
//              "velocities", "accelerations", "efforts", "end_a", "base_attitude", "base_rate"),
//              each with a "units" attribute; root attributes "schema", "schema_version", "crc32",
//              "metadata" (the JSON)
//   ccsds-aem  CCSDS 504.0-B-2 AEM 2.0 KVN, QUATERNION/ANGVEL (Q1 Q2 Q3 QC, scalar last, and the
//              angular velocity in deg/s) of link 1; metadata as `COMMENT symdock-metadata` lines
// ros2 and ccsds-aem do not carry the whole table: their metadata also holds "content_crc32", a
// CRC-32/ISO-HDLC over what they do carry (ros2: per point sec, nanosec, positions, velocities,
// accelerations, effort as little-endian float64; ccsds-aem: the bytes of the data lines, each with
// its '\n'), which verify recomputes; "crc32" (the table's) is the same in every format.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/sample_table.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// The six single-file formats' spellings, in the order of the file comment.
const std::vector<std::string>& exportFormats();
/// Every --format spelling: the six, then "flight-c" (a folder, handoff/export_format_flight.hpp).
const std::vector<std::string>& exportFormatNames();
/// The default file name in a plan directory for a format ("export.csv", "export.json", "export.h",
/// "export.ros2.yaml", "export.h5", "export.aem"; the folder "flight-c"). Throws UsageError for an
/// unknown format.
std::string defaultExportName(const std::string& format);

/// The file's bytes in `format` (one of exportFormats(), else UsageError). `meta` must come from
/// exportMetadata(); ros2 and ccsds-aem add their content_crc32 to it.
std::string renderExport(const std::string& format, Json meta, const SampleTable& table);

/// An export file read back.
struct ExportFile {
  std::string format;
  Json meta;
  /// The table as far as the format carries it (csv, json, c-header, hdf5: every column; ros2: t,
  /// theta, thetadot, thetaddot, tau with the rest 0; ccsds-aem: t, base_attitude, base_rate, the
  /// rest 0).
  SampleTable table;
  bool full_table = false;        ///< the whole table: its CRC is the metadata's crc32
  std::uint32_t content_crc = 0;  ///< recomputed CRC of what the file carries (the table's when full_table)
  std::string content_crc_key;    ///< "crc32" or "content_crc32": the metadata field it must equal
  bool joints = true;             ///< positions/rates/accelerations present (limits, replay)
  /// csv and c-header: where the table's text is not exactly the text symdock writes for the values
  /// it reads as (%.17g), e.g. a digit changed beyond the 17th significant one; nothing otherwise.
  /// verify refuses such a file after its CRC check.
  std::optional<std::string> text_mismatch;
};

/// Detects the format from the bytes and parses it; `path` names the file in errors. Throws
/// CorruptError when the content is corrupt or not a symdock export, naming the cause (line, field).
/// Checks the structure only (the CRC of csv, json, c-header, ros2 and hdf5 is verify's, the data
/// lines' CRC of ccsds-aem is checked here).
ExportFile readExport(const std::string& path, const std::string& bytes);

}  // namespace symdock
