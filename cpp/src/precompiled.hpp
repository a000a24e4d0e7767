// The headers that every compile parses, precompiled: by wasm/build.mjs once per flag set (clang
// -include-pch), by cpp/CMakeLists.txt once per target (target_precompile_headers): parsing
// Eigen is most of a compile's time (docs/benchmarks.md, "Build: measurements"). The objects come
// out the same bytes with it as without; a source still includes what it uses (the consumer test
// builds without it).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
