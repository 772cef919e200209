# Fakes of device libraries for tests without hardware.
# imupose_fake_hidapi: the hidapi C API over scripted devices (fakes/fake_hidapi.hpp). The HID
# descriptor builder (fakes/hid_descriptor_builder.hpp) is header-only.
find_path(IMUPOSE_HIDAPI_INCLUDE_DIR hidapi.h PATH_SUFFIXES hidapi REQUIRED)
add_library(imupose_fake_hidapi STATIC fake_hidapi.cpp)
target_include_directories(imupose_fake_hidapi PUBLIC "${PROJECT_SOURCE_DIR}/tests" "${IMUPOSE_HIDAPI_INCLUDE_DIR}")
target_link_libraries(imupose_fake_hidapi PUBLIC Threads::Threads)
imupose_set_warnings(imupose_fake_hidapi)
# The same fake as a shared library to preload in place of libhidapi-hidraw into the production
# binaries (which link hidapi dynamically): the end-to-end tests run the shipped poseserver on it.
add_library(imupose_fake_hidapi_preload SHARED fake_hidapi.cpp)
target_include_directories(imupose_fake_hidapi_preload PRIVATE "${PROJECT_SOURCE_DIR}/tests" "${IMUPOSE_HIDAPI_INCLUDE_DIR}")
target_link_libraries(imupose_fake_hidapi_preload PRIVATE Threads::Threads)
imupose_set_warnings(imupose_fake_hidapi_preload)
