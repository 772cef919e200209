# libserialport through pkg-config. Defines Libserialport::Libserialport.
include(ImuposePkgConfigPackage)
imupose_pkg_config_package(Libserialport libserialport)
