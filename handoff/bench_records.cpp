#include "handoff/bench_records.hpp"

namespace symdock {

std::string resultsCsv(const std::vector<BenchRecord>& runs) {
  std::string s = csvHeader(BenchRecord{}) + "\n";
  for (const BenchRecord& r : runs) s += csvLine(r) + "\n";
  return s;
}

}  // namespace symdock
