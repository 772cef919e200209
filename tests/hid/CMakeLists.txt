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
