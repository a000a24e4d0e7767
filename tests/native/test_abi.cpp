// The C++ side of the ABI's one table (wasm/abi.json, through the generated wasm/abi.hpp): the
// status enums' values are checked by abi.hpp's static_asserts when this compiles; here their
// names, against the core's to_string, and the layouts against the public constants.
#include <gtest/gtest.h>

#include <string>

#include "abi.hpp"
#include "lambdatwist/eval/marker_scenario.hpp"

using namespace lambdatwist;

TEST(Abi, StatusNamesAreTheCoresOwn) {
    for (int i = 0; i < c_abi::p3p_status_count; ++i)
        EXPECT_EQ(std::string(to_string(static_cast<P3PStatus>(i))), c_abi::p3p_status_names[i]) << i;
    for (int i = 0; i < c_abi::pnp_status_count; ++i)
        EXPECT_EQ(std::string(to_string(static_cast<PnPStatus>(i))), c_abi::pnp_status_names[i]) << i;
    // One past the table is no status of the core's.
    EXPECT_EQ(std::string(to_string(static_cast<P3PStatus>(c_abi::p3p_status_count))), "unknown");
    EXPECT_EQ(std::string(to_string(static_cast<PnPStatus>(c_abi::pnp_status_count))), "unknown");
}

TEST(Abi, LayoutsMatchThePublicConstants) {
    EXPECT_EQ(c_abi::pose::doubles, kPoseDoubles);
    EXPECT_EQ(c_abi::marker_trial::doubles, kMarkerTrialDoubles);
    EXPECT_EQ(c_abi::marker_result::doubles, kMarkerResultDoubles);
    EXPECT_EQ(c_abi::marker_pose::rms_error, kPoseDoubles);
}
