#!/usr/bin/env bash
# ctest python_wheel: the Python package as a user gets it. Builds the wheel offline from the source tree
# (python3 -m build --no-isolation --wheel, or pip wheel --no-build-isolation without python3-build), reusing
# the CMake build directory's symdock_python (SYMDOCK_CMAKE_BUILD_DIR), installs it into a fresh venv
# (--system-site-packages for Debian's numpy; --no-deps, --no-index), then imports symdock there from outside
# the source tree, plans the problem, and exports and verifies a plan in hdf5 (through the wheel's own HDF5
# module). Nothing is written into the source tree (setuptools works in a temporary directory). Exit 77
# (skipped) without python3-venv or a wheel builder.
# Usage: wheel.sh PYTHON SOURCE_DIR CMAKE_BUILD_DIR SYMDOCK_BINARY PROBLEM
set -euo pipefail
python=$1 src=$2 build=$3 binary=$4 problem=$5

skip() { echo "python_wheel: skipped: $*"; exit 77; }
# -I: a folder named build in the current directory would pass for the build package.
"$python" -I -c "import ensurepip, venv" 2>/dev/null || skip "no venv module with ensurepip (Debian: python3-venv)"
if "$python" -I -c "import build" 2>/dev/null; then
  builder=build
elif "$python" -m pip --version >/dev/null 2>&1; then
  builder=pip
else
  skip "neither python3-build nor python3-pip is installed"
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
export PIP_NO_INDEX=1 PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1  # offline, no version check
export SYMDOCK_CMAKE_BUILD_DIR=$build SYMDOCK_PY_BUILD_BASE=$tmp/setuptools
unset PYTHONPATH

# What a wheel build could leave in the source tree (only what was not there before is checked).
litter=()
for d in "$src/build/python-package" "$src/python/symdock.egg-info" "$src/symdock.egg-info" "$src/dist"; do
  [ -e "$d" ] || litter+=("$d")
done
start=$SECONDS
echo "python_wheel: building the wheel with $builder"
if [ "$builder" = build ]; then
  "$python" -m build --no-isolation --wheel --outdir "$tmp/dist" "$src" >"$tmp/build.log" 2>&1 ||
    { cat "$tmp/build.log"; exit 1; }
else
  "$python" -m pip wheel --no-build-isolation --no-deps --wheel-dir "$tmp/dist" "$src" >"$tmp/build.log" 2>&1 ||
    { cat "$tmp/build.log"; exit 1; }
fi
wheels=("$tmp"/dist/symdock-*.whl)
if [ ${#wheels[@]} -ne 1 ] || [ ! -f "${wheels[0]}" ]; then
  echo "python_wheel: no single wheel in $tmp/dist"; ls -l "$tmp/dist"; exit 1
fi
echo "python_wheel: built $(basename "${wheels[0]}") in $((SECONDS - start)) s"
for d in "${litter[@]}"; do
  [ -e "$d" ] && { echo "python_wheel: the wheel build wrote $d into the source tree"; exit 1; }
done

"$python" -m venv --system-site-packages "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --no-deps --no-build-isolation --quiet "${wheels[0]}"

# -I: neither PYTHONPATH, the user site nor the current directory; the import must come from the venv.
version=$("$binary" --version)
"$binary" plan "$problem" --out "$tmp/plan" >/dev/null 2>&1 || { echo "python_wheel: symdock plan --out failed"; exit 1; }
"$tmp/venv/bin/python" -I - "$tmp/venv" "$problem" "$version" "$tmp/plan" <<'EOF'
import importlib.metadata
import inspect
import os
import sys

import symdock

venv, problem, cli_version, plan_dir = sys.argv[1:]
package = os.path.dirname(symdock.__file__)
assert package.startswith(os.path.realpath(venv) + os.sep) or package.startswith(venv + os.sep), package
assert cli_version == "symdock " + symdock.__version__, (cli_version, symdock.__version__)
assert importlib.metadata.version("symdock") == symdock.__version__, importlib.metadata.version("symdock")
for f in ("py.typed", "_core.pyi", "__init__.py", "libsymdock_ompl.so", "libsymdock_ipopt.so", "libsymdock_hdf5.so"):
    assert os.path.isfile(os.path.join(package, f)), f"{f} is not in the installed package {package}"
assert list(inspect.signature(symdock.plan).parameters)[:4] == ["problem", "objective", "planner", "seed"]
r = symdock.plan(symdock.load_problem(problem), objective="time", seed=1)
assert r.status == "planned", r.status
# The hdf5 format through the wheel's own HDF5 module (docs/architecture.md "The HDF5 module").
e = symdock.export(plan_dir, "hdf5", out=os.path.join(plan_dir, "plan.h5"))
v = symdock.verify(e["file"], problem=problem)
assert v["status"] == "verified" and v["crc32"] == e["crc32"], (v["status"], v.get("crc32"), e["crc32"])
print(f"python_wheel: symdock {symdock.__version__} from {package}: {r.status}, T = {r.duration:.4f} s, "
      f"lower bound {r.lower_bound:.4f} s; hdf5 export {e['bytes']} bytes {v['status']}")
EOF
echo "python_wheel: passed in $((SECONDS - start)) s"
