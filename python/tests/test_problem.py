"""Problems: loading, fields, YAML text, and the errors the CLI reports for the same files."""
import math

import pytest

import symdock
from conftest import problem_path, run_cli


def test_load_problem_reads_the_fields(table1_path):
    p = symdock.load_problem(table1_path)
    assert p.name == "matunaga_four_link"
    assert p.n_links == 4
    masses = [k.mass for k in p.structure.links]
    assert masses == pytest.approx([1.235, 1.011, 1.168, 1.182], abs=1e-12)
    assert p.structure.links[0]["com_from_a"] == pytest.approx(0.410)
    assert p.initial.joints_deg == pytest.approx([-120.0, 120.0, -120.0], abs=1e-12)
    assert p.structure.joints.limits_deg == pytest.approx((-170.0, 170.0))
    assert p.control.sampling_time == pytest.approx(0.4)
    assert p.target.mass == math.inf and p.target.docking_axis_deg is None
    with pytest.raises(AttributeError):
        p.target.mass = 1.0


def test_to_yaml_is_the_file_text_and_parses_back(table1_path):
    p = symdock.load_problem(table1_path)
    with open(table1_path, encoding="utf-8") as f:
        assert p.to_yaml() == f.read()
    q = symdock.problem_from_yaml(p.to_yaml())
    assert q.name == p.name and q._fields() == p._fields()
    moved = symdock.problem_from_yaml(p.to_yaml().replace("[0.55, 0.0]", "[0.5, 0.05]"))
    assert moved.target.position == pytest.approx([0.5, 0.05])


def test_a_bad_field_raises_problem_error_with_the_cli_code_and_message(tmp_path, table1_path):
    text = open(table1_path, encoding="utf-8").read().replace("mass: 1.011", "mass: -1", 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    with pytest.raises(symdock.ProblemError) as e:
        symdock.load_problem(str(bad))
    code, out, err = run_cli("workspace", str(bad), "--json")
    assert e.value.exit_code == code == 3
    assert e.value.field == "structure.links[1].mass"
    assert str(e.value) == out["error"]


def test_a_missing_file_is_a_problem_error():
    with pytest.raises(symdock.Error) as e:
        symdock.load_problem(problem_path("no_such_problem"))
    assert isinstance(e.value, symdock.ProblemError)
    assert e.value.exit_code == 3


def test_version_is_the_cli_version():
    """symdock.__version__ is what `symdock --version` prints after its name."""
    import subprocess
    from conftest import BINARY
    out = subprocess.run([BINARY, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "symdock " + symdock.__version__
