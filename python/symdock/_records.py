"""The records the extension returns (docs/python.md): dicts whose items are the documented columns or JSON
fields, with the arrays a program wants as attributes. Being dicts, they compare equal to the CLI's JSON
and keep every key of the flat form."""

from typing import Any

import numpy as np
from numpy.typing import NDArray


class Trace(dict):
    """A flight's trace, one entry per trace point (samples and substeps): a dict of numpy columns (1-D, the
    documented names) with the flight as arrays: `t` (K,) [s], `end_a` (K, 2) and `target` (K, 2) [m],
    `theta` (K, J) [rad], `rates` (K, J) [rad/s], `mode` (K,) str and `base_attitude` (K,) [rad]
    (docs/python.md "Traces")."""

    t: NDArray[np.float64]
    end_a: NDArray[np.float64]
    target: NDArray[np.float64]
    theta: NDArray[np.float64]
    rates: NDArray[np.float64]
    mode: NDArray[np.str_]
    base_attitude: NDArray[np.float64]

    def __init__(self, columns: dict[str, Any], *, t, end_a, target, theta, rates, mode, base_attitude):
        super().__init__(columns)
        self.t, self.end_a, self.target, self.theta, self.rates, self.mode, self.base_attitude = \
            t, end_a, target, theta, rates, mode, base_attitude

    def __reduce__(self):
        return (_trace, (dict(self), dict(vars(self))))

    def __repr__(self):
        return f"<symdock.Trace: {len(self.t)} points, {self.theta.shape[1] if self.theta.ndim == 2 else 0} joints>"


class Workspace(dict):
    """The dict of `symdock workspace --json`, with the curves of the reference frame as (K, 2) arrays [m]:
    `boundary` (the workspace boundary of Eqs. 24-25, counter-clockwise) and `inner_ellipse` (docs/physics.md
    §5), the curves the --svg plot draws."""

    boundary: NDArray[np.float64]
    inner_ellipse: NDArray[np.float64]

    def __init__(self, fields: dict[str, Any], *, boundary, inner_ellipse):
        super().__init__(fields)
        self.boundary, self.inner_ellipse = boundary, inner_ellipse

    def __reduce__(self):
        return (_workspace, (dict(self), dict(vars(self))))


def _trace(columns, fields):
    return Trace(columns, **fields)


def _workspace(fields, curves):
    return Workspace(fields, **curves)
