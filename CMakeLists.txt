cmake_minimum_required(VERSION 3.18)
project(imupose VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Full-body pose from a few wearable orientation sensors (GP regression + SVM)")

# Master-project options (spdlog style): a consumer that add_subdirectory()s us gets only the library.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(IMUPOSE_MASTER_PROJECT ON)
else()
  set(IMUPOSE_MASTER_PROJECT OFF)
endif()
option(IMUPOSE_BUILD_APPS "Build the support library and the tools (needs OpenCV core, LCM, hidapi, libserialport)" ${IMUPOSE_MASTER_PROJECT})
option(IMUPOSE_BUILD_TESTS "Build the unit, integration and end-to-end tests" ${IMUPOSE_MASTER_PROJECT})
option(IMUPOSE_BUILD_BENCHMARKS "Build the Google Benchmark programs (scripts/test turns this on)" OFF)
option(IMUPOSE_INSTALL "Generate the install rules (header library, CMake package config, tools, data)" ${IMUPOSE_MASTER_PROJECT})
option(IMUPOSE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(IMUPOSE_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(IMUPOSE_NATIVE "Build the tools, tests and benchmarks for this machine's CPU (-march=native; e.g. AVX2 makes\
 Eigen's exp vectorise). The installed header library carries no such flag" OFF)
set(IMUPOSE_DATA_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Root of the motion-capture recordings used by data tests (tests skip when absent)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ImuposeWarnings)
include(ImuposeSupportLibrary)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# ---- the header library: Eigen (and the C++ standard library's threads) only ----
add_library(imupose INTERFACE)
add_library(imupose::imupose ALIAS imupose)
target_include_directories(imupose INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(imupose INTERFACE Eigen3::Eigen Threads::Threads)
target_compile_features(imupose INTERFACE cxx_std_17)

if(IMUPOSE_INSTALL)
  include(ImuposeInstall)
endif()

if(IMUPOSE_BUILD_APPS)
  # Dependencies of the support library (src/) and the tools: never of the header library.
  find_package(OpenCVCore REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(LCM REQUIRED)
  find_package(Hidapi REQUIRED)
  find_package(Libserialport REQUIRED)
  find_package(CppHttplib REQUIRED)
  add_subdirectory(lcmtypes)
  add_subdirectory(src)
  add_subdirectory(apps)
endif()

if(IMUPOSE_INSTALL AND IMUPOSE_BUILD_APPS)
  include(ImuposePackaging)
endif()

if(IMUPOSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
