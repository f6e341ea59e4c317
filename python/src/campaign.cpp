#include "bindings.hpp"

#include "campaign/bench.hpp"
#include "campaign/dispersions.hpp"
#include "campaign/montecarlo.hpp"
#include "convert.hpp"

#include <pybind11/stl.h>

namespace symdock::python {

namespace {

Dispersions dispersionsOf(const py::object& d) {
  if (d.is_none()) return {};
  if (py::isinstance<py::str>(d)) return loadDispersions(d.cast<std::string>());
  if (py::isinstance<py::dict>(d)) {
    // JSON is YAML: the dict goes through the dispersion file's parser and its checks.
    const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
    return parseDispersions(text, "<dispersions>");
  }
  throw UsageError("dispersions: expected None, a file path or a dict");
}

/// The summary dict with the rows as numpy columns under `key`; an interrupted campaign raises
/// symdock.InterruptedError carrying it as .summary.
py::dict finish(const CampaignRows& rows, const nlohmann::ordered_json& summary, const char* key, bool interrupted) {
  py::dict d = toPython(summary).cast<py::dict>();
  d[key] = csvColumns(rows.header, rows.rows);
  if (interrupted || rows.interrupted) {
    py::object cls = py::module_::import("symdock").attr("InterruptedError");
    py::object exc = cls(py::str("interrupted after " + std::to_string(rows.rows.size()) + " of " +
                                 std::to_string(rows.planned) + " runs"),
                         static_cast<int>(kExitInterrupted));
    exc.attr("summary") = d;
    PyErr_SetObject(cls.ptr(), exc.ptr());
    throw py::error_already_set();
  }
  return d;
}

py::dict montecarloPy(const Problem& problem, std::size_t runs, std::uint64_t seed, const py::object& dispersions,
                      int jobs) {
  MonteCarloOptions o;
  o.problem = problem.problem.source;
  o.runs = runs;
  o.seed = seed;
  o.jobs = jobs;
  o.dispersions = dispersionsOf(dispersions);
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  MonteCarloResult result;
  const bool interrupted = runInterruptible(
      [&] { result = runMontecarlo(prepareMontecarlo(o, problem.problem), control); }, [&] { stop.requestStop(); });
  return finish(result, result.summary, "runs", interrupted);
}

py::dict benchPy(const std::vector<std::string>& suites, int seeds, int jobs) {
  BenchOptions o;
  o.suite = suites;
  o.seeds = seeds;
  o.jobs = jobs;
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  BenchResult result;
  const bool interrupted = runInterruptible([&] { result = bench(o, control); }, [&] { stop.requestStop(); });
  return finish(result, result.summary, "results", interrupted);
}

}  // namespace

void bindCampaigns(py::module_& m) {
  m.def("montecarlo", &montecarloPy, py::arg("problem"), py::arg("runs"), py::arg("seed") = 1,
        py::arg("dispersions") = py::none(), py::arg("jobs") = 1,
        "The Monte Carlo campaign of `symdock montecarlo`: its summary dict, with ['runs'] the runs.csv columns.");
  m.def("bench", &benchPy, py::arg("suites"), py::arg("seeds") = 1, py::arg("jobs") = 1,
        "The benchmark campaign of `symdock bench`: its summary dict, with ['results'] the results.csv columns.");
}

}  // namespace symdock::python
