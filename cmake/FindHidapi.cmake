# pkg-config-only dependency (hidapi-hidraw). Defines Hidapi::Hidapi.
find_package(PkgConfig REQUIRED)
pkg_check_modules(Hidapi_PC QUIET IMPORTED_TARGET hidapi-hidraw)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Hidapi REQUIRED_VARS Hidapi_PC_FOUND VERSION_VAR Hidapi_PC_VERSION)
if(Hidapi_FOUND AND NOT TARGET Hidapi::Hidapi)
  add_library(Hidapi::Hidapi INTERFACE IMPORTED)
  target_link_libraries(Hidapi::Hidapi INTERFACE PkgConfig::Hidapi_PC)
endif()
