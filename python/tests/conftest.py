"""Shared fixtures: the shipped problems and the CLI binary the results are compared with."""
import json
import os
import subprocess

import pytest

PROBLEMS = os.environ.get("SYMDOCK_PROBLEMS_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "problems"))
BINARY = os.environ.get("SYMDOCK_BINARY", "symdock")


def problem_path(name):
    return os.path.join(PROBLEMS, name + ".yaml")


def run_cli(*args):
    """Runs the symdock executable; returns (exit code, parsed stdout JSON or None, stderr)."""
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, check=False)
    out = json.loads(r.stdout) if r.stdout.strip() else None
    return r.returncode, out, r.stderr


@pytest.fixture
def table1_path():
    return problem_path("matunaga_four_link")
