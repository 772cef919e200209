# Tests mirror the code: the test of a header lives at tests/<its include path's folder>/test_<file>.cpp
# (imupose/learn/estimator.hpp -> tests/imupose/learn/test_estimator.cpp; io/csv_table.hpp ->
# tests/io/test_csv_table.cpp). data_*.cpp tests read the real recordings in $IMUPOSE_DATA_ROOT
# (label "data"; they GTEST_SKIP() with the reason when it is absent). Shared test code is in support/
# (include "support/<file>.hpp"), the fake hidapi in fakes/; e2e/ runs processes, bench/ and fuzz/
# hold the benchmarks and fuzz targets, peer/ the scikit-learn / libsvm reference scripts.
find_package(GTest REQUIRED)
include(GoogleTest)

# One variable only: gtest_discover_tests (CMake 3.25) passes just the first element of a list-valued
# ENVIRONMENT property on; source and binary folders reach the tests as compile definitions instead.
set(IMUPOSE_TEST_ENV "IMUPOSE_DATA_ROOT=${IMUPOSE_DATA_ROOT}")

# Bounds of the tests' waits (hang guards, tool deadlines, ctest TIMEOUTs) are sized for native speed;
# under user-mode emulation every program runs many times slower, so a cross build with an emulator
# scales them (support/time_scale.hpp; IMUPOSE_TEST_TIME_SCALE in the environment overrides the
# compiled default at run time). An integer, as ctest timeouts are computed from it.
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(imupose_default_time_scale 10)
else()
  set(imupose_default_time_scale 1)
endif()
set(IMUPOSE_TEST_TIME_SCALE ${imupose_default_time_scale} CACHE STRING
    "Factor for the tests' wait bounds and ctest timeouts (10 under emulation, else 1)")
if(NOT IMUPOSE_TEST_TIME_SCALE MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "IMUPOSE_TEST_TIME_SCALE='${IMUPOSE_TEST_TIME_SCALE}': expected a positive integer")
endif()

# imupose_scaled_timeout(<out-var> <seconds>): a ctest TIMEOUT sized for native speed, scaled.
function(imupose_scaled_timeout out seconds)
  math(EXPR scaled "${seconds} * ${IMUPOSE_TEST_TIME_SCALE}")
  set(${out} ${scaled} PARENT_SCOPE)
endfunction()

# imupose_test_target(<target>): what every test program (and test-only executable) shares: the tests/
# include root, the source/binary folder definitions, warnings, and assert() on whatever the build
# type says (-UNDEBUG: a test build checks the library's preconditions).
function(imupose_test_target target)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(${target} PRIVATE IMUPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              IMUPOSE_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                              IMUPOSE_TEST_DEFAULT_TIME_SCALE=${IMUPOSE_TEST_TIME_SCALE}.0)
  target_compile_options(${target} PRIVATE -UNDEBUG)
  if(CMAKE_CROSSCOMPILING_EMULATOR)  # children of a test run through it too (support/emulator.hpp)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    target_compile_definitions(${target} PRIVATE IMUPOSE_TEST_EMULATOR="${emulator}")
  endif()
  imupose_set_warnings(${target})
endfunction()

# imupose_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS <one label>])
function(imupose_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE imupose::imupose GTest::gtest GTest::gmock GTest::gtest_main ${ARG_LIBS})
  imupose_test_target(${name})
  imupose_scaled_timeout(discovery_timeout 60)
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "${IMUPOSE_TEST_ENV}" LABELS "${ARG_LABELS}"
                       DISCOVERY_TIMEOUT ${discovery_timeout})
endfunction()

add_subdirectory(fakes)
add_subdirectory(imupose)
add_subdirectory(fuzz)
if(IMUPOSE_BUILD_APPS)
  add_subdirectory(io)
  add_subdirectory(cli)
  add_subdirectory(report)
  add_subdirectory(dataset)
  add_subdirectory(train)
  add_subdirectory(eval)
  add_subdirectory(sensors)
  add_subdirectory(server)
  add_subdirectory(viewer)
  add_subdirectory(apps)
  add_subdirectory(e2e)
endif()
if(IMUPOSE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(IMUPOSE_INSTALL)
  add_subdirectory(install)
endif()
add_subdirectory(lint)
