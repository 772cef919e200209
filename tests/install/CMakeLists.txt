# find_package(imupose) from an installed copy, by a separate CMake project (label: install). The
# consumer trains, saves, loads and runs a model through the public API and prints the success line
# only when every check passed (ctest ignores the exit code once a pass expression is set).
add_test(NAME install_find_package_consumer
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.sh" "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/consumer-work")
set(imupose_consumer_ok "imupose consumer OK: classes=walk,run frames=5 ")
set_tests_properties(install_find_package_consumer PROPERTIES LABELS "install" PASS_REGULAR_EXPRESSION "${imupose_consumer_ok}")

# The same consumer embedding the source tree with add_subdirectory (master-project detection).
add_test(NAME install_add_subdirectory_consumer
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_subdirectory_consumer.sh" "${PROJECT_SOURCE_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/subdirectory-work")
set_tests_properties(install_add_subdirectory_consumer PROPERTIES LABELS "install" PASS_REGULAR_EXPRESSION "${imupose_consumer_ok}")
