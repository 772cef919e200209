# pkg-config-only dependency (libserialport). Defines Libserialport::Libserialport.
find_package(PkgConfig REQUIRED)
pkg_check_modules(Libserialport_PC QUIET IMPORTED_TARGET libserialport)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Libserialport REQUIRED_VARS Libserialport_PC_FOUND VERSION_VAR Libserialport_PC_VERSION)
if(Libserialport_FOUND AND NOT TARGET Libserialport::Libserialport)
  add_library(Libserialport::Libserialport INTERFACE IMPORTED)
  target_link_libraries(Libserialport::Libserialport INTERFACE PkgConfig::Libserialport_PC)
endif()
