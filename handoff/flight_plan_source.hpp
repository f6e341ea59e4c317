// symdock — the flight plan as C source for the flight processor (docs/flight.md §5.3): the
// flight-c folder's sdf_plan_data.h and sdf_plan_data.c (handoff/export_format_flight.hpp), which
// `symdock verify` regenerates from the folder's recorded plan and compares byte for byte.
#pragma once

#include "handoff/output_set.hpp"

#include "planner/flight_tracker.hpp"

#include <string>

namespace symdock {

inline constexpr const char* kFlightPlanHeaderFile = "sdf_plan_data.h";
inline constexpr const char* kFlightPlanSourceFile = "sdf_plan_data.c";

/// The plan as const C data for either build: sdf_plan_data.h (`extern const sdf_plan
/// symdock_plan;` and the sizes as macros) and sdf_plan_data.c (the arrays and symdock_plan, values
/// as %.17g double literals cast to sdf_real, the CRC pairs of both builds chosen by
/// SDF_REAL_IS_FLOAT). The text is a function of the plan data only.
struct FlightPlanSource {
  std::string header, source;
};
FlightPlanSource flightPlanSource(const FlightPlanData& plan);

/// Queues flightPlanSource(plan) in `out` as sdf_plan_data.h and sdf_plan_data.c (written by the
/// caller's out.commit(), all or nothing with the set's other files).
void addFlightPlanSource(OutputSet& out, const FlightPlanData& plan);

/// Writes flightPlanSource(plan) as `directory`/sdf_plan_data.h and sdf_plan_data.c, atomically and
/// both or neither (OutputSet::directory: `directory` is created when missing; its parent must
/// exist). Throws OutputError naming the path.
void writeFlightPlanSource(const FlightPlanData& plan, const std::string& directory);

}  // namespace symdock
