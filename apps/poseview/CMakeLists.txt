# poseview: the browser viewer of poseserver's poses (live LCM or an lcm-logger file).
add_executable(poseview main.cpp)
target_link_libraries(poseview PRIVATE imupose::viewer)
imupose_set_warnings(poseview)
if(IMUPOSE_INSTALL)
  install(TARGETS poseview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
