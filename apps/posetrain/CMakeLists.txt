# posetrain: trains a model from a CSV or from a person's recordings (links no experiment code).
add_executable(posetrain main.cpp)
target_link_libraries(posetrain PRIVATE imupose::cli imupose::train imupose::io CLI11::CLI11)
target_compile_definitions(posetrain PRIVATE IMUPOSE_VERSION="${PROJECT_VERSION}")
imupose_set_warnings(posetrain)
if(IMUPOSE_INSTALL)
  install(TARGETS posetrain RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
