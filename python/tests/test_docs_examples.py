"""docs/python.md's examples are doctests: every ```python block of the page is a sequence of `>>>` examples, run
in order in one namespace (a block uses what the blocks above it made), from a fresh directory that has the
repository's problems/ (the examples' paths are relative to the repository root, and they write out/). The
outputs on the page are the real ones."""
import doctest
import os
import re

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
PAGE = os.path.join(ROOT, "docs", "python.md")
PROBLEMS = os.environ.get("SYMDOCK_PROBLEMS_DIR", os.path.join(ROOT, "problems"))
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def blocks():
    """(line number, text) of every ```python block of the page."""
    with open(PAGE, encoding="utf-8") as f:
        text = f.read()
    return [(text[:m.start()].count("\n") + 2, m.group(1)) for m in re.finditer(r"^```python\n(.*?)^```$", text, re.M | re.S)]


def test_every_python_block_is_a_doctest():
    found = blocks()
    assert len(found) >= 10
    for line, text in found:
        assert doctest.DocTestParser().get_examples(text), f"docs/python.md:{line}: a python block without >>> examples"


def test_the_examples_print_what_the_page_says(tmp_path, monkeypatch):
    os.symlink(os.path.abspath(PROBLEMS), tmp_path / "problems")
    monkeypatch.chdir(tmp_path)
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    globs = {}
    for line, text in blocks():
        test = parser.get_doctest(text, globs, f"docs/python.md:{line}", PAGE, line - 1)
        runner.run(test, clear_globs=False)
        globs = test.globs
    failed, attempted = runner.summarize(verbose=False)
    if failed:
        pytest.fail(f"{failed} of {attempted} examples of docs/python.md differ (the report above)")
