# Installs the header library with an exported package config so that consumers can
#   find_package(imupose) and target_link_libraries(app PRIVATE imupose::imupose).
include(CMakePackageConfigHelpers)
install(TARGETS imupose EXPORT imuposeTargets)
install(DIRECTORY include/imupose DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT imuposeTargets NAMESPACE imupose:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose)
configure_package_config_file(cmake/imuposeConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose)
# Header-only: the version does not depend on the architecture.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/imuposeConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose)

# The shipped body models (data read by the tools through io::default_body_model_dir(), which
# falls back to this folder when neither $IMUPOSE_BODY_MODEL_DIR nor the source tree is there).
install(DIRECTORY models/body/ DESTINATION ${CMAKE_INSTALL_DATADIR}/imupose/body
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*_skeleton.bvh" PATTERN "README.md")
