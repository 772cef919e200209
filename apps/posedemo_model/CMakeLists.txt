# posedemo-model: regenerates the shipped demo model and demo sensor log (models/demo/README.md).
add_executable(posedemo-model main.cpp)
target_link_libraries(posedemo-model PRIVATE imupose::train imupose::dataset imupose::io CLI11::CLI11)
target_compile_definitions(posedemo-model PRIVATE IMUPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imupose_set_warnings(posedemo-model)
