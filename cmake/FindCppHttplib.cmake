# cpp-httplib through pkg-config (Debian's libcpp-httplib-dev builds it as a shared library with its
# TLS and compression options, which the pkg-config file's flags keep consistent). Defines
# CppHttplib::CppHttplib.
include(ImuposePkgConfigPackage)
imupose_pkg_config_package(CppHttplib cpp-httplib)
