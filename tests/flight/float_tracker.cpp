// The float build's tracker behind FlightTracker (float_tracker.hpp).
#include "float_tracker.hpp"

#include "symdock_flight.h"

#include <stdexcept>
#include <string>
#include <type_traits>

#if !SDF_REAL_IS_FLOAT || !defined(SDF_HOST_FLOAT_NAMES)
#error "float_tracker.cpp must be compiled against the float build (link symdock::flight_float)"
#endif

#include "planner/flight_tracker_bridge.inc"

namespace symdock::flight_testing {

static_assert(std::is_same_v<sdf_real, float>);

std::unique_ptr<FlightTracker> makeFloatFlightTracker(const FlightPlanData& plan) {
  return std::make_unique<CFlightTracker>(plan, "makeFloatFlightTracker");
}

}  // namespace symdock::flight_testing
