#!/usr/bin/env bash
# The CMake package as another project uses it: (1) add_subdirectory, (2) install + find_package.
# Usage: consumer_test.sh SOURCE_DIR WORK_DIR BUILD_DIR (BUILD_DIR: the built tree to install)
set -euo pipefail
src="$1"
work="$2"
build="$3"
rm -rf "$work"
mkdir -p "$work"
here=$(cd "$(dirname "$0")" && pwd)
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)

# (1) add_subdirectory, in a parent project that sets no build type: the library must leave it
# unset (no -O flags: this copy of the library also builds fastest that way). Without the
# precompiled Eigen headers, so that every source of the library the consumer links is seen to
# include what it uses (the consumer target alone: the evaluation library is not built here).
cmake -S "$here" -B "$work/sub" "${gen[@]}" -DLAMBDATWIST_SOURCE_DIR="$src" -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON >/dev/null
grep -rq cmake_pch "$work/sub/build.ninja" "$work/sub/Makefile" 2>/dev/null && { echo "precompiled headers were not turned off"; exit 1; }
grep -q '^CMAKE_BUILD_TYPE:STRING=$' "$work/sub/CMakeCache.txt" || { echo "add_subdirectory set the parent's build type"; exit 1; }
cmake --build "$work/sub" --target consumer >/dev/null
"$work/sub/consumer" | grep -q "poses:"

# (2) install the tree ctest runs in (already built), then find_package from the prefix
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$here" -B "$work/pkg" "${gen[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/pkg" >/dev/null
"$work/pkg/consumer" | grep -q "poses:"
test -f "$work/prefix/share/licenses/lambdatwist/LICENSE"
test -f "$work/prefix/lib/cmake/lambdatwist/lambdatwistConfig.cmake"
echo "consumer test passed"
