# posesub: prints the poses a running poseserver publishes.
add_executable(posesub main.cpp)
target_link_libraries(posesub PRIVATE imupose::cli imupose::lcmtypes CLI11::CLI11)
imupose_set_warnings(posesub)
if(IMUPOSE_INSTALL)
  install(TARGETS posesub RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
