"""The package: __version__, the public functions' signatures (the extension's, documented in docs/python.md)
and the type stubs symdock/_core.pyi with py.typed. The wheel itself: python/tests/wheel.sh (ctest python_wheel)."""
import ast
import inspect
import os
import re
import subprocess
import sys

import pytest

import symdock
from conftest import BINARY

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
PACKAGE = os.path.dirname(symdock.__file__)
STUB = os.path.join(PACKAGE, "_core.pyi")

FUNCTIONS = [n for n in symdock.__all__ if inspect.isfunction(getattr(symdock, n))]
CLASSES = [n for n in symdock.__all__ if getattr(getattr(symdock, n), "__module__", None) == "symdock._core"]
METHODS = [(c, m) for c in CLASSES for m, v in vars(getattr(symdock, c)).items()
           if not m.startswith("_") and callable(v)]


def parameters(node):
    """[(name, default or inspect.Parameter.empty)] of an ast function definition or call."""
    if isinstance(node, ast.Call):  # a documented call: symdock.f(a, b, c=1)
        return [(a.id, inspect.Parameter.empty) for a in node.args] + \
               [(k.arg, ast.literal_eval(k.value)) for k in node.keywords]
    args = node.args.posonlyargs + node.args.args
    defaults = [inspect.Parameter.empty] * (len(args) - len(node.args.defaults)) + \
               [ast.literal_eval(d) for d in node.args.defaults]
    return [(a.arg, d) for a, d in zip(args, defaults)]


def signature_of(f):
    return [(p.name, p.default) for p in inspect.signature(f).parameters.values()]


def core_signature(f):
    """The parameters of a pybind11 function from the signature line its docstring starts with."""
    line = f.__doc__.split("\n", 1)[0]
    return parameters(ast.parse(f"def {line}: pass").body[0])


def stub():
    with open(STUB, encoding="utf-8") as f:
        return ast.parse(f.read())


def stub_members(node):
    return {n.name: n for n in node.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))} | \
           {n.target.id: n for n in node.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}


def test_version_is_the_cli_and_the_cmake_project_version():
    """__version__ (the C++ kSymdockVersion) is `symdock --version`'s and project(VERSION) of CMakeLists.txt,
    which setup.py makes the wheel's version."""
    out = subprocess.run([BINARY, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "symdock " + symdock.__version__
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        m = re.search(r"^\s*project\s*\(\s*symdock\b[^)]*?\bVERSION\s+([0-9.]+)", f.read(), re.M | re.S)
    assert m and m.group(1) == symdock.__version__
    assert re.fullmatch(r"[0-9]+\.[0-9]+\.[0-9]+", symdock.__version__)


def test_every_function_of_the_extension_is_public():
    core = {n for n, v in vars(symdock._core).items() if not n.startswith("_") and callable(v)}
    assert core - set(CLASSES) == set(FUNCTIONS)
    assert set(CLASSES) == {"Problem", "SimulationResult", "PlanResult"}
    assert not [n for n in symdock.__all__ if not hasattr(symdock, n)]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_a_public_function_has_the_extensions_signature(name):
    f = getattr(symdock, name)
    sig = inspect.signature(f)
    assert all(p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD for p in sig.parameters.values())
    assert sig.return_annotation is not inspect.Signature.empty
    assert f.__doc__ and f.__module__ == "symdock"
    assert signature_of(f) == core_signature(getattr(symdock._core, name))


@pytest.mark.parametrize("cls,name", METHODS)
def test_a_public_method_has_the_extensions_signature(cls, name):
    f = getattr(getattr(symdock, cls), name)
    assert f.__doc__
    assert signature_of(f) == core_signature(getattr(symdock, "_core_" + name))  # the extension's method


def test_the_documented_signatures_are_the_functions():
    """Each `symdock.f(...)` heading of docs/python.md: the leading parameters of f, with f's defaults."""
    with open(os.path.join(ROOT, "docs", "python.md"), encoding="utf-8") as f:
        headings = re.findall(r"^#+ `(symdock\.\w+\(.*\))(?: -> \w+)?`$", f.read(), re.M)
    documented = {}
    for h in headings:
        call = ast.parse(h, mode="eval").body
        documented[call.func.attr] = parameters(call)
    assert set(documented) == set(FUNCTIONS)
    for name, params in documented.items():
        assert signature_of(getattr(symdock, name))[:len(params)] == params, name


def test_the_stub_names_every_public_function_class_and_attribute():
    assert os.path.isfile(os.path.join(PACKAGE, "py.typed"))
    members = stub_members(stub())
    assert isinstance(members.get("__version__"), ast.AnnAssign)
    for name in FUNCTIONS:
        assert isinstance(members.get(name), ast.FunctionDef), f"{name} is not in {STUB}"
        assert parameters(members[name]) == signature_of(getattr(symdock, name)), name
        assert members[name].returns is not None
        assert all(a.annotation is not None for a in members[name].args.args), name
    for cls in CLASSES:
        assert isinstance(members.get(cls), ast.ClassDef), f"{cls} is not in {STUB}"
        names = stub_members(members[cls])
        public = {n for n in dir(getattr(symdock, cls)) if not n.startswith("_")}
        assert public <= set(names), f"{cls}: {sorted(public - set(names))} not in {STUB}"
        for name in public:
            v = getattr(getattr(symdock, cls), name)
            if callable(v):
                assert parameters(names[name])[1:] == signature_of(v)[1:], f"{cls}.{name}"


def test_the_stub_is_valid_python_naming_only_existing_things():
    tree = stub()
    compile(tree, STUB, "exec")
    public = set(symdock.__all__)
    for name, node in stub_members(tree).items():
        if not name.startswith("_"):
            assert name in public, f"{STUB} names {name}, which symdock does not export"


def test_the_source_folder_without_the_extension_says_what_to_do():
    """python/symdock alone (first on sys.path from inside python/) has no _core: the ImportError says why."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONDONTWRITEBYTECODE": "1"}
    r = subprocess.run([sys.executable, "-c", "import symdock"], cwd=os.path.join(ROOT, "python"), env=env,
                       capture_output=True, text=True, check=False)
    assert r.returncode == 1
    assert "ImportError: symdock: the compiled extension symdock._core cannot be imported" in r.stderr
    assert "PYTHONPATH=build/python" in r.stderr and "docs/python.md, Install" in r.stderr


def test_wrong_types_are_usage_errors_naming_the_argument(tmp_path):
    """A value of the wrong type is a symdock.UsageError naming the function and argument (never pybind11's
    TypeError or RuntimeError); a path may be a pathlib.Path."""
    import pathlib
    path = pathlib.Path(os.environ.get("SYMDOCK_PROBLEMS_DIR", "problems")) / "matunaga_four_link.yaml"
    p = symdock.load_problem(path)
    assert p.name == "matunaga_four_link"
    cases = [
        (lambda: symdock.load_problem(5), "load_problem: path must be a path"),
        (lambda: symdock.plan(p, target="far"), "plan: target must be an (X, Y) pair"),
        (lambda: symdock.plan(p, target=(0.5, "x")), "plan: target[1] must be a number"),
        (lambda: symdock.plan(p, seed=-1), "plan: seed must be >= 0, got -1"),
        (lambda: symdock.plan(p, seed=1.5), "plan: seed must be an integer, got float"),
        (lambda: symdock.plan(p, max_seconds="1"), "plan: max_seconds must be a number, got str"),
        (lambda: symdock.plan(p, straight_first=1), "plan: straight_first must be a bool, got int"),
        (lambda: symdock.montecarlo(p, runs=-5), "montecarlo: runs must be >= 1, got -5"),
        (lambda: symdock.montecarlo(p, runs=True), "montecarlo: runs must be an integer, got bool"),
        (lambda: symdock.workspace(p, target=[1.0]), "workspace: target must be an (X, Y) pair"),
        (lambda: symdock.simulate(p, duration=[1]), "simulate: duration must be a number, got list"),
        (lambda: symdock.export(3, "csv"), "export: plan_dir must be a path"),
        (lambda: symdock.verify(tmp_path / "x.csv", problem=7), "verify: problem must be a path"),
    ]
    for call, message in cases:
        with pytest.raises(symdock.UsageError, match=re.escape(message)) as e:
            call()
        assert e.value.exit_code == 2
    # A workspace at a pathlib target pair of numpy floats is fine.
    import numpy as np
    assert symdock.workspace(p, target=np.array([0.5, 0.1]))["target"]


def test_a_problem_pickles_to_an_equal_problem():
    """pickle (and so ProcessPoolExecutor) carries a Problem as its YAML text and source."""
    import pickle
    path = os.path.join(os.environ.get("SYMDOCK_PROBLEMS_DIR", "problems"), "matunaga_four_link.yaml")
    p = symdock.load_problem(path)
    q = pickle.loads(pickle.dumps(p))
    assert isinstance(q, symdock.Problem)
    assert q.to_yaml() == p.to_yaml() and q.source == p.source and q.name == p.name
    assert symdock.workspace(q) == symdock.workspace(p)
    assert symdock.plan(q).duration == symdock.plan(p).duration


# The exception classes: their names, codes and hierarchy are a contract (docs/python.md "Errors").
ERROR_CLASSES = {"InternalError": 1, "UsageError": 2, "ProblemError": 3, "OutputError": 4, "SolverError": 11,
                 "CorruptError": 12, "LimitsError": 13, "ReplayError": 14, "InterruptedError": 15, "ResumeError": 16,
                 "BudgetError": 17}


def test_the_error_classes_are_the_core_tables():
    """symdock builds its Error subclasses from the core's table of exit codes (problems/errors.hpp
    SYMDOCK_EXIT_CODES): the names, codes and hierarchy of the contract, in __all__, picklable."""
    import pickle
    table = symdock._core._exit_codes()
    assert [row[0] for row in table] == list(range(len(table)))
    assert {row[2]: row[0] for row in table if row[2]} == ERROR_CLASSES
    for name, code in ERROR_CLASSES.items():
        cls = getattr(symdock, name)
        assert cls.__bases__ == (symdock.Error,) and cls.__module__ == "symdock" and cls.__name__ == name
        assert cls.exit_code == code and name in symdock.__all__ and cls.__doc__
        assert symdock._error_class(code) is cls
        e = pickle.loads(pickle.dumps(cls("a message", code)))
        assert type(e) is cls and str(e) == "a message" and e.exit_code == code
    assert symdock._error_class(8) is symdock.Error  # no_path: a status, not an exception of its own
    assert symdock.ProblemError.file is None and symdock.ReplayError.report is None
    assert symdock.InterruptedError.summary is None


def test_the_type_checkers_see_the_error_classes():
    """__init__.py declares the classes it builds for type checkers (an `if TYPE_CHECKING:` block): exactly the
    table's, each a subclass of Error."""
    with open(os.path.join(PACKAGE, "__init__.py"), encoding="utf-8") as f:
        tree = ast.parse(f.read())
    blocks = [n for n in tree.body if isinstance(n, ast.If) and ast.unparse(n.test) == "TYPE_CHECKING"]
    assert len(blocks) == 1
    declared = {n.name: [ast.unparse(b) for b in n.bases] for n in blocks[0].body if isinstance(n, ast.ClassDef)}
    assert declared == {name: ["Error"] for name in ERROR_CLASSES}


def _markdown_table(text, header):
    """The rows (lists of cell texts) of the markdown table whose header line starts with `header`."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def test_the_documented_exit_codes_are_the_core_tables():
    """docs/exit-codes.md's table of codes, its table of Python exceptions and docs/python.md's are the core's
    table (the CLI's codes and Python's classes come from it)."""
    table = symdock._core._exit_codes()
    with open(os.path.join(ROOT, "docs", "exit-codes.md"), encoding="utf-8") as f:
        codes_md = f.read()
    assert [int(r[0]) for r in _markdown_table(codes_md, "| exit code |")] == [row[0] for row in table]
    classes = {row[2]: row[0] for row in table if row[2]}
    for text, header in ((codes_md, "| exception |"), (open(os.path.join(ROOT, "docs", "python.md"), encoding="utf-8").read(),
                                                      "| exception |")):
        rows = _markdown_table(text, header)
        documented = {}
        for r in rows:
            name = r[0].strip("`").removeprefix("symdock.")
            if name != "Error":
                documented[name] = int(re.match(r"\d+", r[1]).group())
        assert documented == classes


def test_the_cli_help_lists_the_core_exit_codes():
    """`symdock --help` ends with the core's table of exit codes, the one Python builds its classes from."""
    out = subprocess.run([BINARY, "--help"], capture_output=True, text=True, check=True).stdout
    listed = out[out.index("Exit codes (docs/exit-codes.md):"):].splitlines()[1:]
    assert listed == [f"  {code:>2}  {name}: {description}" for code, name, _, description in symdock._core._exit_codes()]
