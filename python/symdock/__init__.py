"""symdock: plans and validates deformation docking of free-floating symmetric adaptive structures.

The names below are a contract (docs/python.md). Every function is a thin front end over the C++
libraries: for the same inputs and seeds it returns exactly what the `symdock` command prints with
--json, and the files it writes are the command's files.
"""

import os
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

try:
    from . import _core
except ImportError as _e:  # e.g. the source folder python/symdock (no extension) first on sys.path
    raise ImportError(
        f"symdock: the compiled extension symdock._core cannot be imported from {os.path.dirname(__file__)} "
        f"({_e}). The CMake build (scripts/build, target symdock_python) puts the package with its extension in "
        f"build/python, for /usr/bin/python3 (this is {sys.executable}, Python {sys.version.split()[0]}): run "
        "with PYTHONPATH=build/python from a directory other than python/, or install the package "
        "(docs/python.md, Install)"
    ) from _e
from ._core import PlanResult, Problem, SimulationResult, __version__
from ._records import Trace, Workspace
from . import _args

# The functions below are the extension's, with the same names, parameters and defaults (the C++ bindings in
# python/src; python/tests/test_package.py checks that they agree): Python functions so that
# inspect.signature, help() and the IDEs see their signatures. The types are those of symdock/_core.pyi.
_Path = str | os.PathLike[str]
_Dispersions = str | os.PathLike[str] | Mapping[str, Any] | None
_Progress = Callable[[dict[str, Any]], object] | None


def load_problem(path: _Path) -> Problem:
    """Reads and validates a problem file (a str or os.PathLike); raises symdock.ProblemError with the CLI's
    message (`<file>: <field.path>: <reason>`)."""
    return _core.load_problem(_args.path("load_problem", "path", path))


def problem_from_yaml(text: str, source: str = "<string>") -> Problem:
    """Parses and validates problem YAML text; error messages name the file `source`."""
    return _core.problem_from_yaml(_args.text("problem_from_yaml", "text", text),
                                   source=_args.text("problem_from_yaml", "source", source))


def workspace(problem: Problem, target: Sequence[float] | None = None) -> Workspace:
    """The symmetric model, workspace, inner ellipse and docking measure: the dict of `symdock workspace --json`,
    with `.boundary` and `.inner_ellipse` as (K, 2) arrays [m]. `target`: an (X, Y) pair [m] overriding the
    problem's target."""
    return _core.workspace(problem, target=_args.pair("workspace", "target", target))


def simulate(problem: Problem, controller: str = "symmetric", drive: str = "kinematic",
             duration: float | None = None, max_seconds: float | None = None,
             target: Sequence[float] | None = None) -> SimulationResult:
    """Flies a resolved-rate controller on the true chain, as `symdock simulate`.

    `controller`: "symmetric", "semisymmetric" or "conventional"; `drive`: "kinematic" or "torque";
    `duration`: seconds, overriding control.time_limit; `max_seconds`: the wall-clock budget
    (symdock.BudgetError when it ends first); `target`: an (X, Y) pair [m] overriding the problem's target.
    Ctrl-C stops the flight: symdock.InterruptedError."""
    f = "simulate"
    return _core.simulate(problem, controller=_args.text(f, "controller", controller), drive=_args.text(f, "drive", drive),
                          duration=_args.number(f, "duration", duration, optional=True),
                          max_seconds=_args.number(f, "max_seconds", max_seconds, optional=True),
                          target=_args.pair(f, "target", target))


def plan(problem: Problem, objective: str = "time", planner: str = "RRTConnect", seed: int = 1,
         nodes: int | None = None, drive: str = "kinematic", target: Sequence[float] | None = None,
         max_seconds: float | None = None, robust: float | None = None, confidence: float | None = None,
         dispersions: _Dispersions = None, robust_seed: int | None = None, jobs: int = 1,
         straight_first: bool = True) -> PlanResult:
    """Plans and validates a docking, as `symdock plan`.

    `objective`: "time" or "impact"; `planner`: "RRTConnect", "RRT", "RRTstar", "BITstar", "PRM" or
    "PRMstar"; `seed`: the sampling seed; `nodes`: collocation nodes (None: 31); `drive`: the validation
    flight's drive; `target`: an (X, Y) pair [m] overriding the problem's target; `max_seconds`: the
    pipeline's wall-clock budget (symdock.BudgetError when it ends first). `robust` P, with `confidence`,
    `dispersions` (a dispersion file's path or a dict of its fields), `robust_seed` and `jobs`: the plan
    certified to dock with probability >= P (`plan --robust`; status not_certified when it cannot).
    `straight_first=False`: run the sampling planner even where the straight joint motion to a goal configuration is
    certified (`plan --no-straight-first`). Ctrl-C stops the running stage: symdock.InterruptedError."""
    f = "plan"
    return _core.plan(problem, objective=_args.text(f, "objective", objective), planner=_args.text(f, "planner", planner),
                      seed=_args.integer(f, "seed", seed, minimum=0), nodes=_args.integer(f, "nodes", nodes, optional=True),
                      drive=_args.text(f, "drive", drive), target=_args.pair(f, "target", target),
                      max_seconds=_args.number(f, "max_seconds", max_seconds, optional=True),
                      robust=_args.number(f, "robust", robust, optional=True),
                      confidence=_args.number(f, "confidence", confidence, optional=True), dispersions=dispersions,
                      robust_seed=_args.integer(f, "robust_seed", robust_seed, minimum=0, optional=True),
                      jobs=_args.integer(f, "jobs", jobs),
                      straight_first=_args.boolean(f, "straight_first", straight_first))


def export(plan_dir: _Path, format: str, rate: float = 50.0, out: _Path | None = None,  # noqa: A002
           real: str | None = None) -> dict[str, Any]:
    """Exports a plan directory, as `symdock export`: the dict of `export --json`.

    `format`: "csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem" or "flight-c" (a folder, `real` its
    default build, "double" or "float"); `rate`: the sample rate [Hz]; `out`: the file (None:
    plan_dir/export.<ext>)."""
    f = "export"
    return _core.export(_args.path(f, "plan_dir", plan_dir), _args.text(f, "format", format),
                        rate=_args.number(f, "rate", rate), out=_args.path(f, "out", out, optional=True),
                        real=_args.text(f, "real", real, optional=True))


def verify(path: _Path, problem: _Path | None = None) -> dict[str, Any]:
    """Reads an export back, as `symdock verify`: the dict of `verify --json`. `problem`: the plan's problem
    file, to replay the table on the true dynamics (symdock.ReplayError when it misses)."""
    return _core.verify(_args.path("verify", "path", path), problem=_args.path("verify", "problem", problem, optional=True))


def view(directory: _Path, out: _Path | None = None) -> dict[str, Any]:
    """Writes the HTML page of a plan or campaign directory, as `symdock view` (the same bytes for the same
    directory): the dict of `view --json`. `out`: the file (None: directory/view.html)."""
    return _core.view(_args.path("view", "directory", directory), out=_args.path("view", "out", out, optional=True))


def montecarlo(problem: Problem | None, runs: int, seed: int = 1, dispersions: _Dispersions = None, jobs: int = 1,
               out: _Path | None = None, resume: _Path | None = None, progress: _Progress = None,
               plan: _Path | None = None) -> dict[str, Any]:
    """The Monte Carlo campaign, as `symdock montecarlo`: the summary dict, with ["runs"] the runs.csv columns.

    `dispersions`: a dispersion file's path or a dict of its fields (None: the defaults); `jobs`: threads;
    `out`, `resume`: as --out DIR and --resume DIR; `progress`: called with a progress dict; `plan`: a plan
    directory to fly instead of planning (then `problem` is None)."""
    f = "montecarlo"
    return _core.montecarlo(problem, _args.integer(f, "runs", runs, minimum=1), seed=_args.integer(f, "seed", seed, minimum=0),
                            dispersions=dispersions, jobs=_args.integer(f, "jobs", jobs),
                            out=_args.path(f, "out", out, optional=True), resume=_args.path(f, "resume", resume, optional=True),
                            progress=progress, plan=_args.path(f, "plan", plan, optional=True))


def bench(suites: Sequence[str], seeds: int = 1, jobs: int = 1, out: _Path | None = None,
          resume: _Path | None = None, progress: _Progress = None) -> dict[str, Any]:
    """The benchmark campaign, as `symdock bench`: the dict of `bench --json`, with ["results"] the results.csv
    columns. `suites`: problem files or folders; `out`, `resume`, `progress`: as for montecarlo."""
    f = "bench"
    return _core.bench(suites, seeds=_args.integer(f, "seeds", seeds), jobs=_args.integer(f, "jobs", jobs),
                       out=_args.path(f, "out", out, optional=True), resume=_args.path(f, "resume", resume, optional=True),
                       progress=progress)


class Fields(Mapping):
    """Read-only fields of a problem section: `f.mass` and `f["mass"]` alike."""

    __slots__ = ("_d",)

    def __init__(self, d):
        object.__setattr__(self, "_d", d)

    def __getitem__(self, key):
        return _wrap(self._d[key])

    def __iter__(self):
        return iter(self._d)

    def __len__(self):
        return len(self._d)

    def __getattr__(self, name):
        try:
            return _wrap(self._d[name])
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError("problem fields are read-only: change the YAML and parse it again")

    def __repr__(self):
        return f"Fields({self._d!r})"


def _wrap(v):
    if isinstance(v, dict):
        return Fields(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


def _section(name):
    return property(lambda self: _wrap(self._fields()[name]), doc=f"The problem's `{name}` fields (read-only).")


for _name in ("structure", "initial", "target", "control", "obstacles", "planning"):
    setattr(Problem, _name, _section(_name))


# The extension's public methods, likewise as Python functions with their signatures.
_core_to_yaml, _core_table, _core_save = Problem.to_yaml, PlanResult.table, PlanResult.save


def _to_yaml(self) -> str:
    """The YAML text the problem was read from (problem_from_yaml reads it back to an equal problem)."""
    return _core_to_yaml(self)


def _table(self, rate: float = 50.0, joints: str = "columns") -> dict[str, Any]:
    """The export's sample table at `rate` Hz, as numpy columns named as in the csv export (status planned
    only; symdock.LimitsError for a sample beyond a limit). `joints="matrix"`: theta, thetadot, thetaddot and
    tau as (K, J) arrays instead of their columns theta_1..theta_J, ..."""
    return _core_table(self, rate=_args.number("table", "rate", rate), joints=_args.text("table", "joints", joints))


def _save(self, directory: _Path) -> None:
    """Writes the plan directory that `symdock plan --out` writes, atomically (status planned only)."""
    _core_save(self, directory=directory)


def _problem_from_pickle(text: str, source: str) -> Problem:
    """Problem's unpickler: the problem read again from its YAML text, with its source."""
    return _core.problem_from_yaml(text, source=source)


def _reduce(self):
    """Pickling (ProcessPoolExecutor, multiprocessing): the problem's YAML text and source."""
    return (_problem_from_pickle, (_core_to_yaml(self), self.source))


Problem.__reduce__ = _reduce

for _cls, _name, _f in ((Problem, "to_yaml", _to_yaml), (PlanResult, "table", _table), (PlanResult, "save", _save)):
    _f.__name__, _f.__qualname__, _f.__module__ = _name, f"{_cls.__name__}.{_name}", _cls.__module__
    setattr(_cls, _name, _f)


class Error(Exception):
    """A symdock error. `exit_code` is the CLI's exit code for the same cause (docs/exit-codes.md)."""

    exit_code = 1

    def __init__(self, message, exit_code=None):
        super().__init__(message)
        if exit_code is not None:
            self.exit_code = exit_code


# The Error subclasses, one per exit code that has one, are built from the core's table of exit codes
# (problems/errors.hpp SYMDOCK_EXIT_CODES, _core._exit_codes(): code, name, class name, description), so the
# codes, the names and the CLI's table cannot drift apart; the attributes below are what some of them carry.
# Their names and their hierarchy (every one a direct subclass of Error) are a contract (docs/python.md).
_ATTRIBUTES = {
    "ProblemError": {"file": None, "field": None},  # the file and field.path it names
    "ReplayError": {"report": None},  # the verify dict
    "InterruptedError": {"summary": None},  # a campaign's summary of the runs done (None for plan, simulate)
}


def _build_errors():
    classes = {}
    for code, _name, class_name, description in _core._exit_codes():
        if class_name:
            doc = f"{description[0].upper()}{description[1:]} (exit code {code}, docs/exit-codes.md)."
            attributes = {"exit_code": code, "__doc__": doc, "__module__": __name__, "__qualname__": class_name,
                          **_ATTRIBUTES.get(class_name, {})}
            classes[code] = type(class_name, (Error,), attributes)
    return classes


_ERRORS = _build_errors()
globals().update({cls.__name__: cls for cls in _ERRORS.values()})

if TYPE_CHECKING:  # the classes _build_errors() makes, for type checkers (test_package.py checks them)
    class InternalError(Error): ...
    class UsageError(Error): ...
    class ProblemError(Error):
        file: str | None
        field: str | None
    class OutputError(Error): ...
    class SolverError(Error): ...
    class CorruptError(Error): ...
    class LimitsError(Error): ...
    class ReplayError(Error):
        report: dict[str, Any] | None
    class InterruptedError(Error):  # noqa: A001 (symdock.InterruptedError, not the OSError subclass)
        summary: dict[str, Any] | None
    class ResumeError(Error): ...
    class BudgetError(Error): ...


def _error_class(code):
    """The Error subclass of an exit code (Error itself for a code without one of its own)."""
    return _ERRORS.get(code, Error)


__all__ = [
    "__version__", "Problem", "Fields", "load_problem", "problem_from_yaml",
    "Error", "InternalError", "UsageError", "ProblemError", "OutputError", "SolverError", "CorruptError",
    "LimitsError", "ReplayError", "InterruptedError", "ResumeError", "BudgetError", "workspace", "simulate",
    "SimulationResult", "Trace", "Workspace", "plan", "PlanResult", "export", "verify", "view", "montecarlo", "bench",
]
