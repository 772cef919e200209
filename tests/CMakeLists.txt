# Tests. Conventions:
#  - tests/test_<header>.cpp: one GoogleTest program per header-library module, linked with the
#    header library only (registered automatically below).
#  - tests/<area>/CMakeLists.txt: tests that need the support library (io, server, sensors, e2e, ...).
#  - tests/bench/bench_*.cpp: Google Benchmark programs (not run by ctest).
#  - tests/fuzz/fuzz_*.cpp: libFuzzer entry points; with gcc they are linked with a corpus driver and
#    run over tests/fuzz/corpus/<name>/ as ordinary tests.
#  - Data tests read the recordings from $IMUPOSE_DATA_ROOT (set below from the CMake cache variable) and
#    GTEST_SKIP() with the reason when it is absent; they carry the ctest label "data".
find_package(GTest REQUIRED)
include(GoogleTest)

# One variable only: gtest_discover_tests (CMake 3.25) passes just the first element of a list-valued
# ENVIRONMENT property on; source and binary folders reach the tests as compile definitions instead.
set(IMUPOSE_TEST_ENV "IMUPOSE_DATA_ROOT=${IMUPOSE_DATA_ROOT}")

# imupose_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS <one label>])
function(imupose_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE imupose::imupose GTest::gtest GTest::gmock GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE IMUPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            IMUPOSE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  imupose_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "${IMUPOSE_TEST_ENV}" LABELS "${ARG_LABELS}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB unit_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(src IN LISTS unit_tests)
  get_filename_component(name "${src}" NAME_WE)
  imupose_add_gtest(${name} SOURCES "${src}" LABELS unit)
endforeach()

imupose_add_subdirectories()
