"""symdock.view: the page `symdock view` writes, byte for byte, and its `view --json` dict."""
import os
import pathlib

import pytest

import symdock
from conftest import problem_path, run_cli


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    """blocked_four_link planned by the CLI (`symdock plan --out`): an obstacle on the resolved-rate path."""
    d = tmp_path_factory.mktemp("view") / "plan"
    code, _, err = run_cli("plan", problem_path("blocked_four_link"), "--out", str(d), "--json")
    assert code == 0, err
    return d


def test_the_page_is_the_clis_byte_for_byte(tmp_path, plan_dir):
    code, cli, err = run_cli("view", str(plan_dir), "--out", str(tmp_path / "cli.html"), "--json")
    assert code == 0, err
    r = symdock.view(str(plan_dir), out=tmp_path / "py.html")
    assert (tmp_path / "py.html").read_bytes() == (tmp_path / "cli.html").read_bytes()
    assert r == {**cli, "out": str(tmp_path / "py.html")}
    assert r["status"] == "written" and r["kind"] == "plan" and r["bytes"] == (tmp_path / "py.html").stat().st_size


def test_the_default_output_is_plan_dir_view_html(tmp_path, plan_dir):
    d = tmp_path / "copy"
    d.mkdir()
    for f in plan_dir.iterdir():
        (d / f.name).write_bytes(f.read_bytes())
    r = symdock.view(d)  # a pathlib.Path: the page's source is its text
    assert r["out"] == os.path.join(str(d), "view.html")
    code, _, err = run_cli("view", str(d), "--out", str(tmp_path / "cli.html"), "--json")
    assert code == 0, err
    assert (d / "view.html").read_bytes() == (tmp_path / "cli.html").read_bytes()


def test_a_campaign_directory_is_the_clis_page_too(tmp_path):
    mc = tmp_path / "mc"
    symdock.montecarlo(symdock.load_problem(problem_path("matunaga_four_link")), 3, out=mc)
    code, cli, _ = run_cli("view", str(mc), "--out", str(tmp_path / "cli.html"), "--json")
    assert code == 0
    r = symdock.view(str(mc), out=tmp_path / "py.html")
    assert r["kind"] == "montecarlo" == cli["kind"]
    assert (tmp_path / "py.html").read_bytes() == (tmp_path / "cli.html").read_bytes()


def test_not_a_viewer_directory_is_a_usage_error_and_writes_nothing(tmp_path, plan_dir):
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(symdock.UsageError) as e:
        symdock.view(empty)
    assert e.value.exit_code == 2
    assert not (empty / "view.html").exists()
    with pytest.raises(symdock.UsageError):
        symdock.view(tmp_path / "none")
    with pytest.raises(symdock.UsageError, match="view: directory must be a path"):
        symdock.view(3)
    with pytest.raises(symdock.UsageError, match="view: out must be a path"):
        symdock.view(plan_dir, out=1.5)
    with pytest.raises(symdock.OutputError) as o:
        symdock.view(plan_dir, out=tmp_path / "no" / "such" / "v.html")
    assert o.value.exit_code == 4


def test_a_changed_problem_file_is_a_problem_error(tmp_path, plan_dir):
    d = tmp_path / "changed"
    d.mkdir()
    for f in plan_dir.iterdir():
        (d / f.name).write_bytes(f.read_bytes())
    (d / "problem.yaml").write_text((plan_dir / "problem.yaml").read_text() + "\n# edited\n")
    with pytest.raises(symdock.ProblemError) as e:
        symdock.view(d)
    code, _, _ = run_cli("view", str(d), "--json")
    assert e.value.exit_code == code == 3
    assert not (d / "view.html").exists()


def test_a_saved_plan_views_as_the_cli_view_of_it(tmp_path):
    r = symdock.plan(symdock.load_problem(pathlib.Path(problem_path("matunaga_four_link"))))
    r.save(tmp_path / "saved")
    code, _, err = run_cli("view", str(tmp_path / "saved"), "--out", str(tmp_path / "cli.html"), "--json")
    assert code == 0, err
    symdock.view(str(tmp_path / "saved"), out=str(tmp_path / "py.html"))
    assert (tmp_path / "py.html").read_bytes() == (tmp_path / "cli.html").read_bytes()
