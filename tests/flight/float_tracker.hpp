// The float build's tracker (symdock::flight_float) behind the bridge's FlightTracker interface:
// the float twin of makeFlightTracker() for the software-in-the-loop tests. Its translation unit is
// compiled against the float header (SDF_REAL=float, SDF_HOST_FLOAT_NAMES); this header names no C type.
#pragma once

#include "planner/flight_tracker.hpp"

#include <memory>

namespace symdock::flight_testing {

/// Initialised on its own float copy of the plan (throws std::invalid_argument unless sdf_init is OK).
/// Inputs are rounded to float as a flight computer's would be; outputs widened back to double.
std::unique_ptr<FlightTracker> makeFloatFlightTracker(const FlightPlanData& plan);

}  // namespace symdock::flight_testing
