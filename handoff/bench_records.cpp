#include "handoff/bench_records.hpp"

namespace symdock {

std::string resultsCsv(const std::vector<BenchRecord>& runs) {
  std::string s = csvHeader(BenchRecord{}) + "\n";
  for (const BenchRecord& r : runs) s += csvLine(r) + "\n";
  return s;
}

Json benchSummaryJson(const BenchSummary& s) {
  auto n = [](double v) { return std::isfinite(v) ? Json(roundSig(v)) : Json(nullptr); };
  Json j;
  j["status"] = s.interrupted ? "interrupted" : "completed";
  j["problems"] = s.problems;
  j["runs"] = s.runs;
  j["planned_runs"] = s.planned_runs;
  Json m = Json::object();
  for (const BenchMethodSummary& x : s.methods) {
    m[x.method] = {{"runs", x.runs},
                   {"docked", x.docked},
                   {"success_rate", roundSig(static_cast<double>(x.docked) / static_cast<double>(x.runs))},
                   {"median_time", n(x.median_time)},
                   {"worst_time", n(x.worst_time)},
                   {"median_normal_speed", n(x.median_normal_speed)},
                   {"median_impulse", n(x.median_impulse)},
                   {"min_clearance", n(x.min_clearance)},
                   {"median_compute_time", n(x.median_compute_time)}};
  }
  j["methods"] = m;
  j["only_planner_docks"] = s.only_planner_docks;
  j["wall_time"] = roundSig(s.wall_time, 4);
  j["out"] = s.out ? Json(*s.out) : Json(nullptr);
  return j;
}

}  // namespace symdock
