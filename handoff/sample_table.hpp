// symdock — the sample table: the one thing every export format carries (docs/file-formats.md
// "The sample table").
//
// Rows: t_k = k / rate for k = 0, 1, ... while t_k < T - 1e-9 / rate, then t = T (the last interval
// is at most one period). Columns, in order (J = n - 1 physical joints, mirrored joints expanded:
// theta = fullJoints(q), theta_j = psi_j - psi_{j+1} (docs/physics.md §1), the problem's joint order):
//   t [s], theta_1..theta_J [rad], thetadot_1..J [rad/s], thetaddot_1..J [rad/s^2],
//   tau_1..tau_J [N m] (the exact inverse dynamics of the symmetric chain, dynamics/symmetric_dynamics.hpp),
//   end_a_x, end_a_y [m], base_attitude [rad], base_rate [rad/s]
// q, qdot, qddot come from Trajectory::evaluate on the plan's collocation knots (the optimiser's own
// cubic Hermite interpolant). end_a and base_attitude (psi_1, the absolute angle of link 1) are the
// validation flight's on the true dynamics: the plan's own kinematics at t plus the flight's
// deviation from them, linearly interpolated in its trace (samples and substeps):
// end_a = p_A(q(t)) + e(t), psi_1 = c^T q(t) + r(t) (phi_1 = c^T q, docs/physics.md §3; r holds the
// pi and the frame rotation), base_rate = c^T qdot(t) + r'(t) (r' the right-hand slope, left-hand at T).
// CRC: CRC-32/ISO-HDLC over the table as little-endian IEEE-754 float64, row-major: exactly the csv
// data rows, whose %.17g text parses back to the same doubles.
#pragma once

#include "handoff/checksum.hpp"
#include "handoff/plan_data.hpp"

#include "problems/problem.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace symdock {

struct Column {
  std::string name, unit;
};

/// The sample table plus its description: rows() x cols(), row-major.
struct SampleTable {
  std::vector<Column> columns;
  std::vector<double> data;  ///< row-major
  int joints = 0;            ///< J
  int rows() const { return columns.empty() ? 0 : static_cast<int>(data.size() / columns.size()); }
  int cols() const { return static_cast<int>(columns.size()); }
  double at(int row, int col) const { return data[static_cast<std::size_t>(row) * columns.size() + col]; }
  /// CRC-32/ISO-HDLC of data as little-endian float64 (crc32Doubles).
  std::uint32_t crc() const { return crc32Doubles(data); }
  /// Column indices of the blocks (j from 0).
  int colTheta(int j) const { return 1 + j; }
  int colRate(int j) const { return 1 + joints + j; }
  int colAccel(int j) const { return 1 + 2 * joints + j; }
  int colTorque(int j) const { return 1 + 3 * joints + j; }
  int colEndA() const { return 1 + 4 * joints; }
  int colBase() const { return 3 + 4 * joints; }
};

/// The columns for J joints (the order of the file comment).
std::vector<Column> tableColumns(int joints);
/// "joint_1".."joint_J".
std::vector<std::string> jointNames(int joints);
/// A table of J joints with its columns and no rows.
SampleTable emptyTable(int joints);

/// Samples the plan `data` of `problem` at `rate` Hz (file comment). Throws Error(kExitProblem) when
/// the plan's joint count is not the problem's, InternalError if a value is not finite.
SampleTable sampleTable(const DockingProblem& problem, const PlanData& data, double rate);

/// The plan's exact peaks between the knots (Trajectory::peaks, planner/trajectory.hpp) and its peak
/// joint torque computed as the collocation does (peakTorque, clearance_check_samples per interval;
/// 0 when the problem has no torque limit).
struct PlanPeaks {
  double rate = 0.0, accel = 0.0, torque = 0.0;
};
PlanPeaks planPeaks(const DockingProblem& problem, const PlanData& data);

}  // namespace symdock
