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
#include <mutex>
#include <optional>
#include <string>

namespace symdock::python {

namespace {


/// Typed columns as a dict of numpy arrays: float64 for numbers (NaN where not applicable; flags
/// 1 / 0), str for texts.
py::dict columnsDict(const std::vector<RecordColumn>& columns) {
  py::dict d;
  for (const RecordColumn& c : columns) {
    if (c.is_text) {
      py::list l;
      for (const std::string& t : c.texts) l.append(py::str(t));
      d[py::str(c.name)] = py::module_::import("numpy").attr("array")(l, "str");
    } else {
      d[py::str(c.name)] = toArray(c.numbers);
    }
  }
  return d;
}

/// The summary dict; an interrupted campaign raises symdock.InterruptedError carrying it as .summary.
py::dict finish(py::dict d, std::size_t done, std::size_t planned, bool interrupted) {
  if (interrupted) {
    py::object cls = py::module_::import("symdock").attr("InterruptedError");
    py::object exc = cls(py::str("interrupted after " + std::to_string(done) + " of " + std::to_string(planned) + " runs"),
                         static_cast<int>(kExitInterrupted));
    exc.attr("summary") = d;
    PyErr_SetObject(cls.ptr(), exc.ptr());
    throw py::error_already_set();
  }
  return d;
}

using OptionalPath = std::optional<std::filesystem::path>;

/// progress=: the campaign's reports (CampaignProgress, campaign/runner.hpp) handed to a Python
/// callable on the calling thread, at most one per poll of runInterruptible (every 100 ms) and the
/// last one (finished) always: the runs' threads only store the latest report, so they never wait
/// for the GIL.
class ProgressRelay {
 public:
  explicit ProgressRelay(py::object callback) : callback_(std::move(callback)) {}
  /// The campaign's callback (none without a Python callable).
  ProgressCallback sink() {
    if (callback_.is_none()) return {};
    return [this](const CampaignProgress& p) {
      const std::lock_guard<std::mutex> lock(mutex_);
      latest_ = p;
    };
  }
  /// Calls the Python callable with the latest report not yet delivered, as a dict.
  void deliver() {
    std::optional<CampaignProgress> p;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      p.swap(latest_);
    }
    if (!p) return;
    py::dict d;
    d["done"] = p->done;
    d["total"] = p->total;
    d["elapsed"] = p->elapsed;
    d["rate"] = p->rate;
    d["eta"] = p->eta;
    d["finished"] = p->finished;
    d["interrupted"] = p->interrupted;
    d["resumed"] = p->resumed;
    callback_(d);
  }

 private:
  py::object callback_;
  std::mutex mutex_;
  std::optional<CampaignProgress> latest_;
};

void checkCallback(const py::object& progress) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    throw UsageError("progress: must be None or a callable taking one dict");
  }
}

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

py::dict montecarloPy(const py::object& problem_arg, std::size_t runs, std::uint64_t seed, const py::object& dispersions,
                      int jobs, const OptionalPath& out_dir, const OptionalPath& resume, const py::object& progress,
                      const OptionalPath& plan_dir) {
  checkCallback(progress);
  if (problem_arg.is_none() == !plan_dir) {
    throw UsageError("montecarlo: give either problem (plan it) or plan= (a plan directory to fly), not both or neither");
  }
  if (!problem_arg.is_none() && !py::isinstance<Problem>(problem_arg)) {
    throw UsageError("montecarlo: problem must be a symdock.Problem (load_problem) or None with plan=");
  }
  const CampaignDirectory dir = directoryOf(out_dir, resume);
  std::optional<OutputSet> out = outputOf(dir, "runs.csv");
  MonteCarloOptions o;
  if (plan_dir) o.plan = plan_dir->string();
  o.runs = runs;
  o.seed = seed;
  o.jobs = jobs;
  o.dispersions = dispersionsOf(dispersions);
  o.journal = dir.journal;
  StopSource stop;
  ProgressRelay relay(progress);
  CampaignControl control;
  control.stop = stop.token();
  control.progress = relay.sink();
  MonteCarloResult result;
  const bool interrupted = runInterruptible(
      [&] {
        MonteCarloCampaign campaign;
        if (plan_dir) {
          campaign = prepareMontecarlo(o);  // the directory's problem and plan
        } else {
          const Problem& problem = problem_arg.cast<const Problem&>();
          o.problem = problem.problem.source;
          campaign = prepareMontecarlo(o, problem.problem);
          // The campaign's identity names the problem by its bytes: the YAML text it was read from,
          // which for load_problem are the file's bytes (so a journal of the CLI's campaign resumes here).
          campaign.problem_sha256 = sha256Hex(problem.yaml);
        }
        result = runMontecarlo(campaign, control);
        if (out) writeMontecarloFiles(result, *out);
      },
      [&] { stop.requestStop(); }, [&] { relay.deliver(); });
  py::dict d = toPython(result.summaryJson()).cast<py::dict>();
  d["runs"] = columnsDict(recordColumns(result.runs, MonteCarloRun::sized(result.links)));
  return finish(d, result.runs.size(), result.planned, interrupted || result.interrupted);
}

py::dict benchPy(const std::vector<std::string>& suites, int seeds, int jobs, const OptionalPath& out_dir,
                 const OptionalPath& resume, const py::object& progress) {
  checkCallback(progress);
  const CampaignDirectory dir = directoryOf(out_dir, resume);
  std::optional<OutputSet> out = outputOf(dir, "results.csv");
  BenchOptions o;
  o.suite = suites;
  o.seeds = seeds;
  o.jobs = jobs;
  o.journal = dir.journal;
  StopSource stop;
  ProgressRelay relay(progress);
  CampaignControl control;
  control.stop = stop.token();
  control.progress = relay.sink();
  BenchResult result;
  const bool interrupted = runInterruptible(
      [&] {
        result = bench(o, control);
        if (out) {
          writeBenchFiles(result, *out);
          result.summary.out = out->dir().string();
        }
      },
      [&] { stop.requestStop(); }, [&] { relay.deliver(); });
  py::dict d = toPython(result.summaryJson()).cast<py::dict>();
  d["results"] = columnsDict(recordColumns(result.runs, BenchRecord{}));
  return finish(d, result.runs.size(), result.planned, interrupted || result.interrupted);
}

}  // namespace

void bindCampaigns(py::module_& m) {
  m.def("montecarlo", &montecarloPy, py::arg("problem"), py::arg("runs"), py::arg("seed") = 1,
        py::arg("dispersions") = py::none(), py::arg("jobs") = 1, py::arg("out") = py::none(), py::arg("resume") = py::none(),
        py::arg("progress") = py::none(), py::arg("plan") = py::none(),
        "The Monte Carlo campaign of `symdock montecarlo`: its summary dict, with ['runs'] the runs.csv columns; "
        "`plan` (with problem None) flies a saved plan directory instead of planning the problem; "
        "`out` writes its files (journaling the runs meanwhile), `resume` continues the campaign journaled there, "
        "`progress` is called with a dict (done, total, elapsed, rate, eta, finished, interrupted, resumed).");
  m.def("bench", &benchPy, py::arg("suites"), py::arg("seeds") = 1, py::arg("jobs") = 1, py::arg("out") = py::none(),
        py::arg("resume") = py::none(), py::arg("progress") = py::none(),
        "The benchmark campaign of `symdock bench`: its summary dict, with ['results'] the results.csv columns; "
        "`out` writes its files (journaling the runs meanwhile), `resume` continues the campaign journaled there, "
        "`progress` is called with a dict (done, total, elapsed, rate, eta, finished, interrupted, resumed).");
}

}  // namespace symdock::python
