// symdock — the C flight tracker's inputs and outputs in C++ (sdf_input / sdf_output of
// flight/symdock_flight.h in double, docs/flight.md §2.4-§2.6), shared by the bridge
// (planner/flight_tracker.hpp) and validatePlan (planner/validation.hpp), which records them.
#pragma once

#include "kinematics/types.hpp"

namespace symdock {

/// sdf_mode and sdf_status values (symdock_flight.h; the bridge's .cpp checks them).
enum class FlightMode { Track = 1, Terminal = 2, Feedback = 3, Captured = 4, SafeHold = 5 };
inline constexpr int kFlightOk = 0;
inline constexpr int kFlightSingular = 14;  ///< SDF_ERR_SINGULAR
inline constexpr int kFlightTimeout = 15;   ///< SDF_ERR_TIMEOUT
inline constexpr unsigned kFlightValidEncoders = 1u, kFlightValidVision = 2u;

/// One sample's measurements (sdf_input in double).
struct FlightInput {
  double t = 0.0;                    ///< [s] since the plan's start
  VecX theta;                        ///< encoders (n-1) [rad]
  Vec2 target_rel = Vec2::Zero();    ///< target - end A in link 1's frame [m]
  unsigned valid = kFlightValidEncoders | kFlightValidVision;
};

/// One sample's output (sdf_output in double).
struct FlightOutput {
  VecX rate;                         ///< (n-1) [rad/s]
  int mode = 0;                      ///< FlightMode value
  int status = 0;                    ///< sdf_status value (= what step() returned)
  double t_next = 0.0;               ///< [s]
  double sigma_min = 0.0;            ///< [m/rad]
  double distance = 0.0;             ///< |target_rel| [m]
};

/// One row of tracker_log.csv (docs/flight.md §6): one sdf_step call's input and output.
struct TrackerLogRow {
  FlightInput in;
  FlightOutput out;
};

}  // namespace symdock
