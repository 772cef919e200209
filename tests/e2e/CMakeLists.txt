# End-to-end tests (label e2e): poseserver as a process fed through ptys, a subscriber process over UDP
# multicast. ctest runs them inside a private network namespace through scripts/netns-run.
if(NOT TARGET imupose_server OR NOT TARGET posesub)
  return()
endif()
add_executable(poseserver_fake fake_poseserver.cpp)
target_link_libraries(poseserver_fake PRIVATE imupose::server)
imupose_set_warnings(poseserver_fake)

add_executable(test_e2e_poseserver test_e2e_poseserver.cpp)
target_link_libraries(test_e2e_poseserver PRIVATE imupose::imupose imupose::server GTest::gtest GTest::gtest_main util)
target_compile_definitions(test_e2e_poseserver PRIVATE IMUPOSE_BINARY_DIR="${PROJECT_BINARY_DIR}")
imupose_set_warnings(test_e2e_poseserver)
add_dependencies(test_e2e_poseserver poseserver_fake poseserver posesub)
add_test(NAME e2e_poseserver
         COMMAND "${PROJECT_SOURCE_DIR}/scripts/netns-run" "$<TARGET_FILE:test_e2e_poseserver>")
set_tests_properties(e2e_poseserver PROPERTIES LABELS "e2e" ENVIRONMENT "IMUPOSE_DATA_ROOT=${IMUPOSE_DATA_ROOT}" TIMEOUT 300)

# A synthetic model file writer for soak tests (scripts/soak-test) and demos without a trained model.
add_executable(imupose_make_test_model make_test_model.cpp)
target_link_libraries(imupose_make_test_model PRIVATE imupose::imupose CLI11::CLI11)
imupose_set_warnings(imupose_make_test_model)
