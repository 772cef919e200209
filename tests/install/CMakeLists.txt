# find_package(imupose) from an installed copy, by a separate CMake project (label: install).
add_test(NAME install_find_package_consumer
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.sh" "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/consumer-work")
set_tests_properties(install_find_package_consumer PROPERTIES LABELS "install" PASS_REGULAR_EXPRESSION "crc32=cbf43926")

# The same consumer embedding the source tree with add_subdirectory (master-project detection).
add_test(NAME install_add_subdirectory_consumer
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_subdirectory_consumer.sh" "${PROJECT_SOURCE_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/subdirectory-work")
set_tests_properties(install_add_subdirectory_consumer PROPERTIES LABELS "install" PASS_REGULAR_EXPRESSION "crc32=cbf43926")
