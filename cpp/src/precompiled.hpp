// The headers that every wasm compile parses, precompiled once per flag set by wasm/build.mjs
// (clang -include-pch): Eigen took ~2.2 s of each ~3 s compile. The objects come out the same
// bytes with it as without; a source still includes what it uses.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
