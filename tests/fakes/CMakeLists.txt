# Fakes of device libraries for tests without hardware.
# imupose_fake_hidapi: the hidapi C API over scripted devices (fake_hidapi.hpp), plus the HID
# descriptor builder and HID Sensor descriptors (header-only, same include directory).
find_path(IMUPOSE_HIDAPI_INCLUDE_DIR hidapi.h PATH_SUFFIXES hidapi)
if(NOT IMUPOSE_HIDAPI_INCLUDE_DIR)
  message(STATUS "tests/fakes: hidapi.h not found; fake hidapi not built")
  return()
endif()
add_library(imupose_fake_hidapi STATIC fake_hidapi.cpp)
target_include_directories(imupose_fake_hidapi PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${IMUPOSE_HIDAPI_INCLUDE_DIR}")
target_link_libraries(imupose_fake_hidapi PUBLIC Threads::Threads)
imupose_set_warnings(imupose_fake_hidapi)
