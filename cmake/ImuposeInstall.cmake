# Installs the header library with an exported package config so that consumers can
#   find_package(imupose) and target_link_libraries(app PRIVATE imupose::imupose).
#
# Install components (cmake/ImuposePackaging.cmake makes one Debian package of each):
#   dev      the header library and its CMake config                  -> libimupose-dev
#   runtime  everything else: every tool's install(TARGETS) without a COMPONENT lands here (the default
#            component below), with the data the tools read and the daemon's system files -> imupose
# The daemon's system files (/etc, the systemd unit, udev rules) are EXCLUDE_FROM_ALL: a plain
# `cmake --install` into a prefix never writes to /etc or /lib; `--component runtime` and the packages do.
include(CMakePackageConfigHelpers)
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)
install(TARGETS imupose EXPORT imuposeTargets COMPONENT dev)
install(DIRECTORY include/imupose DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(EXPORT imuposeTargets NAMESPACE imupose:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose
        COMPONENT dev)
configure_package_config_file(cmake/imuposeConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose)
# Header-only: the version does not depend on the architecture.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/imuposeConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/imuposeConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/imupose COMPONENT dev)

# The shipped body models (data read by the tools through io::default_body_model_dir(), which
# falls back to this folder when neither $IMUPOSE_BODY_MODEL_DIR nor the source tree is there).
install(DIRECTORY models/body/ DESTINATION ${CMAKE_INSTALL_DATADIR}/imupose/body
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*_skeleton.bvh" PATTERN "README.md")

# The demo (model, sensor recording) and the example configs, laid out as in models/ so that the
# examples' relative paths (demo/demo.imp) hold in the source tree and installed alike.
install(FILES models/demo/demo.imp models/demo/demo_sensors.csv models/demo/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/imupose/demo)
install(FILES models/poseserver-demo.yaml models/poseserver-rvc-example.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/imupose)
install(FILES README.md docs/poseserver.md deploy/debian/copyright
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The daemon's system files, at the paths Debian's systemd and udev read (only in component installs).
set(IMUPOSE_SYSCONF_DIR "/etc/imupose" CACHE PATH "Where the package puts poseserver.yaml")
set(IMUPOSE_SYSTEMD_UNIT_DIR "/lib/systemd/system" CACHE PATH "Where the package puts the systemd unit")
set(IMUPOSE_UDEV_RULES_DIR "/lib/udev/rules.d" CACHE PATH "Where the package puts the udev rules")
install(FILES deploy/poseserver.yaml DESTINATION ${IMUPOSE_SYSCONF_DIR} COMPONENT runtime EXCLUDE_FROM_ALL)
install(FILES deploy/poseserver.service DESTINATION ${IMUPOSE_SYSTEMD_UNIT_DIR} COMPONENT runtime
        EXCLUDE_FROM_ALL)
install(FILES deploy/99-imupose.rules DESTINATION ${IMUPOSE_UDEV_RULES_DIR} COMPONENT runtime EXCLUDE_FROM_ALL)
