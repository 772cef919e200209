# poseeval: the paper's experiments (Section 3) on the recordings.
add_executable(poseeval main.cpp)
target_link_libraries(poseeval PRIVATE imupose::cli imupose::eval imupose::dataset imupose::io CLI11::CLI11)
target_compile_definitions(poseeval PRIVATE IMUPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imupose_set_warnings(poseeval)
if(IMUPOSE_INSTALL)
  install(TARGETS poseeval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
