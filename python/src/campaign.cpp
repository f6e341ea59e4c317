#include "bindings.hpp"

#include "campaign/bench.hpp"
#include "campaign/dispersions.hpp"
#include "campaign/montecarlo.hpp"
#include "campaign/journal.hpp"
#include "campaign/runner.hpp"
#include "convert.hpp"
#include "handoff/checksum.hpp"
#include "handoff/output_set.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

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

using OptionalPath = std::optional<std::filesystem::path>;

/// The output directory and journal of out= and resume=, as the CLI maps --out and --resume
/// (campaignDirectory): resume alone writes into its directory; both must name one directory.
CampaignDirectory directoryOf(const OptionalPath& out, const OptionalPath& resume) {
  auto text = [](const char* name, const OptionalPath& p) {
    if (p && p->empty()) throw UsageError(std::string(name) + ": must be a directory path, got an empty one");
    return p ? p->string() : std::string();
  };
  return campaignDirectory(text("out", out), text("resume", resume), "out", "resume");
}

/// The output directory's files, checked before the campaign starts as the CLI checks --out; none
/// without a directory.
std::optional<OutputSet> outputOf(const CampaignDirectory& dir, const std::string& probe_file) {
  if (dir.out.empty()) return std::nullopt;
  Distribution single;
  return campaignOutput(dir.out, probe_file, single);
}

py::dict montecarloPy(const Problem& problem, std::size_t runs, std::uint64_t seed, const py::object& dispersions,
                      int jobs, const OptionalPath& out_dir, const OptionalPath& resume) {
  const CampaignDirectory dir = directoryOf(out_dir, resume);
  std::optional<OutputSet> out = outputOf(dir, "runs.csv");
  MonteCarloOptions o;
  o.problem = problem.problem.source;
  o.runs = runs;
  o.seed = seed;
  o.jobs = jobs;
  o.dispersions = dispersionsOf(dispersions);
  o.journal = dir.journal;
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  MonteCarloResult result;
  const bool interrupted = runInterruptible(
      [&] {
        MonteCarloCampaign campaign = prepareMontecarlo(o, problem.problem);
        // The campaign's identity names the problem by its bytes: the YAML text it was read from,
        // which for load_problem are the file's bytes (so a journal of the CLI's campaign resumes here).
        campaign.problem_sha256 = sha256Hex(problem.yaml);
        result = runMontecarlo(campaign, control);
        if (out) writeMontecarloFiles(result, *out);
      },
      [&] { stop.requestStop(); });
  return finish(result, result.summary, "runs", interrupted);
}

py::dict benchPy(const std::vector<std::string>& suites, int seeds, int jobs, const OptionalPath& out_dir,
                 const OptionalPath& resume) {
  const CampaignDirectory dir = directoryOf(out_dir, resume);
  std::optional<OutputSet> out = outputOf(dir, "results.csv");
  BenchOptions o;
  o.suite = suites;
  o.seeds = seeds;
  o.jobs = jobs;
  o.journal = dir.journal;
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  BenchResult result;
  const bool interrupted = runInterruptible(
      [&] {
        result = bench(o, control);
        if (out) {
          writeBenchFiles(result, *out);
          result.summary["out"] = out->dir().string();
        }
      },
      [&] { stop.requestStop(); });
  return finish(result, result.summary, "results", interrupted);
}

}  // namespace

void bindCampaigns(py::module_& m) {
  m.def("montecarlo", &montecarloPy, py::arg("problem"), py::arg("runs"), py::arg("seed") = 1,
        py::arg("dispersions") = py::none(), py::arg("jobs") = 1, py::arg("out") = py::none(), py::arg("resume") = py::none(),
        "The Monte Carlo campaign of `symdock montecarlo`: its summary dict, with ['runs'] the runs.csv columns; "
        "`out` writes its files (journaling the runs meanwhile), `resume` continues the campaign journaled there.");
  m.def("bench", &benchPy, py::arg("suites"), py::arg("seeds") = 1, py::arg("jobs") = 1, py::arg("out") = py::none(),
        py::arg("resume") = py::none(),
        "The benchmark campaign of `symdock bench`: its summary dict, with ['results'] the results.csv columns; "
        "`out` writes its files (journaling the runs meanwhile), `resume` continues the campaign journaled there.");
}

}  // namespace symdock::python
