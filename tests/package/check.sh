#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, then configures, builds and runs tests/package on
# the Table 1 problem.
set -euo pipefail
build_dir=$1; source_dir=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/tests/package" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
mkdir "$work/scratch"
"$work/build/consumer" "$source_dir/problems/matunaga_four_link.yaml" "$work/scratch"
# The C++ example against the same installed tree.
cmake -S "$source_dir/examples/cpp" -B "$work/example" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/example" >/dev/null
"$work/example/plan_export_campaign" "$source_dir/problems/matunaga_four_link.yaml" "$work/scratch"
# The installed Python module, when it was built.
py="$work/prefix/lib/python3/dist-packages"
if [ -d "$py/symdock" ]; then
  PYTHONPATH="$py" /usr/bin/python3 -c "import symdock; p = symdock.load_problem('$source_dir/problems/matunaga_four_link.yaml'); print('python:', p.name, symdock.plan(p).status)"
fi
