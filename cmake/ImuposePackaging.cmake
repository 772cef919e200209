# Debian packages with CPack (`cpack -G DEB` in a build folder; scripts/package configures, builds and
# runs it), one per install component (cmake/ImuposeInstall.cmake):
#   imupose          component runtime: /usr/bin/* (every tool that has an install rule), the systemd
#                    unit, udev rules, /etc/imupose/poseserver.yaml (a conffile), demo and body models
#                    under /usr/share/imupose, docs; maintainer scripts in deploy/debian/
#   libimupose-dev   component dev: the header library and its CMake config (Architecture: all)
# The architecture is the build's: amd64 natively, arm64 with cmake/toolchains/aarch64-linux-gnu.cmake.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME imupose)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "imupose")
set(CPACK_PACKAGE_CONTACT "imupose maintainers <imupose@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "full-body pose from a few wearable orientation sensors")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
if(NOT IMUPOSE_DEB_ARCHITECTURE)  # set by the cross toolchain files
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE IMUPOSE_DEB_ARCHITECTURE
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()

# lintian wants a compressed changelog (changelog.gz: a native package) and a copyright file in each
# package's doc folder.
set(imupose_changelog "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz")
execute_process(COMMAND gzip -9nc "${CMAKE_CURRENT_SOURCE_DIR}/deploy/debian/changelog"
                OUTPUT_FILE "${imupose_changelog}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS deploy/debian/changelog)
install(FILES "${imupose_changelog}" DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/imupose COMPONENT runtime)
install(FILES "${imupose_changelog}" deploy/debian/copyright
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/libimupose-dev COMPONENT dev)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME imupose)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_ARCHITECTURE "${IMUPOSE_DEB_ARCHITECTURE}")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "full-body pose from a few wearable orientation sensors: tools and poseserver\n\
Trains person-specific models (Gaussian-process regression per activity, SVM\n\
activity classifier) and reconstructs 35 joint angles in real time from 2-4\n\
orientation sensors. poseserver is the daemon (BNO08x UART-RVC, USB HID or\n\
replay in, LCM out), with a systemd unit that is not enabled by default.")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")
if(CMAKE_CROSSCOMPILING)
  # dpkg-shlibdeps reads the arm64 binaries as they are (their ELF class and machine) and finds their
  # libraries among dpkg's multiarch :arm64 packages, so the dependencies get the arm64 packages' names
  # and versions (scripts/check-package-arm64 checks them). But the cross build links an LCM that dpkg
  # does not know (the toolchain file says why), so dpkg-shlibdeps cannot name its package.
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "${IMUPOSE_ARM64_OVERLAY}/usr/lib/aarch64-linux-gnu")
  string(APPEND CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS ", liblcm1 (>= 1.3.1)")
endif()
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_SOURCE_DIR}/deploy/debian/postinst;${CMAKE_CURRENT_SOURCE_DIR}/deploy/debian/prerm;\
${CMAKE_CURRENT_SOURCE_DIR}/deploy/debian/postrm;${CMAKE_CURRENT_SOURCE_DIR}/deploy/debian/conffiles")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_DEV_PACKAGE_NAME libimupose-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.3)")
set(CPACK_COMPONENT_DEV_DESCRIPTION
    "full-body pose from wearable orientation sensors: header library\n\
C++17 header library (Eigen only): GP regression and its optimiser, SMO SVM,\n\
activity window, estimator, model file, BVH reader, kinematics and sensor\n\
parsers, with a CMake package config (find_package(imupose), imupose::imupose).")
include(CPack)
