// symdock — tracker_log.csv. See tracker_log.hpp and docs/flight.md §6.
#include "handoff/tracker_log.hpp"

#include "kinematics/types.hpp"

#include <cstdio>

namespace symdock {

namespace {

/// The header line.
std::string trackerLogHeader(int joints) {
  std::string s = "t";
  for (int j = 1; j <= joints; ++j) s += ",theta_" + std::to_string(j);
  s += ",target_rel_x,target_rel_y,valid";
  for (int j = 1; j <= joints; ++j) s += ",rate_" + std::to_string(j);
  s += ",mode,status\n";
  return s;
}

/// One row: numbers as %.17g, valid / mode / status as integers.
std::string trackerLogLine(int joints, const FlightInput& in, const FlightOutput& out) {
  checkSize("tracker log: theta", in.theta.size(), joints);
  checkSize("tracker log: rate", out.rate.size(), joints);
  std::string s;
  char buf[64];
  auto num = [&](double v, bool comma) {
    std::snprintf(buf, sizeof buf, comma ? ",%.17g" : "%.17g", v);
    s += buf;
  };
  num(in.t, false);
  for (int j = 0; j < joints; ++j) num(in.theta(j), true);
  num(in.target_rel.x(), true);
  num(in.target_rel.y(), true);
  s += "," + std::to_string(in.valid);
  for (int j = 0; j < joints; ++j) num(out.rate(j), true);
  s += "," + std::to_string(out.mode) + "," + std::to_string(out.status) + "\n";
  return s;
}

}  // namespace

std::string trackerLogCsv(int joints, const std::vector<TrackerLogRow>& rows) {
  std::string s = trackerLogHeader(joints);
  for (const TrackerLogRow& row : rows) s += trackerLogLine(joints, row.in, row.out);
  return s;
}

}  // namespace symdock
