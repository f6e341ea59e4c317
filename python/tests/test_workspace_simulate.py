"""workspace and simulate: the same dicts as the CLI's --json, the trace as the trace.csv columns."""
import csv

import numpy as np
import pytest

import symdock
from conftest import problem_path, run_cli


def read_csv_columns(path):
    """A symdock CSV file as {column name without its unit: numpy array}."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    names = [h.split(" [")[0] for h in rows[0]]
    data = np.array([[float(c) if c != "" else np.nan for c in r] for r in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


@pytest.mark.parametrize("target", [None, (0.5, 0.1)])
def test_workspace_is_the_cli_json(table1_path, target):
    args = ["workspace", table1_path, "--json"] + (["--target", f"{target[0]},{target[1]}"] if target else [])
    code, cli, _ = run_cli(*args)
    assert code == 0
    assert symdock.workspace(symdock.load_problem(table1_path), target=target) == cli


@pytest.mark.parametrize("controller,drive", [("symmetric", "kinematic"), ("conventional", "kinematic"),
                                              ("semisymmetric", "torque")])
def test_simulate_is_the_cli_json_and_trace(tmp_path, table1_path, controller, drive):
    out = tmp_path / "sim"
    code, cli, _ = run_cli("simulate", table1_path, "--controller", controller, "--drive", drive, "--out", str(out),
                           "--json")
    r = symdock.simulate(symdock.load_problem(table1_path), controller=controller, drive=drive)
    assert r.status == cli["status"] == "captured"
    assert code == 0
    assert r.json == cli
    trace = read_csv_columns(out / "trace.csv")
    assert list(r.trace) == list(trace)
    for name, column in trace.items():
        np.testing.assert_allclose(r.trace[name], column, rtol=1e-9, atol=1e-12, err_msg=name)


def test_simulate_duration_and_a_timeout_are_statuses_not_errors(table1_path):
    r = symdock.simulate(symdock.load_problem(table1_path), duration=1.0)
    assert r.status == "timeout"
    assert r.trace["t"][-1] == pytest.approx(1.0, abs=0.41)


def test_simulate_rejects_an_unknown_controller(table1_path):
    with pytest.raises(symdock.UsageError) as e:
        symdock.simulate(symdock.load_problem(table1_path), controller="psychic")
    assert e.value.exit_code == 2
