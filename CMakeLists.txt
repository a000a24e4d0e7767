cmake_minimum_required(VERSION 3.16)
project(lambdatwist VERSION 0.1.0 DESCRIPTION "Lambda Twist P3P solver" LANGUAGES CXX)

option(LAMBDATWIST_BUILD_TOOLS "Build lambdatwist-native" ${PROJECT_IS_TOP_LEVEL})
option(LAMBDATWIST_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(LAMBDATWIST_NATIVE_ARCH "Compile with -march=native (not portable; may use FMA)" OFF)
option(LAMBDATWIST_BUILD_PEERS "Build lambdatwist-peers where a PoseLib tree is found (measurement only)" ON)
option(LAMBDATWIST_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; see CMakePresets.json)" OFF)
set(LAMBDATWIST_TEST_FLAGS "" CACHE STRING "Extra compile options for the GoogleTest program alone")

# Release unless told otherwise, when this is the top-level project (a parent project's build
# type is the parent's to choose).
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Shared by the library, the tool and the tests (see cpp/CMakeLists.txt for why).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(LAMBDATWIST_FP_FLAGS -ffp-contract=off -fno-math-errno -fno-trapping-math)
endif()

add_subdirectory(cpp)

if(LAMBDATWIST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/native)
endif()
if(LAMBDATWIST_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
