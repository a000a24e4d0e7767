find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(GNUInstallDirs)

# What both libraries get: the name lambdatwist::<export_name>, in this build and once installed;
# position-independent code (an app may link them into a shared library); their private headers
# included by their path below src/ (e.g. "math/vec3.hpp").
function(lambdatwist_library target export_name)
  add_library(lambdatwist::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endfunction()

# What an app links: the P3P solver and the robust estimator.
add_library(lambdatwist
  src/p3p/p3p.cpp
  src/p3p/p3p_batch.cpp
  src/pose.cpp
  src/planar/plane_pose.cpp
  src/planar/p4p.cpp
  src/planar/marker.cpp
  src/tracking/pose_filter.cpp
  src/tracking/marker_tracker.cpp
  src/robust/camera.cpp
  src/robust/pnp_problem.cpp
  src/robust/point_loops.cpp
  src/robust/robust_lm.cpp
  src/robust/ransac.cpp
  src/robust/pnp_status.cpp
  src/calibration/homography.cpp
  src/calibration/closed_form.cpp
  src/calibration/calib_fit.cpp
  src/calibration/calibration.cpp)
lambdatwist_library(lambdatwist lambdatwist)
target_compile_features(lambdatwist PUBLIC cxx_std_17)
target_include_directories(lambdatwist PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lambdatwist PUBLIC Eigen3::Eigen)

# The evaluation code, for the benchmark, the tools and the tests: the paper's datasets and
# scorer, the fourth-point generator, the PnP and square-marker scenarios and their scorers
# (include/lambdatwist/eval/). The same sources build the evaluation wasm module.
add_library(lambdatwist_eval
  src/eval/dataset.cpp
  src/eval/dataset_file.cpp
  src/eval/scoring.cpp
  src/eval/pnp_scenario.cpp
  src/eval/pnp_scoring.cpp
  src/eval/marker_scenario.cpp
  src/eval/track_scenario.cpp
  src/eval/calib_scenario.cpp
  src/eval/calib_oracle.cpp)
lambdatwist_library(lambdatwist_eval eval)
# The project root for wasm/abi.hpp: the ABI layouts that the eval encoders write.
target_include_directories(lambdatwist_eval PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(lambdatwist_eval PUBLIC lambdatwist)

# The wasm build's floating-point semantics: no fused multiply-add, so native and wasm round
# identically. -fno-math-errno and -fno-trapping-math only let sqrt and comparisons compile to
# single instructions and branchless selects; results are unchanged. Eigen unvectorised, as in
# the wasm build. For the libraries and the tools alike (the tools inline the solver's headers).
function(lambdatwist_fp_semantics target)
  target_compile_options(${target} PRIVATE ${LAMBDATWIST_FP_FLAGS})
  target_compile_definitions(${target} PRIVATE EIGEN_DONT_VECTORIZE)
endfunction()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  foreach(target lambdatwist lambdatwist_eval)
    lambdatwist_fp_semantics(${target})
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-psabi)
    if(LAMBDATWIST_NATIVE_ARCH)
      target_compile_options(${target} PRIVATE -march=native)
    endif()
  endforeach()
endif()

# Eigen parsed once per target instead of once per source (most of a compile's time; the
# objects are the same bytes): src/precompiled.hpp, the wasm build's list too.
# CMAKE_DISABLE_PRECOMPILE_HEADERS=ON turns it off.
target_precompile_headers(lambdatwist PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/precompiled.hpp)
target_precompile_headers(lambdatwist_eval REUSE_FROM lambdatwist)

if(LAMBDATWIST_BUILD_TOOLS)
  # track-run and calib-run call the wasm module's tracker and calibration C ABIs, compiled
  # natively (wasm/tracker_wasm.cpp, wasm/calibration_wasm.cpp).
  add_executable(lambdatwist-native tools/lambdatwist_native.cpp tools/robust_command.cpp tools/pnp_bench.cpp
    tools/marker_bench.cpp tools/track_bench.cpp tools/calib_bench.cpp ${PROJECT_SOURCE_DIR}/wasm/tracker_wasm.cpp
    ${PROJECT_SOURCE_DIR}/wasm/calibration_wasm.cpp)
  target_link_libraries(lambdatwist-native PRIVATE lambdatwist_eval)
  target_include_directories(lambdatwist-native PRIVATE ${PROJECT_SOURCE_DIR}/wasm)
  # Built as the library is (unvectorised Eigen, the same floating-point flags), so that the
  # tool's figures are the library's; the peer tool, built the same way, reuses this target's
  # precompiled header (the library's is built for -fPIC).
  lambdatwist_fp_semantics(lambdatwist-native)
  target_precompile_headers(lambdatwist-native PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/precompiled.hpp)
endif()

# lambdatwist-peers: PoseLib's P3P (Ding et al., BSD) beside lambdatwist::p3p, for measurement
# only. Compiled from a PoseLib source tree (POSELIB_DIR, a CMake or environment variable; by
# default a tree beside the checkout where one is present) into this tool alone: never into the
# library, and never installed. PoseLib gets the library's flags. Without one the bench's row
# says how to add it.
if(DEFINED ENV{POSELIB_DIR})
  set(POSELIB_DIR "$ENV{POSELIB_DIR}" CACHE PATH "PoseLib source tree for lambdatwist-peers" FORCE)
endif()
set(POSELIB_DIR "${PROJECT_SOURCE_DIR}/../shared/peers/poselib" CACHE PATH "PoseLib source tree for lambdatwist-peers")
if(LAMBDATWIST_BUILD_TOOLS AND LAMBDATWIST_BUILD_PEERS AND EXISTS "${POSELIB_DIR}/PoseLib/solvers/p3p.cc")
  add_executable(lambdatwist-peers tools/peers/lambdatwist_peers.cpp
    "${POSELIB_DIR}/PoseLib/solvers/p3p.cc" "${POSELIB_DIR}/PoseLib/misc/univariate.cc")
  target_include_directories(lambdatwist-peers PRIVATE "${POSELIB_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/tools")
  target_link_libraries(lambdatwist-peers PRIVATE lambdatwist_eval)
  lambdatwist_fp_semantics(lambdatwist-peers)
  target_precompile_headers(lambdatwist-peers REUSE_FROM lambdatwist-native)
  message(STATUS "lambdatwist-peers: PoseLib from ${POSELIB_DIR}")
elseif(LAMBDATWIST_BUILD_TOOLS AND LAMBDATWIST_BUILD_PEERS)
  message(STATUS "lambdatwist-peers not built: no PoseLib at POSELIB_DIR=${POSELIB_DIR}")
endif()

# What `npm run bench` needs built (the native rows): the tool, and the peer tool where built.
if(LAMBDATWIST_BUILD_TOOLS)
  add_custom_target(lambdatwist-bench-tools DEPENDS lambdatwist-native)
  if(TARGET lambdatwist-peers)
    add_dependencies(lambdatwist-bench-tools lambdatwist-peers)
  endif()
endif()

# Installed package: find_package(lambdatwist) then link lambdatwist::lambdatwist (and
# lambdatwist::eval for the datasets and scorers).
include(CMakePackageConfigHelpers)
install(TARGETS lambdatwist lambdatwist_eval EXPORT lambdatwistTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lambdatwist DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(LAMBDATWIST_BUILD_TOOLS)
  install(TARGETS lambdatwist-native RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT lambdatwistTargets NAMESPACE lambdatwist::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lambdatwist)
configure_package_config_file(cmake/lambdatwistConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lambdatwistConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lambdatwist)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lambdatwistConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lambdatwistConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/lambdatwistConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lambdatwist)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/licenses/lambdatwist)
