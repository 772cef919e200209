add_executable(poseserver main.cpp)
target_link_libraries(poseserver PRIVATE imupose::server imupose::hid)
imupose_set_warnings(poseserver)
install(TARGETS poseserver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
