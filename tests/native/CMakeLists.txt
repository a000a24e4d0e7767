find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(lambdatwist-tests
  test_building_blocks.cpp
  test_p3p.cpp
  test_dataset.cpp
  test_scoring.cpp
  test_p3p_batch.cpp
  test_pnp_scenario.cpp
  test_robust.cpp
  test_robust_fuzz_regressions.cpp)
target_link_libraries(lambdatwist-tests PRIVATE lambdatwist GTest::gtest_main)
# The tests reach the solver's internal steps (cpp/src) to check each against an independent one.
target_include_directories(lambdatwist-tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
target_compile_options(lambdatwist-tests PRIVATE ${LAMBDATWIST_FP_FLAGS} -Wno-psabi)
gtest_discover_tests(lambdatwist-tests DISCOVERY_TIMEOUT 60)

# The native tool end to end, and the CMake package as another project would use it.
add_test(NAME native_tool
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_test.sh $<TARGET_FILE:lambdatwist-native>)
# lambdatwist-peers (built where a PoseLib tree is found, cpp/CMakeLists.txt).
if(TARGET lambdatwist-peers)
  add_test(NAME peers_tool COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/peers_test.sh $<TARGET_FILE:lambdatwist-peers>)
endif()
add_test(NAME cmake_package_consumers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
