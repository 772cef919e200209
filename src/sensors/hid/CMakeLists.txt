# HID orientation input (HID Sensor devices and the imupose body hub), built twice from the same
# sources: imupose_hid links hidapi-hidraw; imupose_hid_fake (tests only) links the fake hidapi of
# tests/fakes and reads report descriptors from it instead of sysfs (IMUPOSE_HID_FAKE).
set(imupose_hid_sources hid_devices.cpp hid_source.cpp hid_source_factory.cpp)
imupose_add_support_library(hid SOURCES ${imupose_hid_sources} PUBLIC imupose::sensors Hidapi::Hidapi PRIVATE ${CMAKE_DL_LIBS})
if(IMUPOSE_BUILD_TESTS)
  imupose_add_support_library(hid_fake SOURCES ${imupose_hid_sources} PUBLIC imupose::sensors imupose_fake_hidapi)
  target_compile_definitions(imupose_hid_fake PRIVATE IMUPOSE_HID_FAKE)
endif()
