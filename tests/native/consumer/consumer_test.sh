#!/usr/bin/env bash
# The CMake package as another project uses it: (1) add_subdirectory, (2) install + find_package.
set -euo pipefail
src="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
here=$(cd "$(dirname "$0")" && pwd)
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)

# (1) add_subdirectory
cmake -S "$here" -B "$work/sub" "${gen[@]}" -DLAMBDATWIST_SOURCE_DIR="$src" >/dev/null
cmake --build "$work/sub" >/dev/null
"$work/sub/consumer" | grep -q "poses:"

# (2) install, then find_package from the prefix
cmake -S "$src" -B "$work/lib" "${gen[@]}" -DLAMBDATWIST_BUILD_TESTS=OFF -DLAMBDATWIST_BUILD_TOOLS=OFF >/dev/null
cmake --build "$work/lib" >/dev/null
cmake --install "$work/lib" --prefix "$work/prefix" >/dev/null
cmake -S "$here" -B "$work/pkg" "${gen[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/pkg" >/dev/null
"$work/pkg/consumer" | grep -q "poses:"
test -f "$work/prefix/share/licenses/lambdatwist/LICENSE"
echo "consumer test passed"
