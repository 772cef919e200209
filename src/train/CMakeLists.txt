# imupose_train: trains a complete Model (GPs + classifier) from feature/target frames; JSON reports.
file(GLOB train_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(imupose_train STATIC ${train_sources})
add_library(imupose::train ALIAS imupose_train)
target_include_directories(imupose_train PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_train PUBLIC imupose::imupose nlohmann_json::nlohmann_json)
imupose_set_warnings(imupose_train)
