# posepredict: model + feature CSV -> predicted joint angles.
add_executable(posepredict main.cpp)
target_link_libraries(posepredict PRIVATE imupose::cli imupose::io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(posepredict PRIVATE IMUPOSE_VERSION="${PROJECT_VERSION}")
imupose_set_warnings(posepredict)
if(IMUPOSE_INSTALL)
  install(TARGETS posepredict RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
