// symdock — the joint limits a sample table is checked against (by export before writing, by verify
// on every sample a file carries): the problem's position, rate, acceleration and torque limits.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/sample_table.hpp"

#include "problems/problem.hpp"

#include <optional>
#include <string>

namespace symdock {

/// Relative tolerance of the limit check: a sample beyond its limit by more than this fraction of
/// the limit violates it.
inline constexpr double kLimitTolerance = 1e-9;

/// The limits of a table (the metadata's "limits").
struct Limits {
  double position_min = 0.0, position_max = 0.0;  ///< [rad]
  double rate = 0.0;                              ///< max |thetadot| [rad/s]
  double accel = 0.0;                             ///< max |thetaddot| [rad/s^2]
  std::optional<double> torque;                   ///< max |tau| [N m]; none: not limited
};
/// The problem's joint limits (problems/problem.hpp JointSpec).
Limits limitsOf(const DockingProblem& problem);
/// The metadata "limits" object: {"position": [min, max], "rate", "acceleration", "torque" (or
/// null), "relative_tolerance"}.
Json limitsJson(const Limits& limits);
/// Inverse of limitsJson; throws CorruptError when `j` is malformed.
Limits limitsFromJson(const Json& j);

/// The worst sample beyond a limit by more than kLimitTolerance relative, as one line naming the
/// joint, the limit, the value, the time and the count of violations, e.g. "joint_2 rate
/// |thetadot| (max_rate) = 0.5000001 rad/s at t = 1.2 s is beyond the limit 0.5 rad/s by 2e-07
/// relative (tolerance 1e-09; 3 sample value(s) beyond limits: 3 rate |thetadot| (max_rate))";
/// nothing when every sample is within its limits. Checks theta, thetadot, thetaddot and (when
/// limited) tau of every row.
std::optional<std::string> checkLimits(const SampleTable& table, const Limits& limits);

}  // namespace symdock
