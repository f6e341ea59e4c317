// symdock — the wide host build of the C flight tracker (docs/flight.md §5.1) behind FlightTracker:
// the ground tracker of plans with more joints than the flight build's SDF_MAX_JOINTS. This file is
// compiled with the wide build's definitions (SYMDOCK_FLIGHT_WIDE_DEFINITIONS in flight/CMakeLists.txt).
#include "planner/flight_tracker.hpp"

#include "symdock_flight.h"

#include <memory>
#include <stdexcept>
#include <string>

#if !defined(SDF_HOST_WIDE_NAMES) || SDF_REAL_IS_FLOAT
#error "flight_tracker_wide.cpp must be compiled with the wide build's definitions (double, SDF_HOST_WIDE_NAMES)"
#endif

#include "planner/flight_tracker_bridge.inc"

namespace symdock {

int wideFlightMaxJoints() { return SDF_MAX_JOINTS; }

std::unique_ptr<FlightTracker> makeWideFlightTracker(const FlightPlanData& plan) {
  return std::make_unique<CFlightTracker>(plan, "makeWideFlightTracker");
}

}  // namespace symdock
