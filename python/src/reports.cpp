#include "bindings.hpp"

#include "convert.hpp"
#include "traces.hpp"
#include "dynamics/problem_setup.hpp"
#include "handoff/export.hpp"
#include "handoff/export_format_flight.hpp"
#include "handoff/limits.hpp"
#include "handoff/plan_directory.hpp"
#include "campaign/robust.hpp"
#include "handoff/sample_table.hpp"
#include "handoff/simulate_report.hpp"
#include "handoff/verify.hpp"
#include "handoff/workspace_report.hpp"
#include "planner/plan.hpp"
#include "problems/deadline.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace symdock::python {

namespace {

/// How often plan() and simulate() look for Ctrl-C while they run (runInterruptible); the stages see
/// the stop flag within a few tens of milliseconds more (docs/python.md "Ctrl-C and budgets").
constexpr std::chrono::milliseconds kSignalPoll{10};

/// A flight of symdock.simulate: its report and its trace.
struct Simulation {
  std::string status;
  py::object json;
  py::object trace;
};

/// A result of symdock.plan: what plan() returned and what `plan --out` needs to write it.
struct Plan {
  DockingProblem problem;  ///< with the target override applied
  std::string yaml;        ///< the problem file's text
  PlanResult result;
  PlanRunInfo info;
  Drive drive = Drive::Kinematic;
};

Drive driveOf(const std::string& name) {
  if (const auto d = parseDrive(name)) return *d;
  throw UsageError("drive: must be kinematic or torque, got '" + name + "'");
}

Vec2 pointOf(const py::object& target, const Vec2& otherwise) {
  if (target.is_none()) return otherwise;
  const auto xy = target.cast<std::vector<double>>();
  if (xy.size() != 2 || !std::isfinite(xy[0]) || !std::isfinite(xy[1])) {
    throw UsageError("target: expected two finite numbers (X, Y) [m]");
  }
  return {xy[0], xy[1]};
}

/// symdock.Workspace: the dict of `workspace --json` with the boundary and the inner ellipse as
/// (K, 2) arrays.
py::object workspacePy(const Problem& p, const py::object& target) {
  const WorkspaceReport w = workspaceReport(p.problem, pointOf(target, p.problem.target.position));
  py::dict f;
  f["boundary"] = pointsArray(w.boundary);
  f["inner_ellipse"] = pointsArray(w.ellipse_polygon);
  return record("Workspace", toPython(workspaceJson(p.problem, w)).cast<py::dict>(), f);
}

/// The Deadline of max_seconds= (None: no budget; a value must be a finite number > 0), watching
/// the stop flag that Ctrl-C sets.
Deadline deadlineOf(std::optional<double> max_seconds, const std::atomic<bool>* stop = nullptr) {
  if (!max_seconds) return Deadline(stop);
  if (!std::isfinite(*max_seconds) || *max_seconds <= 0.0) {
    throw UsageError("max_seconds: must be a finite number > 0, got " + std::to_string(*max_seconds));
  }
  return Deadline(*max_seconds, stop);
}

/// Runs `work` (plan or simulate, without the GIL) so that Ctrl-C stops it: the signal sets `stop`,
/// the running stage ends with InterruptedError (symdock.InterruptedError). A signal that arrives
/// as the work ends is an InterruptedError too: the result is not returned.
void runStoppable(const char* what, std::atomic<bool>& stop, const std::function<void()>& work) {
  if (runInterruptible(work, [&stop] { stop.store(true); }, {}, kSignalPoll)) {
    throw InterruptedError(std::string("interrupted as ") + what + " ended (its result is not returned)");
  }
}

/// A BudgetError with the Python option's name in front (the CLI says --max-seconds).
[[noreturn]] void rethrowBudget(const BudgetError& e) { throw BudgetError(std::string("max_seconds: ") + e.what()); }

Simulation simulatePy(const Problem& p, const std::string& controller, const std::string& drive,
                      std::optional<double> duration, std::optional<double> max_seconds, const py::object& target) {
  std::atomic<bool> stop{false};
  const Deadline deadline = deadlineOf(max_seconds, &stop);
  const std::optional<ControllerKind> kind = parseControllerKind(controller);
  if (!kind) throw UsageError("controller: must be symmetric, semisymmetric or conventional, got '" + controller + "'");
  const Drive d = driveOf(drive);
  DockingProblem problem = p.problem;
  problem.target.position = pointOf(target, p.problem.target.position);
  DockingResult r;
  try {
    runStoppable("the flight", stop, [&] { r = simulateProblem(problem, *kind, d, duration, {}, deadline); });
  } catch (const BudgetError& e) {
    rethrowBudget(e);
  }
  Simulation s;
  s.status = toString(r.status);
  s.json = toPython(simulateJson(problem, controller, r));
  s.trace = simulationTrace(r);
  return s;
}

Plan planPy(const Problem& p, const std::string& objective, const std::string& planner, std::uint64_t seed,
            std::optional<int> nodes, const std::string& drive, const py::object& target,
            std::optional<double> max_seconds, std::optional<double> robust, std::optional<double> confidence,
            const py::object& dispersions, std::optional<std::uint64_t> robust_seed, int jobs, bool straight_first) {
  if (max_seconds) deadlineOf(max_seconds);  // checks the value
  std::atomic<bool> stop{false};
  const std::optional<PlanningSpec::Objective> obj = parseObjective(objective);
  if (!obj) throw UsageError("objective: must be time or impact, got '" + objective + "'");
  Plan out;
  out.problem = p.problem;
  out.yaml = p.yaml;
  out.problem.target.position = pointOf(target, p.problem.target.position);
  out.drive = driveOf(drive);
  PlanOptions options = planOptions(out.problem, PlanRequest{*obj, planner, seed, nodes.value_or(31), out.drive, straight_first});
  if (max_seconds) options.max_seconds = *max_seconds;
  options.stop = &stop;
  options.validation.record_joints = true;  // PlanResult.validation_trace
  out.info = planRunInfo(options, !target.is_none());
  RobustRequest request;
  request.docked = robust;
  request.confidence = confidence;
  if (!dispersions.is_none()) request.dispersions = dispersionsOf(dispersions);
  request.seed = robust_seed;
  request.jobs = jobs;
  const std::optional<RobustOptions> ro = robustOptionsOf(out.problem, request);
  try {
    runStoppable("the plan", stop, [&] { out.result = ro ? planRobust(out.problem, options, *ro) : plan(out.problem, options); });
  } catch (const BudgetError& e) {
    rethrowBudget(e);
  }
  return out;
}

void requirePlanned(const Plan& p, const char* what) {
  if (p.result.status != PlanStatus::Planned) {
    throw UsageError(std::string(what) + ": the plan's status is " + toString(p.result.status) + ", not planned");
  }
}

py::dict tablePy(const Plan& p, double rate, const std::string& joints) {
  requirePlanned(p, "table");
  if (joints != "columns" && joints != "matrix") {
    throw UsageError("table: joints must be 'columns' or 'matrix', got '" + joints + "'");
  }
  if (!std::isfinite(rate) || rate < kMinExportRate || rate > kMaxExportRate) {
    throw UsageError("rate: must be in [" + std::to_string(kMinExportRate) + ", " + std::to_string(kMaxExportRate) +
                     "] Hz");
  }
  const SampleTable t = sampleTable(p.problem, planDataOf(p.problem, p.yaml, p.result, p.info), rate);
  if (const auto violation = checkLimits(t, limitsOf(p.problem))) throw LimitsError(*violation);
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  const auto column = [&t](int c) {
    std::vector<double> v(static_cast<std::size_t>(t.rows()));
    for (int r = 0; r < t.rows(); ++r) v[static_cast<std::size_t>(r)] = t.at(r, c);
    return v;
  };
  if (joints == "columns") {
    for (int c = 0; c < t.cols(); ++c) columns.emplace_back(t.columns[static_cast<std::size_t>(c)].name, column(c));
    return columnsToDict(columns);
  }
  // joints="matrix": each per-joint block (theta, thetadot, thetaddot, tau: its columns' names
  // without the _j suffix) as one (K, J) array, the other columns as they are, in the table's order.
  py::dict d;
  const int J = t.joints;
  for (int c = 0; c < t.cols();) {
    const std::string& name = t.columns[static_cast<std::size_t>(c)].name;
    const bool block = J > 0 && (c == t.colTheta(0) || c == t.colRate(0) || c == t.colAccel(0) || c == t.colTorque(0));
    if (!block) {
      d[py::str(name)] = toArray(column(c));
      ++c;
      continue;
    }
    py::array_t<double> m({static_cast<py::ssize_t>(t.rows()), static_cast<py::ssize_t>(J)});
    auto a = m.mutable_unchecked<2>();
    for (int r = 0; r < t.rows(); ++r) {
      for (int j = 0; j < J; ++j) a(r, j) = t.at(r, c + j);
    }
    d[py::str(name.substr(0, name.rfind('_')))] = m;
    c += J;
  }
  return d;
}

py::object verifyPy(const std::filesystem::path& file, const std::optional<std::filesystem::path>& problem) {
  VerifyReport r;
  {
    py::gil_scoped_release release;
    r = verifyExport(file, problem);
  }
  py::object report = toPython(verifyReportJson(r));
  if (r.exitCode() == kExitReplay) {
    py::object cls = py::module_::import("symdock").attr("ReplayError");
    py::object exc = cls(py::str(printable(r.replay_message)), static_cast<int>(kExitReplay));
    exc.attr("report") = report;
    PyErr_SetObject(cls.ptr(), exc.ptr());
    throw py::error_already_set();
  }
  return report;
}

}  // namespace

void bindReports(py::module_& m) {
  m.def("workspace", &workspacePy, py::arg("problem"), py::arg("target") = py::none(),
        "The symmetric model, workspace, ellipse and docking measure: the dict of `symdock workspace --json` "
        "(a symdock.Workspace, with .boundary and .inner_ellipse as (K, 2) arrays).");

  py::class_<Simulation>(m, "SimulationResult", "A flight of symdock.simulate.")
      .def_readonly("status", &Simulation::status)
      .def_readonly("json", &Simulation::json, "The dict of `symdock simulate --json`.")
      .def_readonly("trace", &Simulation::trace,
                    "The flight's trace (symdock.Trace): the trace.csv columns as numpy arrays, with t, end_a, target, "
                    "theta, rates, mode, base_attitude as attributes.")
      .def("__repr__", [](const Simulation& s) { return "<symdock.SimulationResult " + s.status + ">"; });
  m.def("simulate", &simulatePy, py::arg("problem"), py::arg("controller") = "symmetric", py::arg("drive") = "kinematic",
        py::arg("duration") = py::none(), py::arg("max_seconds") = py::none(), py::arg("target") = py::none(),
        "Flies a resolved-rate controller on the true chain (`symdock simulate`); `max_seconds` is its wall-clock "
        "budget (symdock.BudgetError when it ends first); `target` (X, Y) overrides the problem's target.");

  py::class_<Plan>(m, "PlanResult", "A result of symdock.plan.")
      .def_property_readonly("status", [](const Plan& p) { return std::string(toString(p.result.status)); })
      .def_property_readonly("message", [](const Plan& p) { return printable(p.result.message); })
      .def_property_readonly("duration", [](const Plan& p) -> py::object {
        const auto& o = p.result.optimization;
        return o && o->status == OptimizationStatus::Converged ? py::object(py::float_(o->duration)) : py::object(py::none());
      }, "T of the plan [s], or None.")
      .def_property_readonly("lower_bound", [](const Plan& p) -> py::object {
        const auto b = p.result.lowerBound();
        return b ? py::object(py::float_(*b)) : py::object(py::none());
      }, "The certified lower bound on T [s], or None.")
      .def_property_readonly("json", [](const Plan& p) { return toPython(planJson(p.problem, p.result, p.drive)); },
                             "The dict of `symdock plan --json`.")
      .def_property_readonly("validation_trace", [](const Plan& p) -> py::object {
        return p.result.validation ? validationTrace(p.problem, *p.result.validation) : py::object(py::none());
      }, "The validation flight's trace (symdock.Trace), or None when it was not flown.")
      .def("table", &tablePy, py::arg("rate") = kDefaultExportRate, py::arg("joints") = "columns",
           "The export's sample table at `rate` Hz, as numpy columns named as in the csv export; joints=\"matrix\": "
           "theta, thetadot, thetaddot and tau as (K, J) arrays.")
      .def("save", [](const Plan& p, const std::filesystem::path& dir) {
        requirePlanned(p, "save");
        savePlanDirectory(dir, p.problem, p.yaml, p.result, p.info);
      }, py::arg("directory"), "Writes the plan directory that `symdock plan --out` writes.")
      .def("__repr__", [](const Plan& p) { return std::string("<symdock.PlanResult ") + toString(p.result.status) + ">"; });
  m.def("plan", &planPy, py::arg("problem"), py::arg("objective") = "time", py::arg("planner") = "RRTConnect",
        py::arg("seed") = 1, py::arg("nodes") = py::none(), py::arg("drive") = "kinematic", py::arg("target") = py::none(),
        py::arg("max_seconds") = py::none(), py::arg("robust") = py::none(), py::arg("confidence") = py::none(),
        py::arg("dispersions") = py::none(), py::arg("robust_seed") = py::none(), py::arg("jobs") = 1,
        py::arg("straight_first") = true,
        "Plans and validates a docking (`symdock plan`); `target` (X, Y) overrides the problem's target; "
        "`max_seconds` is the pipeline's wall-clock budget (symdock.BudgetError when it ends first); `robust` P "
        "(with `confidence`, `dispersions` a file path or dict, `robust_seed`, `jobs`) plans the robust docking "
        "certified to dock with probability >= P (`plan --robust`; status not_certified when it cannot); "
        "`straight_first=False` runs the sampling planner even where the straight joint motion is certified "
        "(`plan --no-straight-first`).");

  m.def("export", [](const std::filesystem::path& plan_dir, const std::string& format, double rate,
                     const std::optional<std::filesystem::path>& out, const std::optional<std::string>& real) {
    return toPython(exportReportJson(exportPlan(plan_dir, format, rate, out, "", {},
                                                real ? std::optional<FlightReal>(flightRealOf(*real)) : std::nullopt)));
  }, py::arg("plan_dir"), py::arg("format"), py::arg("rate") = kDefaultExportRate, py::arg("out") = py::none(),
        py::arg("real") = py::none(),
        "Exports a plan directory (`symdock export`; format flight-c writes a folder, `real` its default build "
        "\"double\" or \"float\"): the dict of `export --json`.");
  m.def("verify", &verifyPy, py::arg("path"), py::arg("problem") = py::none(),
        "Reads an export back and, with `problem`, replays it (`symdock verify`): the dict of `verify --json`.");
}

}  // namespace symdock::python
