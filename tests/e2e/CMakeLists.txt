# End-to-end tests (label e2e): processes talking over ptys and UDP multicast, run inside a private
# network namespace through scripts/netns-run (LCM multicast must not leave the machine). In a cross
# build the test program runs under the build's emulator (CMAKE_CROSSCOMPILING_EMULATOR).

# poseserver's CLI and daemon with a fake estimator (no trained model needed).
add_executable(poseserver_fake fake_poseserver.cpp)
target_link_libraries(poseserver_fake PRIVATE imupose::server)
imupose_test_target(poseserver_fake)

add_executable(test_e2e_poseserver test_e2e_poseserver.cpp)
target_link_libraries(test_e2e_poseserver PRIVATE imupose::imupose imupose::server GTest::gtest GTest::gtest_main util)
imupose_test_target(test_e2e_poseserver)
add_dependencies(test_e2e_poseserver poseserver_fake poseserver posesub)
add_test(NAME e2e_poseserver
         COMMAND "${PROJECT_SOURCE_DIR}/scripts/netns-run" ${CMAKE_CROSSCOMPILING_EMULATOR}
                 "$<TARGET_FILE:test_e2e_poseserver>")
imupose_scaled_timeout(e2e_poseserver_timeout 300)
set_tests_properties(e2e_poseserver PROPERTIES LABELS "e2e" ENVIRONMENT "IMUPOSE_DATA_ROOT=${IMUPOSE_DATA_ROOT}"
                                               TIMEOUT ${e2e_poseserver_timeout})

# poseserver's CLI and daemon linked with the fake hidapi, driven by a scripted hub.
add_executable(poseserver_hid_fake poseserver_hid_fake.cpp)
target_link_libraries(poseserver_hid_fake PRIVATE imupose::hid_fake imupose::server)
imupose_test_target(poseserver_hid_fake)

# HID Sensor devices run through the production poseserver with the fake hidapi preloaded in place of
# libhidapi-hidraw, its poses checked against posepredict.
add_executable(test_e2e_hid test_e2e_hid.cpp)
target_link_libraries(test_e2e_hid PRIVATE imupose::server imupose::io GTest::gtest GTest::gtest_main)
target_compile_definitions(test_e2e_hid PRIVATE POSESERVER_HID_FAKE="$<TARGET_FILE:poseserver_hid_fake>"
                           POSESERVER="$<TARGET_FILE:poseserver>" POSEPREDICT="$<TARGET_FILE:posepredict>"
                           FAKE_HIDAPI_PRELOAD="$<TARGET_FILE:imupose_fake_hidapi_preload>")
imupose_test_target(test_e2e_hid)
add_dependencies(test_e2e_hid poseserver_hid_fake poseserver posepredict imupose_fake_hidapi_preload)
add_test(NAME e2e_hid COMMAND "${PROJECT_SOURCE_DIR}/scripts/netns-run" ${CMAKE_CROSSCOMPILING_EMULATOR}
                               "$<TARGET_FILE:test_e2e_hid>")
imupose_scaled_timeout(e2e_hid_timeout 90)
set_tests_properties(e2e_hid PROPERTIES LABELS "e2e" TIMEOUT ${e2e_hid_timeout})

# A synthetic model file writer for soak tests (scripts/soak-test) and demos without a trained model.
add_executable(imupose_make_test_model make_test_model.cpp)
target_link_libraries(imupose_make_test_model PRIVATE imupose::imupose CLI11::CLI11)
imupose_test_target(imupose_make_test_model)

# poseview's page in headless Chromium while poseview follows a poseserver replay of the demo recording
# (figure drawn and moving, a stopped site shown, token and asset rules).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME e2e_poseview
         COMMAND "${PROJECT_SOURCE_DIR}/scripts/netns-run" "${Python3_EXECUTABLE}"
                 "${CMAKE_CURRENT_SOURCE_DIR}/test_e2e_poseview.py" "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
set_tests_properties(e2e_poseview PROPERTIES LABELS "e2e" TIMEOUT 300)

# poseview's own multicast receiver against LCM's publisher (short and fragmented messages).
add_executable(test_e2e_udpm test_e2e_udpm.cpp)
target_link_libraries(test_e2e_udpm PRIVATE imupose::viewer GTest::gtest GTest::gtest_main)
imupose_test_target(test_e2e_udpm)
add_test(NAME e2e_udpm COMMAND "${PROJECT_SOURCE_DIR}/scripts/netns-run" ${CMAKE_CROSSCOMPILING_EMULATOR}
                                "$<TARGET_FILE:test_e2e_udpm>")
set_tests_properties(e2e_udpm PROPERTIES LABELS "e2e" TIMEOUT 60)
