# imupose_server: poseserver's config, frame assembly, calibration, pipeline, LCM publishing and loop.
file(GLOB imupose_server_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(imupose_server STATIC ${imupose_server_sources})
add_library(imupose::server ALIAS imupose_server)
target_include_directories(imupose_server PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_server PUBLIC imupose::imupose imupose::sensors imupose::lcmtypes spdlog::spdlog
                                      PRIVATE OpenCVCore::OpenCVCore CLI11::CLI11)
imupose_set_warnings(imupose_server)
