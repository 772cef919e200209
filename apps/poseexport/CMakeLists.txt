# poseexport: recorded session (LCM log) -> BVH and CSV.
add_executable(poseexport main.cpp)
target_link_libraries(poseexport PRIVATE imupose::server imupose::io CLI11::CLI11)
target_compile_definitions(poseexport PRIVATE IMUPOSE_VERSION="${PROJECT_VERSION}")
imupose_set_warnings(poseexport)
if(IMUPOSE_INSTALL)
  install(TARGETS poseexport RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
