"""Ctrl-C in plan and simulate, the flights' traces as arrays, the workspace curves, the table's joint matrix and
simulate's target (docs/python.md)."""
import os
import re
import signal
import threading

import numpy as np
import pytest

import symdock
from conftest import problem_path, run_cli


def _interrupt_after(seconds):
    """SIGINT to this process after `seconds`, from a timer thread (Python runs its handler on the main thread,
    which is waiting in the extension)."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_a_long_plan_in_an_early_stage():
    """chain_101_link plans for ~13 s; Ctrl-C 0.5 s in ends the running stage with symdock.InterruptedError (the
    CLI's exit code 15), returning no plan: the stage named is one before the validation flight."""
    p = symdock.load_problem(problem_path("chain_101_link"))
    timer = _interrupt_after(0.5)
    try:
        with pytest.raises(symdock.InterruptedError) as e:
            symdock.plan(p)
    finally:
        timer.cancel()
    assert e.value.exit_code == 15
    assert e.value.summary is None
    assert re.match(r"interrupted during (sampling|the bound|optimization|the witness start), after [0-9.]+ s$",
                    str(e.value)), str(e.value)


def test_ctrl_c_stops_a_long_flight_before_its_end():
    """The torque-driven flight of chain_101_link takes ~20 s of wall clock to fly its 23.2 s: Ctrl-C 0.5 s in ends
    it at a sample well before capture."""
    p = symdock.load_problem(problem_path("chain_101_link"))
    timer = _interrupt_after(0.5)
    try:
        with pytest.raises(symdock.InterruptedError) as e:
            symdock.simulate(p, drive="torque")
    finally:
        timer.cancel()
    m = re.match(r"interrupted during the flight at t = ([0-9.]+) s, after [0-9.]+ s$", str(e.value))
    assert m, str(e.value)
    assert float(m.group(1)) < 20.0
    assert e.value.exit_code == 15


def test_the_cli_plan_exits_15_on_sigint(tmp_path):
    import subprocess
    import time
    from conftest import BINARY
    out = tmp_path / "plan"
    proc = subprocess.Popen([BINARY, "plan", problem_path("chain_101_link"), "--out", str(out), "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 15, stderr
    import json
    j = json.loads(stdout)
    assert j["status"] == "error" and j["exit_code"] == 15
    assert j["error"].startswith("interrupted during ")
    assert not out.exists()


def test_the_validation_trace_is_the_flight_as_arrays():
    r = symdock.plan(symdock.load_problem(problem_path("matunaga_four_link")))
    tr = r.validation_trace
    assert isinstance(tr, symdock.Trace) and isinstance(tr, dict)
    k, j = len(tr.t), 3
    assert tr.end_a.shape == (k, 2) and tr.target.shape == (k, 2)
    assert tr.theta.shape == (k, j) and tr.rates.shape == (k, j)
    assert tr.mode.shape == (k,) and tr.base_attitude.shape == (k,)
    assert tr.mode[0] == "track" and tr.mode[-1] == "captured"
    assert set(tr.mode) <= {"track", "terminal", "feedback", "captured", "safe_hold"}
    # The flat columns are the same numbers.
    np.testing.assert_array_equal(tr["theta_2"], tr.theta[:, 1])
    np.testing.assert_array_equal(tr["thetadot_3"], tr.rates[:, 2])
    np.testing.assert_array_equal(tr["end_a_y"], tr.end_a[:, 1])
    assert list(tr)[:6] == ["t", "end_a_x", "end_a_y", "target_x", "target_y", "base_attitude"]
    # It is the validation flight of plan --json: captured at its time, within the capture tolerance.
    v = r.json["stages"]["validation"]
    assert tr.t[-1] == pytest.approx(v["time"], abs=1e-9)
    assert np.linalg.norm(tr.end_a[-1] - tr.target[-1]) == pytest.approx(v["final_error"], rel=1e-6)
    assert np.linalg.norm(tr.end_a[-1] - tr.target[-1]) < p_tolerance()
    # A plan that was not flown has none.
    far = symdock.plan(symdock.load_problem(problem_path("matunaga_four_link")), target=(5.0, 0.0))
    assert far.status == "infeasible_target" and far.validation_trace is None


def p_tolerance():
    return symdock.load_problem(problem_path("matunaga_four_link")).control.capture_tolerance


def test_the_simulate_trace_keeps_its_columns_and_adds_the_arrays(tmp_path):
    path = problem_path("matunaga_four_link")
    r = symdock.simulate(symdock.load_problem(path), controller="conventional")
    tr = r.trace
    assert isinstance(tr, symdock.Trace)
    k = len(tr["t"])
    np.testing.assert_array_equal(tr.theta, np.column_stack([tr[f"theta_{i}"] for i in (1, 2, 3)]))
    np.testing.assert_array_equal(tr.rates, np.column_stack([tr[f"cmd_{i}"] for i in (1, 2, 3)]))
    np.testing.assert_array_equal(tr.target, np.column_stack([tr["target_x"], tr["target_y"]]))
    np.testing.assert_array_equal(tr.base_attitude, tr["psi_1"])
    assert tr.end_a.shape == (k, 2) and tr.mode.shape == (k,)
    assert tr.mode[0] == "rest" and set(tr.mode[1:]) <= {"full_speed", "shortened", "rate_limited"}
    assert "shortened" in set(tr.mode)  # the last approach, v = |dP| / dT < V_e
    np.testing.assert_array_equal(tr.rates[0], 0.0)  # the structure starts at rest


def test_a_trace_pickles():
    import pickle
    tr = symdock.simulate(symdock.load_problem(problem_path("matunaga_four_link"))).trace
    back = pickle.loads(pickle.dumps(tr))
    assert isinstance(back, symdock.Trace) and list(back) == list(tr)
    np.testing.assert_array_equal(back.theta, tr.theta)
    assert list(back.mode) == list(tr.mode)


@pytest.mark.parametrize("target", [None, (0.5, 0.1)])
def test_simulate_flies_to_the_target_given(tmp_path, target):
    path = problem_path("matunaga_four_link")
    p = symdock.load_problem(path)
    r = symdock.simulate(p, target=target)
    want = p.target.position if target is None else list(target)
    assert r.json["target"]["position"] == pytest.approx(want)
    assert np.linalg.norm(r.trace.end_a[-1] - np.asarray(want)) < p.control.capture_tolerance
    if target is not None:  # the same flight as the CLI's with the problem's target moved there
        text = p.to_yaml().replace("[0.55, 0.0]", f"[{target[0]}, {target[1]}]")
        moved = symdock.problem_from_yaml(text)
        assert moved.target.position == [0.5, 0.1]
        assert symdock.simulate(moved).json == r.json
    with pytest.raises(symdock.UsageError, match="simulate: target must be an"):
        symdock.simulate(p, target="far")


def test_workspace_curves_are_the_closed_forms():
    """The boundary (Eqs. 24-25) encloses the workspace area of the report (Eq. 32), the inner ellipse is
    ((X - l*) / a)^2 + (Y / b)^2 = 1 with the report's a, b, l*; and the dict is still the CLI's JSON."""
    path = problem_path("five_link_odd")
    w = symdock.workspace(symdock.load_problem(path))
    code, cli, _ = run_cli("workspace", path, "--json")
    assert code == 0 and w == cli
    assert isinstance(w, symdock.Workspace)
    b, e = w.boundary, w.inner_ellipse
    assert b.ndim == 2 and b.shape[1] == 2 and e.shape == (720, 2)
    x, y = b[:, 0], b[:, 1]
    shoelace = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert shoelace == pytest.approx(w["workspace"]["area"], rel=1e-4)  # counter-clockwise, 400 points a quarter
    ell, x_range = w["ellipse"], w["workspace"]["x_range"]
    l_star = 0.5 * (x_range[0] + x_range[1])  # the workspace spans [l* - a, l* + a] in X
    assert x.min() == pytest.approx(x_range[0], abs=1e-9) and x.max() == pytest.approx(x_range[1], abs=1e-9)
    assert y.max() == pytest.approx(w["workspace"]["y_max"], rel=1e-9)
    np.testing.assert_allclose(((e[:, 0] - l_star) / ell["a"]) ** 2 + (e[:, 1] / ell["b"]) ** 2, 1.0, rtol=1e-8)


def test_table_joint_matrix_is_the_columns():
    r = symdock.plan(symdock.load_problem(problem_path("matunaga_four_link")))
    flat, m = r.table(rate=20), r.table(rate=20, joints="matrix")
    assert list(m) == ["t", "theta", "thetadot", "thetaddot", "tau", "end_a_x", "end_a_y", "base_attitude", "base_rate"]
    for block in ("theta", "thetadot", "thetaddot", "tau"):
        assert m[block].shape == (len(flat["t"]), 3)
        for j in range(3):
            np.testing.assert_array_equal(m[block][:, j], flat[f"{block}_{j + 1}"])
    np.testing.assert_array_equal(m["base_rate"], flat["base_rate"])
    with pytest.raises(symdock.UsageError, match="table: joints must be 'columns' or 'matrix'"):
        r.table(joints="rows")


def test_the_robust_campaign_example_writes_its_figure(tmp_path):
    """examples/python/robust_campaign.py: a robust plan of Table 1, a campaign of its plan, the figure."""
    import subprocess
    import sys
    example = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "robust_campaign.py")
    png = tmp_path / "robust.png"
    r = subprocess.run([sys.executable, example, str(png), "--robust", "0.9", "--runs", "60"], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert r.stdout.startswith("robust plan (P = 0.9): planned, T = ")
    assert re.search(r"^the plan's tracker: docked \d+ of 60 ", r.stdout, re.M), r.stdout
    assert re.search(r"^contact speed of the \d+ captured runs: ", r.stdout, re.M), r.stdout
