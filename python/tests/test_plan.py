"""plan: the CLI's JSON, the export table, the plan directory; thread safety and the GIL."""
import json
import threading

import numpy as np
import pytest

import symdock
from conftest import problem_path, run_cli
from test_workspace_simulate import read_csv_columns

# Wall-clock fields: the only ones allowed to differ between two identical runs.
TIMINGS = {"time", "total_time", "wall_time", "median_compute_time"}


def strip_timings(v):
    if isinstance(v, dict):
        return {k: strip_timings(x) for k, x in v.items() if k not in TIMINGS}
    if isinstance(v, list):
        return [strip_timings(x) for x in v]
    return v


@pytest.fixture(scope="module")
def table1_plan(tmp_path_factory):
    path = problem_path("matunaga_four_link")
    out = tmp_path_factory.mktemp("cli") / "plan"
    code, cli, _ = run_cli("plan", path, "--out", str(out), "--json")
    assert code == 0
    return symdock.plan(symdock.load_problem(path)), cli, out


def test_plan_is_the_cli_json(table1_plan):
    r, cli, _ = table1_plan
    assert r.status == cli["status"] == "planned"
    assert r.duration == pytest.approx(cli["duration"], rel=1e-9)  # the JSON has 10 significant digits
    assert r.lower_bound == pytest.approx(cli["lower_bound"], rel=1e-9)
    assert strip_timings(r.json) == strip_timings(cli)


def test_table_is_the_csv_export(tmp_path, table1_plan):
    r, _, out = table1_plan
    csv_file = tmp_path / "export.csv"
    code, e, _ = run_cli("export", str(out), "--format", "csv", "--rate", "50", "--out", str(csv_file), "--json")
    assert code == 0
    table = r.table(rate=50)
    cli = read_csv_columns(csv_file)
    assert list(table) == list(cli)
    for name, column in cli.items():
        np.testing.assert_array_equal(table[name], column, err_msg=name)  # %.17g round-trips exactly


def test_save_writes_the_plan_directory_and_exports_the_same_crc(tmp_path, table1_plan):
    r, _, out = table1_plan
    saved = tmp_path / "saved"
    r.save(str(saved))
    assert sorted(p.name for p in saved.iterdir()) == sorted(p.name for p in out.iterdir() if not p.name.startswith("export"))
    assert (saved / "problem.yaml").read_bytes() == (out / "problem.yaml").read_bytes()
    a = json.loads((saved / "plan_data.json").read_text())
    b = json.loads((out / "plan_data.json").read_text())
    assert strip_timings(a) == strip_timings(b)
    ea = symdock.export(str(saved), "csv")
    code, eb, _ = run_cli("export", str(out), "--format", "csv", "--json")
    assert code == 0
    assert ea["crc32"] == eb["crc32"]
    skip = TIMINGS | {"file", "bytes", "epoch"}
    assert {k: v for k, v in ea.items() if k not in skip} == {k: v for k, v in eb.items() if k not in skip}


def test_export_and_verify_are_the_cli_json(tmp_path, table1_plan):
    _, _, out = table1_plan
    for fmt in ("csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem"):
        target = tmp_path / f"e.{fmt}"
        e = symdock.export(str(out), fmt, rate=20.0, out=str(target))
        assert e["format"] == fmt and e["file"] == str(target)
        code, cli, _ = run_cli("verify", str(target), "--problem", problem_path("matunaga_four_link"), "--json")
        assert code == 0
        v = symdock.verify(str(target), problem=problem_path("matunaga_four_link"))
        assert strip_timings(v) == strip_timings(cli)


def test_flight_c_folder_exports_and_verifies_as_the_cli(tmp_path, table1_plan):
    _, _, out = table1_plan
    target = tmp_path / "fc"
    e = symdock.export(str(out), "flight-c", out=str(target), real="float")
    assert e["format"] == "flight-c" and e["real"] == "float" and e["file"] == str(target)
    assert (target / "sdf_plan_data.c").read_text().count("const sdf_plan symdock_plan = {") == 1
    code, cli, _ = run_cli("verify", str(target), "--problem", problem_path("matunaga_four_link"), "--json")
    assert code == 0
    v = symdock.verify(str(target), problem=problem_path("matunaga_four_link"))
    assert strip_timings(v) == strip_timings(cli)
    assert v["replay"]["tracked"]["captured_at_T"]


def test_a_corrupt_export_is_a_corrupt_error_with_the_cli_code(tmp_path, table1_plan):
    _, _, out = table1_plan
    target = tmp_path / "e.csv"
    symdock.export(str(out), "csv", out=str(target))
    data = bytearray(target.read_bytes())
    data[-20] ^= 0x5A
    target.write_bytes(bytes(data))
    code, cli, _ = run_cli("verify", str(target), "--json")
    with pytest.raises(symdock.CorruptError) as e:
        symdock.verify(str(target))
    assert e.value.exit_code == code == 12
    assert str(e.value) == cli["error"]


def test_an_unwritable_directory_is_an_output_error(table1_plan):
    r, _, _ = table1_plan
    with pytest.raises(symdock.OutputError) as e:
        r.save("/proc/symdock-cannot-write-here")
    assert e.value.exit_code == 4


def test_four_problems_on_four_threads_equal_the_serial_plans():
    names = ["matunaga_four_link", "five_link_odd", "fold_four_link", "blocked_four_link"]
    problems = [symdock.load_problem(problem_path(n)) for n in names]
    serial = [strip_timings(symdock.plan(p).json) for p in problems]
    parallel = [None] * len(problems)

    def run(i):
        parallel[i] = strip_timings(symdock.plan(problems[i]).json)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(problems))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert parallel == serial


def test_the_gil_is_released_while_planning():
    p = symdock.load_problem(problem_path("five_link_odd"))
    done = threading.Event()
    ticks = 0

    def work():
        symdock.plan(p)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():  # runs only while plan() does not hold the GIL
        ticks += 1
    t.join()
    assert ticks > 1000


def test_straight_first_off_is_the_clis_no_straight_first():
    """Table 1's straight motion certifies: by default it is the path and no planner runs; with
    straight_first=False RRTConnect's path, which here is the same straight motion, gives the same plan."""
    path = problem_path("matunaga_four_link")
    p = symdock.load_problem(path)
    straight = symdock.plan(p)
    sampled = symdock.plan(p, straight_first=False)
    code, cli, _ = run_cli("plan", path, "--no-straight-first", "--json")
    assert code == 0
    assert straight.json["stages"]["sampling"]["path"] == "straight"
    assert sampled.json["stages"]["sampling"]["path"] == cli["stages"]["sampling"]["path"] == "planner"
    assert strip_timings(sampled.json) == strip_timings(cli)
    assert sampled.duration == straight.duration


def test_plan_rejects_an_unknown_planner_with_the_cli_code():
    p = symdock.load_problem(problem_path("matunaga_four_link"))
    with pytest.raises(symdock.UsageError) as e:
        symdock.plan(p, planner="Dijkstra")
    assert e.value.exit_code == 2


def test_the_sweep_example_writes_its_figure(tmp_path):
    import os
    import subprocess
    import sys
    example = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "sweep_targets.py")
    png = tmp_path / "sweep.png"
    r = subprocess.run([sys.executable, example, str(png), "--points", "3"], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _chain_problem(n):
    """benchmarks/chain_problem.py n, as a symdock.Problem."""
    import importlib.util
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "..", "benchmarks", "chain_problem.py")
    spec = importlib.util.spec_from_file_location("chain_problem", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return symdock.problem_from_yaml(module.chain_problem(n))


def test_max_seconds_ends_plan_and_simulate_with_the_cli_code():
    p = _chain_problem(201)
    with pytest.raises(symdock.BudgetError) as e:
        symdock.plan(p, max_seconds=0.001)
    assert e.value.exit_code == 17
    assert str(e.value).startswith("max_seconds: the time budget of 0.001 s ended during ")
    with pytest.raises(symdock.BudgetError) as e:
        symdock.simulate(p, max_seconds=0.001)
    assert e.value.exit_code == 17
    assert "ended during the flight at t = " in str(e.value)
    for bad in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(symdock.UsageError):
            symdock.simulate(p, max_seconds=bad)
        with pytest.raises(symdock.UsageError):
            symdock.plan(p, max_seconds=bad)


def test_a_budget_that_does_not_end_changes_nothing(table1_plan):
    r, _, _ = table1_plan
    b = symdock.plan(symdock.load_problem(problem_path("matunaga_four_link")), max_seconds=3600)
    assert b.status == "planned"
    assert b.duration == r.duration
    assert strip_timings(b.json) == strip_timings(r.json)


def test_robust_plan_is_the_cli_certificate():
    """robust=: the CLI's --robust plan and certificate; robust options alone are a UsageError."""
    path = problem_path("matunaga_four_link")
    none = {k: {"distribution": "none"} for k in ("mass", "inertia", "com", "initial_joints_deg", "target_velocity",
                                                  "sampling_time", "servo_gain", "torque_limit", "encoder_bias_deg",
                                                  "sampling_jitter")}
    none["sensor_noise"] = 0.0
    r = symdock.plan(symdock.load_problem(path), robust=0.9, dispersions=none)
    assert r.status == "planned"
    c = r.json["robust"]
    # The default certificate for 0.9: 69 runs that may miss 2 (docs/physics.md §14.3).
    assert c["certified"] and c["runs"] == 69 and c["docked_runs"] == 69 and c["cost_percent"] == 0.0
    with pytest.raises(symdock.UsageError, match="docked rate to prove"):
        symdock.plan(symdock.load_problem(path), dispersions=none)
