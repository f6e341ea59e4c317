"""symdock: plans and validates deformation docking of free-floating symmetric adaptive structures.

The names below are a contract (docs/python.md). Every function is a thin front end over the C++
libraries: for the same inputs and seeds it returns exactly what the `symdock` command prints with
--json, and the files it writes are the command's files.
"""

from collections.abc import Mapping

from ._core import (PlanResult, Problem, SimulationResult, __version__, bench, export, load_problem, montecarlo,
                    plan, problem_from_yaml, simulate, verify, workspace)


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


class Error(Exception):
    """A symdock error. `exit_code` is the CLI's exit code for the same cause (docs/exit-codes.md)."""

    exit_code = 1

    def __init__(self, message, exit_code=None):
        super().__init__(message)
        if exit_code is not None:
            self.exit_code = exit_code


class InternalError(Error):
    """An unexpected failure (a bug)."""
    exit_code = 1


class UsageError(Error):
    """A bad argument (an unknown name, a value out of range, a path that is not what it should be)."""
    exit_code = 2


class ProblemError(Error):
    """An invalid or unreadable problem or dispersion file; `file` and `field` name the place."""
    exit_code = 3
    file = None
    field = None


class OutputError(Error):
    """An output file or directory that cannot be written (nothing partial is left behind)."""
    exit_code = 4


class SolverError(Error):
    """A numerical solver (the integrator) failed."""
    exit_code = 11


class CorruptError(Error):
    """A corrupt file: CRC mismatch, wrong schema or version, malformed content."""
    exit_code = 12


class LimitsError(Error):
    """A sample beyond a joint, rate, acceleration or torque limit."""
    exit_code = 13


class ReplayError(Error):
    """A replayed export that misses the capture tolerance or window; `report` is the verify dict."""
    exit_code = 14
    report = None


class InterruptedError(Error):  # noqa: A001 (symdock.InterruptedError, not the OSError subclass)
    """A campaign stopped by Ctrl-C: the running runs finished; `summary` holds the runs done."""
    exit_code = 15
    summary = None


class ResumeError(Error):
    """resume= found the journal of another campaign (its inputs differ): nothing was run or written."""
    exit_code = 16


class BudgetError(Error):
    """The max_seconds budget of simulate or plan ended before its work did (the message names the stage)."""
    exit_code = 17


_ERRORS = {cls.exit_code: cls for cls in
           (InternalError, UsageError, ProblemError, OutputError, SolverError, CorruptError, LimitsError, ReplayError,
            InterruptedError, ResumeError, BudgetError)}


def _error_class(code):
    """The Error subclass of an exit code (Error itself for a code without one of its own)."""
    return _ERRORS.get(code, Error)


__all__ = [
    "__version__", "Problem", "Fields", "load_problem", "problem_from_yaml",
    "Error", "InternalError", "UsageError", "ProblemError", "OutputError", "SolverError", "CorruptError",
    "LimitsError", "ReplayError", "InterruptedError", "ResumeError", "BudgetError", "workspace", "simulate",
    "SimulationResult", "plan", "PlanResult", "export", "verify", "montecarlo", "bench",
]
