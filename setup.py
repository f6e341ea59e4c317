"""Builds the symdock wheel (metadata: pyproject.toml; docs/python.md#install).

The extension symdock._core is the CMake target symdock_python, built by the project's own CMake build and
copied into the wheel next to the pure-Python package python/symdock (with its py.typed and .pyi stubs), with
the run-time modules (MODULES) beside it.
The version is project(symdock VERSION ...) of CMakeLists.txt, read here at build time.

Environment:
  SYMDOCK_CMAKE_BUILD_DIR  a CMake build directory to use: an existing configured one (e.g. build, after
                           scripts/build) is only built (target symdock_python), not reconfigured; a missing
                           or empty one is configured first. Default: <build base>/temp.<platform>-<python>/cmake,
                           configured once (-G Ninja -DCMAKE_BUILD_TYPE=Release, without the tests and benchmarks).
  SYMDOCK_PY_BUILD_BASE    where setuptools puts its intermediate files and the .egg-info (default
                           build/python-package).
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
# The run-time modules the wheel carries beside symdock._core (docs/architecture.md "The run-time modules").
MODULES = ("libsymdock_ompl.so", "libsymdock_ipopt.so", "libsymdock_hdf5.so")


def project_version():
    """The VERSION of project(symdock ...) in the top-level CMakeLists.txt: the one version number."""
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    m = re.search(r"^\s*project\s*\(\s*symdock\b[^)]*?\bVERSION\s+([0-9]+(?:\.[0-9]+)*)", text, re.M | re.S)
    if not m:
        sys.exit(f"setup.py: no project(symdock VERSION x.y.z) in {ROOT / 'CMakeLists.txt'}")
    return m.group(1)


def run(cmd):
    print("setup.py:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


class CMakeBuildExt(build_ext):
    """build_ext for symdock._core: the CMake build of target symdock_python, then a copy of its _core*.so."""

    def build_extension(self, ext):
        env_dir = os.environ.get("SYMDOCK_CMAKE_BUILD_DIR")
        build_dir = Path(env_dir or Path(self.build_temp) / "cmake").resolve()
        if not (build_dir / "CMakeCache.txt").exists():
            configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                         "-DSYMDOCK_BUILD_TESTS=OFF", "-DSYMDOCK_BUILD_BENCHMARKS=OFF",
                         f"-DPython_EXECUTABLE={sys.executable}"]
            if shutil.which("ninja"):
                configure[1:1] = ["-G", "Ninja"]
            run(configure)
        try:
            run(["cmake", "--build", str(build_dir), "--target", "symdock_python"])
        except subprocess.CalledProcessError:
            sys.exit(f"setup.py: the CMake build of symdock_python in {build_dir} failed (the Python module needs "
                     "Debian's pybind11-dev, python3-dev and python3-numpy: scripts/setup installs them)")
        package = build_dir / "python" / "symdock"
        built = package / ("_core" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.is_file():
            found = ", ".join(p.name for p in sorted(package.glob("_core*"))) or "nothing"
            sys.exit(f"setup.py: {built} was not built ({package} has {found}): {build_dir} is configured for "
                     f"another Python than {sys.executable}; unset SYMDOCK_CMAKE_BUILD_DIR (a fresh build) or "
                     f"configure it with -DPython_EXECUTABLE={sys.executable}")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, dest)
        print(f"setup.py: copied {built} to {dest}", flush=True)
        # The run-time modules (OMPL, Ipopt, HDF5), which _core loads from its own folder on first use
        # (docs/architecture.md "The run-time modules"); the CMake target symdock_python puts them there.
        for name in MODULES:
            module = package / name
            if not module.is_file():
                sys.exit(f"setup.py: {module} was not built with symdock_python")
            shutil.copy2(module, dest.parent / module.name)
            print(f"setup.py: copied {module} to {dest.parent}", flush=True)


build_base = os.environ.get("SYMDOCK_PY_BUILD_BASE") or os.path.join("build", "python-package")
os.makedirs(build_base, exist_ok=True)  # egg_info wants its egg_base to exist

# The package layout is here rather than in pyproject.toml's [tool.setuptools] (beta in Debian 12's setuptools 66).
setup(
    version=project_version(),
    packages=["symdock"],
    package_dir={"": "python"},
    package_data={"symdock": ["py.typed", "*.pyi"]},
    include_package_data=False,
    ext_modules=[Extension("symdock._core", sources=[])],
    cmdclass={"build_ext": CMakeBuildExt},
    options={"build": {"build_base": build_base}, "egg_info": {"egg_base": build_base}},
)
