find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(lambdatwist-tests
  test_building_blocks.cpp
  test_p3p.cpp
  test_dataset.cpp
  test_scoring.cpp
  test_p3p_batch.cpp
  test_pnp_scenario.cpp
  test_marker_scenario.cpp
  test_robust.cpp
  test_marker.cpp
  test_marker_tracker.cpp
  test_robust_fuzz_regressions.cpp
  test_p3p_fuzz_regressions.cpp
  test_abi.cpp
  test_calibration.cpp)
target_link_libraries(lambdatwist-tests PRIVATE lambdatwist_eval GTest::gtest_main)
# The tests reach the solver's internal steps (cpp/src) to check each against an independent one.
target_include_directories(lambdatwist-tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
# The fuzz harnesses' decoder and invariants (fuzz_input.hpp), for their regression tests.
target_include_directories(lambdatwist-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
# The ABI table's C++ side (wasm/abi.hpp), for test_abi.cpp.
target_include_directories(lambdatwist-tests PRIVATE ${PROJECT_SOURCE_DIR}/wasm)
target_compile_options(lambdatwist-tests PRIVATE ${LAMBDATWIST_FP_FLAGS} -Wno-psabi)
# e.g. -fno-sanitize=undefined from the sanitize preset (CMakePresets.json says why).
separate_arguments(lambdatwist_test_flags UNIX_COMMAND "${LAMBDATWIST_TEST_FLAGS}")
target_compile_options(lambdatwist-tests PRIVATE ${lambdatwist_test_flags})
# The headers every test file parses, parsed once (each file's own templates still cost the most).
target_precompile_headers(lambdatwist-tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <Eigen/Geometry> <random> <vector>)
gtest_discover_tests(lambdatwist-tests DISCOVERY_TIMEOUT 60)

# The core's camera model on the command line, for tests/node/distortion.test.ts.
add_executable(lambdatwist-camera-probe camera_probe.cpp)
target_link_libraries(lambdatwist-camera-probe PRIVATE lambdatwist)
target_compile_options(lambdatwist-camera-probe PRIVATE ${LAMBDATWIST_FP_FLAGS})

# The native tool end to end, and the CMake package as another project would use it.
add_test(NAME native_tool
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_test.sh $<TARGET_FILE:lambdatwist-native>)
# lambdatwist-peers (built where a PoseLib tree is found, cpp/CMakeLists.txt).
if(TARGET lambdatwist-peers)
  add_test(NAME peers_tool COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/peers_test.sh $<TARGET_FILE:lambdatwist-peers>)
endif()
add_test(NAME cmake_package_consumers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/consumer-work ${PROJECT_BINARY_DIR})

# The batch tests again with the SSE2 loop forced (LAMBDATWIST_FORCE_SSE2=1): on an AVX2 host
# the default run covers only the AVX2 loop. The ISA check proves the variable reached them.
gtest_discover_tests(lambdatwist-tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "*BatchEqualsScalar.*:BatchSolver.*"
  TEST_PREFIX "force_sse2."
  PROPERTIES ENVIRONMENT "LAMBDATWIST_FORCE_SSE2=1")
add_test(NAME force_sse2_reaches_the_batch_solver
  COMMAND lambdatwist-tests --gtest_filter=BatchSolver.IsaFollowsTheCpuAndLAMBDATWIST_FORCE_SSE2)
set_tests_properties(force_sse2_reaches_the_batch_solver PROPERTIES
  ENVIRONMENT "LAMBDATWIST_FORCE_SSE2=1" PASS_REGULAR_EXPRESSION "p3p_batch_isa: sse2")
