// Allocation and the pose layout's size: the part of the C ABI that both wasm modules (the
// production one and the evaluation one) export, so the JS side manages either alike.
#include <cstdint>
#include <cstdlib>

#include "lambdatwist/pose.hpp"
#include "wasm_abi.hpp"

LT_EXPORT void* lt_alloc(std::uint32_t bytes) { return std::malloc(bytes); }
LT_EXPORT void lt_free(void* p) { std::free(p); }

LT_EXPORT std::int32_t lt_pose_doubles() { return lambdatwist::kPoseDoubles; }
