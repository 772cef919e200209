# posesynth: BVH -> virtual sensors -> tabular training CSV (+ raw sensor log).
add_executable(posesynth main.cpp)
target_link_libraries(posesynth PRIVATE imupose::cli imupose::dataset imupose::io CLI11::CLI11)
target_compile_definitions(posesynth PRIVATE IMUPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imupose_set_warnings(posesynth)
if(IMUPOSE_INSTALL)
  install(TARGETS posesynth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
