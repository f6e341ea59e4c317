"""montecarlo and bench: the CLI's summary and its runs.csv, as numpy columns; resume= as --resume."""
import csv
import fcntl
import io
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import symdock
from conftest import BINARY, PROBLEMS, problem_path, run_cli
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


def test_montecarlo_of_a_saved_plan_is_the_cli_campaign(tmp_path):
    """plan= flies a plan directory (montecarlo --plan DIR): the same runs and summary as the CLI."""
    path = problem_path("matunaga_four_link")
    plan_dir = tmp_path / "plan"
    code, _, _ = run_cli("plan", path, "--out", str(plan_dir), "--json")
    assert code == 0
    out = tmp_path / "mc"
    code, cli, _ = run_cli("montecarlo", "--plan", str(plan_dir), "--runs", "8", "--seed", "4", "--out", str(out), "--json")
    assert code == 0
    assert cli["nominal_plan"]["source"] == str(plan_dir)
    mc = symdock.montecarlo(None, 8, seed=4, plan=plan_dir)
    assert_columns_equal(mc["runs"], out / "runs.csv")
    assert strip_timings({k: v for k, v in mc.items() if k != "runs"}) == strip_timings(
        {k: v for k, v in cli.items() if k != "runs"})
    with pytest.raises(symdock.UsageError, match="either problem"):
        symdock.montecarlo(symdock.load_problem(path), 8, plan=plan_dir)
    with pytest.raises(symdock.UsageError, match="either problem"):
        symdock.montecarlo(None, 8)


def test_montecarlo_progress_reports_to_the_last_run():
    """progress=: dicts with the runs done, never decreasing, the last one finished with every run."""
    p = symdock.load_problem(problem_path("matunaga_four_link"))
    seen = []
    mc = symdock.montecarlo(p, 200, seed=3, jobs=2, progress=seen.append)
    assert seen, "no progress report"
    assert set(seen[-1]) == {"done", "total", "elapsed", "rate", "eta", "finished", "interrupted", "resumed"}
    done = [d["done"] for d in seen]
    assert done == sorted(done)
    assert all(d["total"] == 200 for d in seen)
    assert seen[-1]["finished"] and not seen[-1]["interrupted"] and seen[-1]["done"] == 200
    assert not any(d["finished"] for d in seen[:-1])
    assert len(mc["runs"]["run"]) == 200


def test_progress_that_raises_stops_the_campaign_and_propagates():
    p = symdock.load_problem(problem_path("matunaga_four_link"))
    seen = []

    def stop_after_some(d):
        seen.append(d)
        if d["done"] >= 5:
            raise KeyError("enough")

    with pytest.raises(KeyError):
        symdock.montecarlo(p, 100000, seed=3, jobs=2, progress=stop_after_some)
    assert seen[-1]["done"] < 100000
    with pytest.raises(symdock.UsageError, match="progress: must be None or a callable"):
        symdock.montecarlo(p, 10, progress=3)
    with pytest.raises(symdock.UsageError, match="progress: must be None or a callable"):
        symdock.bench([problem_path("matunaga_four_link")], progress="no")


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


# resume=: the CLI's --resume DIR (docs/commands.md, resuming a campaign). A Table 1 campaign of
# MC_RUNS runs (about 1.5 ms each), stopped by SIGKILL after a few runs and resumed from Python, must
# end with the files of an uninterrupted campaign.
MC_RUNS = 400
MC_SEED = 3
MC_FILES = ["summary.json", "hist_time.svg", "hist_normal_speed.svg", "hist_impulse.svg", "hist_clearance.svg",
            "scatter_speed_impulse.svg"]
PIPE_BYTES = 4096  # the child's stderr pipe: it blocks after about 50 unread progress lines


def mc_cli_args(directory_option, directory, runs=MC_RUNS, seed=MC_SEED):
    return ["montecarlo", problem_path("matunaga_four_link"), "--runs", str(runs), "--seed", str(seed),
            directory_option, str(directory)]


def without_columns(text, drop):
    """A CSV text without the columns named in `drop` (their name before ' [unit]')."""
    rows = list(csv.reader(io.StringIO(text)))
    keep = [i for i, h in enumerate(rows[0]) if h.split(" [")[0] not in drop]
    return [[r[i] for i in keep] for r in rows]


def journal_runs(directory):
    """The complete run lines of directory/.journal (header lines not counted)."""
    journal = directory / ".journal"
    if not journal.is_dir():
        return 0
    n = 0
    for f in journal.iterdir():
        lines = f.read_bytes().count(b"\n")
        n += max(lines - 1, 0)
    return n


@pytest.fixture(scope="module")
def mc_reference(tmp_path_factory):
    """The uninterrupted campaign's directory (the CLI's)."""
    ref = tmp_path_factory.mktemp("mc_reference") / "mc"
    code, _, err = run_cli(*mc_cli_args("--out", ref), "--json")
    assert code == 0, err
    assert not (ref / ".journal").exists()
    return ref


def assert_same_campaign(directory, mc, reference):
    """directory (and the dict mc) hold the reference campaign: runs.csv row for row apart from
    compute_time, the other files byte for byte, no journal left."""
    assert not (directory / ".journal").exists()
    runs = (directory / "runs.csv").read_text(encoding="utf-8")
    ref_runs = (reference / "runs.csv").read_text(encoding="utf-8")
    assert runs.count("\n") == MC_RUNS + 1
    assert without_columns(runs, {"compute_time"}) == without_columns(ref_runs, {"compute_time"})
    for f in MC_FILES:
        assert (directory / f).read_bytes() == (reference / f).read_bytes(), f
    summary = json.loads((reference / "summary.json").read_text(encoding="utf-8"))
    assert {k: v for k, v in mc.items() if k != "runs"} == {k: v for k, v in summary.items() if k != "runs"}
    assert_columns_equal(mc["runs"], reference / "runs.csv")
    assert not [p for p in directory.iterdir() if ".tmp-" in p.name]


def kill_after_progress(args, target):
    """Runs the CLI with args (progress after every run on a small stderr pipe) and SIGKILLs it once a
    progress line shows >= target finished runs. Every run waits for its progress line to be written,
    and the child blocks on the full pipe while the test has not read its lines, so when killed it is
    past target by at most the lines of two pipe capacities (the pipe's and the test's last read):
    about 110 runs, whatever the speed of either process."""
    read_end, write_end = os.pipe()
    fcntl.fcntl(write_end, fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    child = subprocess.Popen([BINARY, *args, "--progress-interval", "0"], stdout=subprocess.DEVNULL, stderr=write_end)
    os.close(write_end)
    progress = re.compile(r": ([0-9]+)/[0-9]+ runs,")
    killed = False
    with os.fdopen(read_end, "r", encoding="utf-8") as err:
        for line in err:
            m = progress.search(line)
            if not killed and m and int(m.group(1)) >= target:
                child.send_signal(signal.SIGKILL)
                killed = True
    child.wait()
    assert killed, "the progress never reached the target"
    assert child.returncode == -signal.SIGKILL


def python_child(code):
    """A Python process running `code` with the symdock module of this test session importable."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def test_montecarlo_resume_after_sigkill_of_the_cli_equals_uninterrupted(tmp_path, mc_reference):
    d = tmp_path / "mc"
    kill_after_progress(mc_cli_args("--out", d), 10)
    journaled = journal_runs(d)
    assert 10 <= journaled < MC_RUNS
    assert not (d / "runs.csv").exists()  # SIGKILL: no file but the journal
    mc = symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED, jobs=2,
                            resume=d)
    assert mc["status"] == "completed"
    assert_same_campaign(d, mc, mc_reference)


def test_montecarlo_resume_after_sigkill_of_python_equals_uninterrupted(tmp_path, mc_reference):
    d = tmp_path / "mc"
    child = python_child(
        "import symdock\n"
        f"p = symdock.load_problem({problem_path('matunaga_four_link')!r})\n"
        f"symdock.montecarlo(p, {MC_RUNS}, seed={MC_SEED}, out={str(d)!r})\n")
    # Killed once its journal holds some runs: a run count, read from the journal the call writes.
    while child.poll() is None and journal_runs(d) < 5:
        time.sleep(0.001)
    child.send_signal(signal.SIGKILL)
    _, err = child.communicate()
    assert child.returncode == -signal.SIGKILL, err
    journaled = journal_runs(d)
    assert 5 <= journaled < MC_RUNS
    # The CLI resumes the journal the Python call wrote, and Python the CLI's: one format, one identity.
    kill_after_progress(mc_cli_args("--resume", d), 5)
    assert journal_runs(d) >= journaled + 5
    mc = symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED,
                            out=d, resume=d)
    assert_same_campaign(d, mc, mc_reference)


def test_montecarlo_resume_after_ctrl_c_of_python_equals_uninterrupted(tmp_path, mc_reference):
    """Ctrl-C (SIGINT) in a Python campaign with out=: InterruptedError carries the runs done, their
    files are written and the journal stays; resume= then ends with the uninterrupted files."""
    d = tmp_path / "mc"
    child = python_child(
        "import sys, symdock\n"
        f"p = symdock.load_problem({problem_path('matunaga_four_link')!r})\n"
        "try:\n"
        f"    symdock.montecarlo(p, {MC_RUNS}, seed={MC_SEED}, out={str(d)!r})\n"
        "except symdock.InterruptedError as e:\n"
        "    print('interrupted', e.exit_code, len(e.summary['runs']['run']), file=sys.stderr)\n"
        "    sys.exit(e.exit_code)\n")
    while child.poll() is None and journal_runs(d) < 5:
        time.sleep(0.001)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate()
    assert child.returncode == 15, err
    m = re.search(r"interrupted 15 ([0-9]+)", err)
    assert m, err
    done = int(m.group(1))
    assert 5 <= done < MC_RUNS
    assert journal_runs(d) == done
    runs = (d / "runs.csv").read_text(encoding="utf-8")
    assert runs.count("\n") == done + 1
    mc = symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED,
                            resume=d)
    assert mc["status"] == "completed"
    assert_same_campaign(d, mc, mc_reference)


def test_montecarlo_resume_without_a_journal_starts_afresh(tmp_path, mc_reference):
    d = tmp_path / "new"
    mc = symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED,
                            resume=str(d))
    assert_same_campaign(d, mc, mc_reference)
    # Again into the finished directory: no journal, so the whole campaign runs again, as the CLI's does.
    code, _, err = run_cli(*mc_cli_args("--resume", d), "--json")
    assert code == 0, err
    assert "resumed from the journal" not in err
    again = symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED,
                               resume=d)
    assert_same_campaign(d, again, mc_reference)


@pytest.fixture
def killed_campaign(tmp_path):
    """A directory holding the journal of a Table 1 campaign (MC_RUNS runs, seed MC_SEED) killed by SIGKILL."""
    d = tmp_path / "killed"
    kill_after_progress(mc_cli_args("--out", d), 5)
    assert 5 <= journal_runs(d) < MC_RUNS
    return d


@pytest.mark.parametrize("runs,seed,names", [(MC_RUNS, MC_SEED + 1, f"seed is {MC_SEED} there, {MC_SEED + 1} here"),
                                             (MC_RUNS + 1, MC_SEED, f"runs is {MC_RUNS} there, {MC_RUNS + 1} here")])
def test_montecarlo_resume_of_another_campaign_is_a_resume_error(killed_campaign, runs, seed, names):
    d = killed_campaign
    journal = (d / ".journal" / "rank-0.csv").read_bytes()
    code, cli, _ = run_cli(*mc_cli_args("--resume", d, runs=runs, seed=seed), "--json")
    assert code == 16
    with pytest.raises(symdock.ResumeError) as e:
        symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), runs, seed=seed, resume=str(d))
    assert isinstance(e.value, symdock.Error)
    assert e.value.exit_code == symdock.ResumeError.exit_code == 16
    assert str(e.value) == cli["error"]
    assert "\n" not in str(e.value) and names in str(e.value)
    assert (d / ".journal" / "rank-0.csv").read_bytes() == journal  # untouched
    assert not (d / "runs.csv").exists()


def test_montecarlo_resume_of_a_corrupt_journal_is_a_corrupt_error(killed_campaign):
    d = killed_campaign
    journal = d / ".journal" / "rank-0.csv"
    lines = journal.read_bytes().split(b"\n")
    lines[1] = lines[1].replace(b",", b";", 1)  # a complete line whose CRC no longer matches
    journal.write_bytes(b"\n".join(lines))
    code, cli, _ = run_cli(*mc_cli_args("--resume", d), "--json")
    assert code == 12
    with pytest.raises(symdock.CorruptError) as e:
        symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), MC_RUNS, seed=MC_SEED, resume=d)
    assert e.value.exit_code == 12
    assert str(e.value) == cli["error"]
    assert not (d / "runs.csv").exists()


def test_out_and_resume_must_name_one_directory(tmp_path):
    p = symdock.load_problem(problem_path("matunaga_four_link"))
    code, _, err = run_cli(*mc_cli_args("--resume", tmp_path / "a"), "--out", str(tmp_path / "b"), "--json")
    assert code == 2
    with pytest.raises(symdock.UsageError) as e:
        symdock.montecarlo(p, 2, out=tmp_path / "b", resume=tmp_path / "a")
    assert str(e.value) == f"out {tmp_path / 'b'} and resume {tmp_path / 'a'} name different directories " \
                           "(resume alone writes into its directory)"
    with pytest.raises(symdock.UsageError):
        symdock.bench([problem_path("matunaga_four_link")], out=tmp_path / "b", resume=tmp_path / "a")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_bench_out_writes_the_cli_files_and_resume_checks_the_campaign(tmp_path, killed_campaign):
    suite = [problem_path("matunaga_four_link")]
    out = tmp_path / "bench"
    b = symdock.bench(suite, out=out)
    assert b["out"] == str(out)
    assert not (out / ".journal").exists()
    assert_columns_equal(b["results"], out / "results.csv")
    assert {"results.csv", "summary.md", "summary.svg", "ompl_matunaga_four_link.log"} <= {p.name for p in out.iterdir()}
    # A bench resume of the Monte Carlo campaign's journal: another campaign.
    code, cli, _ = run_cli("bench", *suite, "--resume", str(killed_campaign), "--json")
    assert code == 16
    with pytest.raises(symdock.ResumeError) as e:
        symdock.bench(suite, resume=killed_campaign)
    assert str(e.value) == cli["error"]
