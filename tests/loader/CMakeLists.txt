# Loader tests: each refusal is produced by a plugin built only for these tests, in a folder of
# its own under tests/plugins/ so that a scan of that folder tests exactly one case.
set(case_root ${CMAKE_BINARY_DIR}/tests/plugins)
set(src ${CMAKE_CURRENT_SOURCE_DIR}/plugins)

function(loader_test_plugin target dir)
  stereobench_add_plugin(${target} NO_INSTALL OUTPUT_DIR ${case_root}/${dir} ${ARGN})
  list(APPEND loader_test_plugins ${target})
  set(loader_test_plugins ${loader_test_plugins} PARENT_SCOPE)
endfunction()

loader_test_plugin(sb_test_good good SOURCES ${src}/test_detector.cc DEFINES SB_TEST_NAME="test_good")
loader_test_plugin(sb_test_throws throws SOURCES ${src}/test_detector.cc
  DEFINES SB_TEST_NAME="test_throws" SB_TEST_THROWS)
loader_test_plugin(sb_test_unresolved unresolved ALLOW_UNDEFINED SOURCES ${src}/test_detector.cc
  DEFINES SB_TEST_NAME="test_unresolved" SB_TEST_UNRESOLVED)
loader_test_plugin(sb_test_dup_a duplicate SOURCES ${src}/test_detector.cc DEFINES SB_TEST_NAME="test_dup")
loader_test_plugin(sb_test_dup_b duplicate SOURCES ${src}/test_detector.cc DEFINES SB_TEST_NAME="test_dup")
loader_test_plugin(sb_test_fingerprint fingerprint SOURCES ${src}/test_detector.cc
  DEFINES SB_TEST_NAME="test_fingerprint" STEREOBENCH_BUILD_FINGERPRINT="clang 3.4 with eigen 3.2.0")
loader_test_plugin(sb_test_abi abi SOURCES ${src}/test_raw_info.cc DEFINES SB_TEST_ABI=99)
loader_test_plugin(sb_test_kind kind SOURCES ${src}/test_raw_info.cc DEFINES SB_TEST_KIND=42)
loader_test_plugin(sb_test_interface interface SOURCES ${src}/test_raw_info.cc DEFINES SB_TEST_INTERFACE=7)
loader_test_plugin(sb_test_abi_v1 abi_v1 SOURCES ${src}/test_raw_info.cc
  DEFINES SB_TEST_ABI=1 SB_TEST_ABI1_LAYOUT SB_TEST_INTERFACE=3)
loader_test_plugin(sb_test_abi_v1_size abi_v1_size SOURCES ${src}/test_raw_info.cc
  DEFINES SB_TEST_ABI=2 SB_TEST_ABI1_LAYOUT SB_TEST_INTERFACE=3)
loader_test_plugin(sb_test_validate validate SOURCES ${src}/test_detector.cc
  DEFINES SB_TEST_NAME="test_validate" SB_TEST_VALIDATE)
loader_test_plugin(sb_test_no_entry no_entry SOURCES ${src}/test_no_entry.cc)
loader_test_plugin(sb_test_constructor_no_entry constructor_no_entry
  SOURCES ${src}/test_constructor_no_entry.cc)
loader_test_plugin(sb_test_imports_entry imports_entry ALLOW_UNDEFINED
  SOURCES ${src}/test_imports_entry.cc)
# A file with a plugin's name that is not a shared library at all.
file(MAKE_DIRECTORY ${case_root}/not_elf)
file(WRITE ${case_root}/not_elf/libsb_test_not_elf.so "this is a text file, not an ELF object\n")

stereobench_add_test(loader_test SOURCES loader_test.cc LIBS stereobench::core)
add_dependencies(loader_test ${loader_test_plugins})
target_compile_definitions(loader_test PRIVATE SB_TEST_PLUGIN_ROOT="${case_root}"
  STEREOBENCH_PLUGIN_INSTALL_DIR_FOR_TESTS="${STEREOBENCH_PLUGIN_INSTALL_DIR}")
