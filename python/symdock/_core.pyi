"""Type stubs of symdock._core, the pybind11 extension (python/src). The public names are re-exported by
symdock/__init__.py, whose functions have these signatures; python/tests/test_package.py checks that this
file names every public function, class and attribute with the extension's parameters and defaults."""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from symdock import Fields
from symdock._records import Trace, Workspace

_Path = str | os.PathLike[str]
_Dispersions = str | os.PathLike[str] | Mapping[str, Any] | None
_Progress = Callable[[dict[str, Any]], object] | None

__version__: str

class Problem:
    """A validated docking problem (docs/file-formats.md, problem files); made by load_problem or
    problem_from_yaml."""

    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """Where it was read from."""
    @property
    def n_links(self) -> int: ...
    def to_yaml(self) -> str:
        """The YAML text the problem was read from."""
    def _fields(self) -> dict[str, Any]: ...
    # The read-only sections, added by symdock/__init__.py, named and in units as in the YAML file.
    @property
    def structure(self) -> Fields: ...
    @property
    def initial(self) -> Fields: ...
    @property
    def target(self) -> Fields: ...
    @property
    def control(self) -> Fields: ...
    @property
    def obstacles(self) -> list[Fields]: ...
    @property
    def planning(self) -> Fields: ...

class SimulationResult:
    """A flight of symdock.simulate."""

    @property
    def status(self) -> str:
        """"captured", "singular" or "timeout"."""
    @property
    def json(self) -> dict[str, Any]:
        """The dict of `symdock simulate --json`."""
    @property
    def trace(self) -> Trace:
        """The flight's trace (symdock.Trace): the trace.csv columns as numpy arrays, with t, end_a, target,
        theta, rates, mode, base_attitude as attributes."""

class PlanResult:
    """A result of symdock.plan."""

    @property
    def status(self) -> str:
        """"planned", "no_path", "nlp_failed", "validation_failed", "infeasible_target" or "not_certified"."""
    @property
    def message(self) -> str: ...
    @property
    def duration(self) -> float | None:
        """T of the plan [s], or None."""
    @property
    def lower_bound(self) -> float | None:
        """The certified lower bound on T [s], or None."""
    @property
    def json(self) -> dict[str, Any]:
        """The dict of `symdock plan --json`."""
    @property
    def validation_trace(self) -> Trace | None:
        """The validation flight's trace (symdock.Trace), or None when it was not flown."""
    def table(self, rate: float = 50.0, joints: str = "columns") -> dict[str, NDArray[np.float64]]:
        """The export's sample table at `rate` Hz, as numpy columns named as in the csv export; joints="matrix":
        theta, thetadot, thetaddot and tau as (K, J) arrays."""
    def save(self, directory: _Path) -> None:
        """Writes the plan directory that `symdock plan --out` writes."""

def _exit_codes() -> list[tuple[int, str, str, str]]:
    """The exit codes (problems/errors.hpp SYMDOCK_EXIT_CODES): (code, name, Python class or "", description)."""
def load_problem(path: str) -> Problem: ...
def problem_from_yaml(text: str, source: str = "<string>") -> Problem: ...
def workspace(problem: Problem, target: Sequence[float] | None = None) -> Workspace: ...
def simulate(problem: Problem, controller: str = "symmetric", drive: str = "kinematic",
             duration: float | None = None, max_seconds: float | None = None,
             target: Sequence[float] | None = None) -> SimulationResult: ...
def plan(problem: Problem, objective: str = "time", planner: str = "RRTConnect", seed: int = 1,
         nodes: int | None = None, drive: str = "kinematic", target: Sequence[float] | None = None,
         max_seconds: float | None = None, robust: float | None = None, confidence: float | None = None,
         dispersions: _Dispersions = None, robust_seed: int | None = None, jobs: int = 1,
         straight_first: bool = True) -> PlanResult: ...
def export(plan_dir: _Path, format: str, rate: float = 50.0, out: _Path | None = None,
           real: str | None = None) -> dict[str, Any]: ...
def verify(path: _Path, problem: _Path | None = None) -> dict[str, Any]: ...
def view(directory: _Path, out: _Path | None = None) -> dict[str, Any]: ...
def montecarlo(problem: Problem | None, runs: int, seed: int = 1, dispersions: _Dispersions = None, jobs: int = 1,
               out: _Path | None = None, resume: _Path | None = None, progress: _Progress = None,
               plan: _Path | None = None) -> dict[str, Any]: ...
def bench(suites: Sequence[str], seeds: int = 1, jobs: int = 1, out: _Path | None = None,
          resume: _Path | None = None, progress: _Progress = None) -> dict[str, Any]: ...
