# The libFuzzer harnesses (LAMBDATWIST_BUILD_FUZZERS, clang only), built in the sanitizer tree of
# CMakePresets.json ("sanitize": clang, ASan + UBSan, and -fsanitize=fuzzer-no-link everywhere so
# the library's objects carry libFuzzer's coverage): the same objects serve the GoogleTest suite
# under the sanitizers and the harnesses, compiled once. tests/fuzz/run.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LAMBDATWIST_BUILD_FUZZERS needs clang (libFuzzer); use cmake --preset sanitize")
endif()
# A harness a file tests/fuzz/fuzz_<name>.cpp: the one list (run.sh and npm test read it too).
file(GLOB harness_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${harness_sources})
  get_filename_component(stem ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" harness ${stem})
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE lambdatwist_eval)
  target_include_directories(fuzz_${harness} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  # The library's floating-point flags and Eigen setting, so that bit-identity checks hold.
  target_compile_options(fuzz_${harness} PRIVATE ${LAMBDATWIST_FP_FLAGS} -Wno-psabi)
  target_compile_definitions(fuzz_${harness} PRIVATE EIGEN_DONT_VECTORIZE)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
# The batch harness calls the wasm module's C ABI (lt_p3p_batch), compiled natively.
target_sources(fuzz_batch PRIVATE ${PROJECT_SOURCE_DIR}/wasm/lambdatwist_wasm.cpp)
# The tracker harness calls the wasm module's tracker C ABI, compiled natively.
target_sources(fuzz_tracker PRIVATE ${PROJECT_SOURCE_DIR}/wasm/tracker_wasm.cpp)
target_include_directories(fuzz_tracker PRIVATE ${PROJECT_SOURCE_DIR}/wasm)
