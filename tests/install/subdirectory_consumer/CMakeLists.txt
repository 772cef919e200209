# The same consumer as ../consumer, embedding imupose with add_subdirectory instead of find_package:
# it must get the header library target and nothing else (no tools, tests or install rules).
cmake_minimum_required(VERSION 3.18)
project(imupose_subdirectory_consumer LANGUAGES CXX)
add_subdirectory("${IMUPOSE_SOURCE_DIR}" imupose)
foreach(unwanted IN ITEMS poseserver posetrain imupose_io test_estimator)
  if(TARGET ${unwanted})
    message(FATAL_ERROR "add_subdirectory(imupose) defined '${unwanted}': only imupose::imupose is expected")
  endif()
endforeach()
add_executable(consumer ../consumer/main.cpp)
target_link_libraries(consumer PRIVATE imupose::imupose)
