# pkg-config-only dependency (lcm). Defines LCM::LCM.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM_PC QUIET IMPORTED_TARGET lcm)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LCM REQUIRED_VARS LCM_PC_FOUND VERSION_VAR LCM_PC_VERSION)
if(LCM_FOUND AND NOT TARGET LCM::LCM)
  add_library(LCM::LCM INTERFACE IMPORTED)
  target_link_libraries(LCM::LCM INTERFACE PkgConfig::LCM_PC)
endif()
