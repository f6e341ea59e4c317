// The flights' traces as Python sees them (docs/python.md "Traces"): symdock.Trace records made from
// the libraries' typed traces, DockingTrace (dynamics/controllers.hpp) for simulate and
// ValidationResult (planner/validation.hpp) for a plan's validation flight.
#include "traces.hpp"

#include "convert.hpp"
#include "handoff/simulate_report.hpp"
#include "planner/flight_io.hpp"
#include "planner/flight_tracker.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace symdock::python {

namespace {

/// An array of str from C strings.
py::object stringArray(const std::vector<const char*>& values) {
  py::list l;
  for (const char* v : values) l.append(py::str(v));
  return py::module_::import("numpy").attr("array")(l, "str");
}

/// The resolved-rate controller's state of a sample's hold (DockingSample): rate_limited when its
/// command was scaled to max_rate, shortened when v = |dP| / dT < V_e, else full_speed.
const char* holdMode(const DockingSample& s) {
  if (s.rate_limited) return "rate_limited";
  if (s.shortened) return "shortened";
  return "full_speed";
}

}  // namespace

py::object simulationTrace(const DockingResult& r) {
  py::dict columns;
  for (const TraceColumn& c : simulateTraceColumns(r)) columns[py::str(c.name)] = toArray(c.values);
  const DockingTrace& tr = r.trace;
  // The mode of a trace point is that of the hold whose command it carries (DockingTrace::command:
  // the command held over the interval ending at t): the last sample before t; "rest" at t = 0.
  std::vector<const char*> mode(tr.size(), "rest");
  const std::vector<DockingSample>& log = r.sample_log;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const auto after = std::partition_point(log.begin(), log.end(),
                                            [&](const DockingSample& s) { return s.t < tr.t[i]; });
    if (after != log.begin()) mode[i] = holdMode(*std::prev(after));
  }
  py::dict f;
  f["t"] = columns["t"];
  f["end_a"] = pointsArray(tr.end_a);
  f["target"] = pointsArray(tr.target);
  f["theta"] = rowsArray(tr.theta);
  f["rates"] = rowsArray(tr.command);
  f["mode"] = stringArray(mode);
  f["base_attitude"] = columns["psi_1"];
  return record("Trace", columns, f);
}

py::object validationTrace(const DockingProblem& problem, const ValidationResult& v) {
  const std::size_t k = v.t.size();
  if (v.theta.size() != k || v.thetadot.size() != k || v.mode.size() != k) {
    throw InternalError("validationTrace: the flight was not recorded with ValidationOptions::record_joints");
  }
  std::vector<Vec2> target(k);
  for (std::size_t i = 0; i < k; ++i) target[i] = problem.target.position + problem.target.velocity * v.t[i];
  std::vector<const char*> mode(k);
  for (std::size_t i = 0; i < k; ++i) mode[i] = toString(static_cast<FlightMode>(v.mode[i]));
  const py::array_t<double> end_a = pointsArray(v.end_a), at = pointsArray(target);
  const py::array_t<double> theta = rowsArray(v.theta), rates = rowsArray(v.thetadot);

  py::dict columns;
  std::vector<std::pair<std::string, std::vector<double>>> flat;
  flat.emplace_back("t", v.t);
  const auto coordinate = [&](const std::vector<Vec2>& p, int c) {
    std::vector<double> out(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) out[i] = p[i](c);
    return out;
  };
  flat.emplace_back("end_a_x", coordinate(v.end_a, 0));
  flat.emplace_back("end_a_y", coordinate(v.end_a, 1));
  flat.emplace_back("target_x", coordinate(target, 0));
  flat.emplace_back("target_y", coordinate(target, 1));
  flat.emplace_back("base_attitude", v.base_attitude);
  const std::size_t nj = k == 0 ? 0 : static_cast<std::size_t>(v.theta.front().size());
  for (const auto& [name, rows] : {std::pair{"theta", &v.theta}, std::pair{"thetadot", &v.thetadot}}) {
    for (std::size_t j = 0; j < nj; ++j) {
      std::vector<double> c(k);
      for (std::size_t i = 0; i < k; ++i) c[i] = (*rows)[i](static_cast<Eigen::Index>(j));
      flat.emplace_back(std::string(name) + "_" + std::to_string(j + 1), std::move(c));
    }
  }
  columns = columnsToDict(flat);
  columns["mode"] = stringArray(mode);

  py::dict f;
  f["t"] = columns["t"];
  f["end_a"] = end_a;
  f["target"] = at;
  f["theta"] = theta;
  f["rates"] = rates;
  f["mode"] = columns["mode"];
  f["base_attitude"] = columns["base_attitude"];
  return record("Trace", columns, f);
}

}  // namespace symdock::python
