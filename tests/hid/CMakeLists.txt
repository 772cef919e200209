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
# The production library (real hidapi-hidraw): enumeration and error paths on whatever machine runs it.
if(TARGET imupose_hid)
  imupose_add_gtest(test_hid_real SOURCES test_hid_real.cpp LIBS imupose_hid LABELS unit)
endif()
# The daemon loop with HID inputs (in-process, memq://): needs poseserver's library and its fake estimator.
if(TARGET imupose_hid_fake AND TARGET imupose_server)
  imupose_add_gtest(test_hid_server SOURCES test_hid_server.cpp LIBS imupose_hid_fake imupose::server LABELS unit)
  target_include_directories(test_hid_server PRIVATE "${PROJECT_SOURCE_DIR}/tests/server")
endif()
# End to end across processes: poseserver's CLI + daemon linked with the fake hidapi and the fake
# estimator, driven by a scripted hub; the test subscribes over UDP multicast inside a private network
# namespace (unshare -rn), so it is registered with add_test, not discovered.
if(TARGET imupose_hid_fake AND TARGET imupose_server AND EXISTS "${PROJECT_SOURCE_DIR}/src/server/cli.hpp")
  add_executable(poseserver_hid_fake poseserver_hid_fake.cpp)
  target_link_libraries(poseserver_hid_fake PRIVATE imupose_hid_fake imupose::server)
  target_include_directories(poseserver_hid_fake PRIVATE "${PROJECT_SOURCE_DIR}/tests/server")
  imupose_set_warnings(poseserver_hid_fake)
  add_executable(test_hid_e2e test_hid_e2e.cpp)
  target_link_libraries(test_hid_e2e PRIVATE imupose::server GTest::gtest GTest::gtest_main)
  target_include_directories(test_hid_e2e PRIVATE "${PROJECT_SOURCE_DIR}/tests/server")
  target_compile_definitions(test_hid_e2e PRIVATE POSESERVER_HID_FAKE="$<TARGET_FILE:poseserver_hid_fake>")
  # The real-model case builds its model with the e2e tests' library-API trainer when it is present.
  if(EXISTS "${PROJECT_SOURCE_DIR}/tests/e2e/test_model.hpp")
    target_compile_definitions(test_hid_e2e PRIVATE IMUPOSE_HAVE_TEST_MODEL)
    target_include_directories(test_hid_e2e PRIVATE "${PROJECT_SOURCE_DIR}/tests/e2e")
  endif()
  add_dependencies(test_hid_e2e poseserver_hid_fake)
  imupose_set_warnings(test_hid_e2e)
  add_test(NAME test_hid_e2e
           COMMAND unshare -rn sh -c "ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec \"$0\""
                   $<TARGET_FILE:test_hid_e2e>)
  set_tests_properties(test_hid_e2e PROPERTIES LABELS "e2e" TIMEOUT 90)
endif()
