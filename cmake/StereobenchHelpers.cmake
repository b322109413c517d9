# Helpers shared by every folder: warnings, plugins and tests. Flags are target-scoped only.

# Warnings (and sanitizers when asked) for one target. STEREOBENCH_FUZZ (clang only, see
# tests/fuzz/CMakeLists.txt) implies the sanitizers and adds libFuzzer's coverage
# instrumentation, so that the libraries the fuzz targets link report their edges too.
function(stereobench_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  # plugins/common/simd.h: without the x86 kernels, the portable code runs on x86 too.
  if(NOT STEREOBENCH_SIMD)
    target_compile_definitions(${target} PRIVATE STEREOBENCH_NO_SIMD=1)
  endif()
  if(STEREOBENCH_SANITIZE OR STEREOBENCH_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    # gcc's stage (.ci/sanitize.sh) leaves out UBSan's alignment check: on Eigen's code it makes
    # the instrumented compile half again as long (ekf.cc: 107 s of CPU with it, 69 s without),
    # for a check whose target, byte buffers read as wider types, is the parsers', which the fuzz
    # stage (clang, STEREOBENCH_FUZZ) runs with every UBSan check, alignment included.
    if(STEREOBENCH_SANITIZE AND NOT STEREOBENCH_FUZZ)
      target_compile_options(${target} PRIVATE -fno-sanitize=alignment)
    endif()
    # Under ASan, Eigen stops trusting malloc's 16-byte alignment and stores an offset before
    # each block (handmade_aligned_malloc), while the prebuilt PCL, Ceres and OpenCV use plain
    # malloc: a vector grown in our code but allocated in PCL's would be freed the wrong way.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
  if(STEREOBENCH_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# Plugins: stereobench_add_plugin() of cmake/StereobenchPlugin.cmake, the function installed for
# plugins built outside the tree; here with the tree's warnings and sanitizers, and the
# header-only helpers shared by plugins (plugins/common/), compiled into each one.
function(stereobench_tree_plugin_defaults target)
  stereobench_target_defaults(${target})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()
# Under clang's sanitizers the ASan/UBSan runtime is linked into executables only, so a plugin
# leaves those symbols to the host (gcc links libasan.so into the plugin instead).
if((STEREOBENCH_SANITIZE OR STEREOBENCH_FUZZ) AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(STEREOBENCH_PLUGIN_ALLOW_UNDEFINED ON)
endif()
include(${CMAKE_CURRENT_LIST_DIR}/StereobenchPlugin.cmake)

# stereobench_add_test(NAME SOURCES a.cc ... [LIBS libs] [TEST_PROPERTIES prop value ...])
# One GoogleTest executable, its cases registered with ctest one by one.
function(stereobench_add_test name)
  # TEST_PROPERTIES: more ctest properties of every test of the executable (RUN_SERIAL TRUE, ...).
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;TEST_PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  stereobench_target_defaults(${name})
  # Header-only helpers shared by tests (tests/common/), included as "tests/common/...".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "STEREOBENCH_BUILD_DIR=${CMAKE_BINARY_DIR}" ${ARG_TEST_PROPERTIES}
    TEST_PREFIX "${name}.")
endfunction()
