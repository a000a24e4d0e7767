cmake_minimum_required(VERSION 3.16)
project(lambdatwist VERSION 0.1.0 DESCRIPTION "Lambda Twist P3P solver" LANGUAGES CXX)

option(LAMBDATWIST_BUILD_TOOLS "Build lambdatwist-native" ${PROJECT_IS_TOP_LEVEL})
option(LAMBDATWIST_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(LAMBDATWIST_NATIVE_ARCH "Compile with -march=native (not portable; may use FMA)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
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
