// symdock CLI — what `export` and `verify` share: the plan data file that `plan --out` writes
// (plan_data.json, versioned), the sample table (the one thing every export format carries), its
// CRC-32, the SHA-256 of the problem file, the limit check, and the metadata object.
//
// Sample table (schema symdock.export 1). Rows: t_k = k / rate for k = 0, 1, ... while
// t_k < T - 1e-9 / rate, then t = T (the last interval is at most one period). Columns, in order
// (J = n - 1 physical joints, mirrored joints expanded: theta = fullJoints(q), SPEC §1 signs
// theta_j = psi_j - psi_{j+1}, the problem's joint order):
//   t [s], theta_1..theta_J [rad], thetadot_1..J [rad/s], thetaddot_1..J [rad/s^2],
//   tau_1..tau_J [N m] (the exact inverse dynamics of the symmetric chain, dynamics/symmetric_dynamics.hpp),
//   end_a_x, end_a_y [m], base_attitude [rad], base_rate [rad/s]
// q, qdot, qddot come from Trajectory::evaluate on the plan's collocation knots (the optimiser's own
// cubic Hermite interpolant). end_a and base_attitude (psi_1, the absolute angle of link 1) are the
// validation flight's on the true dynamics: the plan's own kinematics at t plus the flight's
// deviation from them, linearly interpolated in its trace (samples and substeps):
// end_a = p_A(q(t)) + e(t), psi_1 = c^T q(t) + r(t) (phi_1 = c^T q, SPEC §2; r holds the pi and
// the frame rotation), base_rate = c^T qdot(t) + r'(t) (r' the right-hand slope, left-hand at T).
// CRC: CRC-32/ISO-HDLC (boost::crc_32_type) over the table as little-endian IEEE-754 float64,
// row-major: exactly the csv data rows, whose %.17g text parses back to the same doubles.
#pragma once

#include "cli_common.hpp"

#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace symdock::cli {

inline constexpr const char* kPlanDataSchema = "symdock.plan_data";
inline constexpr int kPlanDataVersion = 1;
inline constexpr const char* kPlanDataFile = "plan_data.json";
inline constexpr const char* kPlanProblemFile = "problem.yaml";  ///< verbatim copy of the problem file
inline constexpr const char* kExportSchema = "symdock.export";
inline constexpr int kExportVersion = 1;
inline constexpr const char* kSymdockVersion = "0.1.0";
inline constexpr double kLimitTolerance = 1e-9;  ///< relative; beyond it a sample violates its limit

/// What `plan --out` stores for `export` (plan_data.json, schema kPlanDataSchema version
/// kPlanDataVersion): the knots at full precision (JSON doubles round-trip) and the validation trace.
struct PlanData {
  std::string problem_name, problem_sha256;
  std::string objective, planner, drive;
  std::uint64_t seed = 0;
  int nodes = 0;
  std::optional<Vec2> target_override;  ///< plan --target X,Y (the problem file's target otherwise) [m]
  Trajectory trajectory;          ///< the collocation knots, CubicHermite (retimed by the planner)
  /// The planner's uniform slow-down (PlanResult::retime_factor, plan.hpp); absent in files written
  /// before the planner retimed (their plans may exceed their limits between the knots).
  std::optional<double> retime_factor;
  Json validation;                ///< the plan's validation summary (plan.json's stages.validation)
  std::vector<double> trace_t;    ///< validation flight trace [s]
  std::vector<Vec2> trace_end_a;  ///< [m], inertial
  std::vector<double> trace_base_attitude;  ///< psi_1 [rad]
};

/// plan_data.json's text for a planned result.
std::string planDataJson(const PlanData& data);
/// Reads DIR/plan_data.json and checks schema and version; throws Error(kExitProblem) naming the
/// file and the field for a missing/invalid file, or kExitUsage when DIR has no plan data.
PlanData readPlanData(const std::filesystem::path& dir);

/// The lowercase hex SHA-256 of `bytes` (OpenSSL EVP).
std::string sha256Hex(const std::string& bytes);
/// CRC-32/ISO-HDLC of `bytes` (boost::crc_32_type).
std::uint32_t crc32(const std::string& bytes);
/// CRC-32/ISO-HDLC of the values as little-endian float64, in order.
std::uint32_t crc32Doubles(const std::vector<double>& values);
/// "0x%08x".
std::string crcHex(std::uint32_t crc);
/// The file's bytes; throws Error(code) naming it when it cannot be read.
std::string readBytes(const std::filesystem::path& path, ExitCode code);

struct Column {
  std::string name, unit;
};

/// The sample table plus its description. rows() x columns.size(), row-major.
struct SampleTable {
  std::vector<Column> columns;
  std::vector<double> data;  ///< row-major
  int joints = 0;            ///< J
  int rows() const { return columns.empty() ? 0 : static_cast<int>(data.size() / columns.size()); }
  int cols() const { return static_cast<int>(columns.size()); }
  double at(int row, int col) const { return data[static_cast<std::size_t>(row) * columns.size() + col]; }
  std::uint32_t crc() const { return crc32Doubles(data); }
  /// Column indices of the blocks.
  int colTheta(int j) const { return 1 + j; }
  int colRate(int j) const { return 1 + joints + j; }
  int colAccel(int j) const { return 1 + 2 * joints + j; }
  int colTorque(int j) const { return 1 + 3 * joints + j; }
  int colEndA() const { return 1 + 4 * joints; }
  int colBase() const { return 3 + 4 * joints; }
};

/// The columns for J joints (the file comment's order).
std::vector<Column> tableColumns(int joints);
/// "joint_1".."joint_J".
std::vector<std::string> jointNames(int joints);

/// Samples `data` at `rate` Hz (file comment). Throws InternalError if a value is not finite.
SampleTable sampleTable(const DockingProblem& problem, const PlanData& data, double rate);

/// The plan's exact peaks between the knots (planner/trajectory.hpp Trajectory::peaks) and its peak
/// joint torque computed as the collocation does (peakTorque, clearance_check_samples per interval).
struct PlanPeaks {
  double rate = 0.0, accel = 0.0, torque = 0.0;
};
PlanPeaks planPeaks(const DockingProblem& problem, const PlanData& data);

/// The limits a table is checked against (from the problem; in the metadata as "limits").
struct Limits {
  double position_min = 0.0, position_max = 0.0, rate = 0.0, accel = 0.0;
  std::optional<double> torque;
};
Limits limitsOf(const DockingProblem& problem);
Limits limitsFromJson(const Json& j);  ///< metadata "limits"; throws CorruptError if malformed
Json limitsJson(const Limits& l);

/// The first sample beyond a limit by more than kLimitTolerance relative (worst of all checks), as
/// the one-line message "joint_2 rate -0.5000001 rad/s at t = 1.2 s beyond max_rate 0.5 rad/s
/// (2.0e-07 relative; 3 samples beyond limits)"; nothing when every sample is within its limits.
std::optional<std::string> checkLimits(const SampleTable& table, const Limits& limits);

/// The metadata object of every format (README "symdock export": field names are a contract).
/// `created` is the ISO 8601 UTC creation time; crc32 is the table's.
Json exportMetadata(const DockingProblem& problem, const PlanData& data, const SampleTable& table, double rate,
                    const std::string& format, const std::string& created, const std::string& epoch);

/// Current UTC time as "YYYY-MM-DDTHH:MM:SS.mmmZ".
std::string utcNow();
/// Parses "YYYY-MM-DDTHH:MM:SS[.fff...][Z]" (UTC) into whole seconds since 1970 and nanoseconds.
std::optional<std::pair<std::int64_t, std::int64_t>> parseIso8601(const std::string& text);
/// Formats seconds + nanoseconds since 1970 as "YYYY-MM-DDTHH:MM:SS.fffffffff" (UTC, no zone suffix: CCSDS).
std::string formatIso8601(std::int64_t seconds, std::int64_t nanoseconds);

}  // namespace symdock::cli
