# hidapi through pkg-config (hidapi-hidraw). Defines Hidapi::Hidapi.
include(ImuposePkgConfigPackage)
imupose_pkg_config_package(Hidapi hidapi-hidraw)
