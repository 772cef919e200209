# imupose_sensors: byte-stream transports (termios tty, libserialport), the RVC source and replay
# sources. Only this folder's *.cpp: subfolders (hid/) build their own libraries.
file(GLOB imupose_sensors_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(imupose_sensors STATIC ${imupose_sensors_sources})
add_library(imupose::sensors ALIAS imupose_sensors)
target_include_directories(imupose_sensors PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_sensors PUBLIC imupose::imupose imupose::lcmtypes PRIVATE Libserialport::Libserialport imupose_io)
imupose_set_warnings(imupose_sensors)
imupose_add_subdirectories()
