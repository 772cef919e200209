# A tiny out-of-tree consumer of the installed header library: proves find_package(imupose) works and
# that the installed headers train, save, load and run a model (main.cpp).
cmake_minimum_required(VERSION 3.18)
project(imupose_consumer LANGUAGES CXX)
find_package(imupose 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE imupose::imupose)
