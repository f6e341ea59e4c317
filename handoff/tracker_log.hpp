// symdock — tracker_log.csv (docs/flight.md §6): the flight tracker's log, one row per sdf_step call
// of a flight (ValidationResult::tracker_log, planner/validation.hpp): the plan directory's
// tracker_log.csv (handoff/plan_directory.hpp), verify's out/tracker_log.csv (handoff/verify.hpp),
// the input of the flight replays (flight/target/replay).
#pragma once

#include "planner/flight_io.hpp"

#include <string>
#include <vector>

namespace symdock {

/// The log's text for `joints` joints: a header line, then one line per row with the columns
/// t, theta_1..theta_{joints}, target_rel_x, target_rel_y, valid, rate_1..rate_{joints}, mode, status;
/// numbers as %.17g (they read back as the same doubles), valid / mode / status as integers.
/// Throws std::invalid_argument for a row whose theta or rate is not of size `joints`.
std::string trackerLogCsv(int joints, const std::vector<TrackerLogRow>& rows);

}  // namespace symdock
