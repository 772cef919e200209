# HID input tests: descriptor parser and hub report (header library + the fakes' descriptor builder),
# and the HID source against the fake hidapi (imupose_hid_fake).
if(NOT TARGET imupose_fake_hidapi)
  return()
endif()
imupose_add_gtest(test_hid_descriptor SOURCES test_hid_descriptor.cpp LIBS imupose_fake_hidapi LABELS unit)
imupose_add_gtest(test_hub_report SOURCES test_hub_report.cpp LABELS unit)
if(TARGET imupose_hid_fake)
  imupose_add_gtest(test_hid_source SOURCES test_hid_source.cpp LIBS imupose_hid_fake LABELS unit)
endif()
# The daemon loop with HID inputs (in-process, memq://): needs poseserver's library and its fake estimator.
if(TARGET imupose_hid_fake AND TARGET imupose_server)
  imupose_add_gtest(test_hid_server SOURCES test_hid_server.cpp LIBS imupose_hid_fake imupose::server LABELS unit)
  target_include_directories(test_hid_server PRIVATE "${PROJECT_SOURCE_DIR}/tests/server")
endif()
