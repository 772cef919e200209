# imupose_pkg_config_package(<Package> <pkg-config module>): the body of a Find<Package>.cmake for a
# dependency that ships only a pkg-config file. Defines <Package>_FOUND, <Package>_VERSION and the
# imported target <Package>::<Package>.
find_package(PkgConfig REQUIRED)
include(FindPackageHandleStandardArgs)
macro(imupose_pkg_config_package package module)
  pkg_check_modules(${package}_PC QUIET IMPORTED_TARGET ${module})
  find_package_handle_standard_args(${package} REQUIRED_VARS ${package}_PC_FOUND VERSION_VAR ${package}_PC_VERSION)
  if(${package}_FOUND AND NOT TARGET ${package}::${package})
    add_library(${package}::${package} INTERFACE IMPORTED)
    target_link_libraries(${package}::${package} INTERFACE PkgConfig::${package}_PC)
  endif()
endmacro()
