# poseserver: the real-time daemon. The one place that composes the server with the HID input.
add_executable(poseserver main.cpp)
target_link_libraries(poseserver PRIVATE imupose::server imupose::hid)
imupose_set_warnings(poseserver)
if(IMUPOSE_INSTALL)
  install(TARGETS poseserver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
