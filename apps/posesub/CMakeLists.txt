add_executable(posesub main.cpp)
target_link_libraries(posesub PRIVATE imupose::lcmtypes CLI11::CLI11)
imupose_set_warnings(posesub)
install(TARGETS posesub RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
