"""montecarlo and bench: the CLI's summary and its runs.csv, as numpy columns."""
import csv

import numpy as np
import pytest

import symdock
from conftest import PROBLEMS, problem_path, run_cli
from test_plan import strip_timings

# Columns measured in wall-clock time: the only ones allowed to differ between identical runs.
COMPUTE = {"compute_time", "sampling_time"}  # bench: the OMPL stage's wall time


def read_runs(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return [h.split(" [")[0] for h in rows[0]], rows[1:]


def assert_columns_equal(columns, path):
    names, rows = read_runs(path)
    assert list(columns) == names
    for i, name in enumerate(names):
        if name in COMPUTE:
            continue
        cells = [r[i] for r in rows]
        col = columns[name]
        assert len(col) == len(cells), name
        if col.dtype.kind in "fi":
            expected = np.array([float(c) if c != "" else np.nan for c in cells])
            np.testing.assert_array_equal(col, expected, err_msg=name)
        else:
            assert [str(x) for x in col] == cells, name


def test_montecarlo_is_the_cli_campaign(tmp_path):
    path = problem_path("matunaga_four_link")
    out = tmp_path / "mc"
    code, cli, _ = run_cli("montecarlo", path, "--runs", "10", "--seed", "3", "--out", str(out), "--json")
    assert code == 0
    mc = symdock.montecarlo(symdock.load_problem(path), 10, seed=3, jobs=2)
    assert_columns_equal(mc["runs"], out / "runs.csv")
    # summary.json's "runs" is the run count; here it is the runs themselves.
    assert len(mc["runs"]["run"]) == cli["runs"] == 10
    assert strip_timings({k: v for k, v in mc.items() if k != "runs"}) == strip_timings(
        {k: v for k, v in cli.items() if k != "runs"})


def test_bench_is_the_cli_campaign(tmp_path):
    suite = [problem_path("matunaga_four_link"), problem_path("blocked_four_link")]
    out = tmp_path / "bench"
    code, cli, _ = run_cli("bench", *suite, "--seeds", "1", "--out", str(out), "--json")
    assert code == 0
    b = symdock.bench(suite, seeds=1, jobs=2)
    assert_columns_equal(b["results"], out / "results.csv")
    # "out" is the directory the CLI wrote (None here: nothing was written).
    assert b["out"] is None
    assert strip_timings({k: v for k, v in b.items() if k not in ("results", "out")}) == strip_timings(
        {k: v for k, v in cli.items() if k != "out"})


def test_a_bad_dispersion_file_is_a_problem_error(tmp_path):
    bad = tmp_path / "d.yaml"
    bad.write_text("mass: {distribution: cauchy}\n", encoding="utf-8")
    code, cli, _ = run_cli("montecarlo", problem_path("matunaga_four_link"), "--runs", "2", "--dispersions",
                           str(bad), "--json")
    with pytest.raises(symdock.ProblemError) as e:
        symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), 2, dispersions=str(bad))
    assert e.value.exit_code == code == 3
    assert str(e.value) == cli["error"]
