# HID orientation input (HID Sensor devices and the imupose body hub), built twice from the same
# sources: imupose_hid links hidapi-hidraw; imupose_hid_fake (tests only) links the fake hidapi of
# tests/fakes and reads report descriptors from it instead of sysfs (IMUPOSE_HID_FAKE).
set(imupose_hid_sources hid_devices.cpp hid_source.cpp)

add_library(imupose_hid STATIC ${imupose_hid_sources})
add_library(imupose::hid ALIAS imupose_hid)
target_include_directories(imupose_hid PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_hid PUBLIC imupose::imupose Hidapi::Hidapi)
imupose_set_warnings(imupose_hid)

if(IMUPOSE_BUILD_TESTS)
  add_library(imupose_hid_fake STATIC ${imupose_hid_sources})
  target_include_directories(imupose_hid_fake PUBLIC "${PROJECT_SOURCE_DIR}/src")
  target_compile_definitions(imupose_hid_fake PRIVATE IMUPOSE_HID_FAKE)
  # imupose_fake_hidapi is defined later (tests/fakes); CMake resolves the name at generate time.
  target_link_libraries(imupose_hid_fake PUBLIC imupose::imupose imupose_fake_hidapi)
  imupose_set_warnings(imupose_hid_fake)
endif()
