# LCM through pkg-config (lcm.pc needs libglib2.0-dev). Defines LCM::LCM.
include(ImuposePkgConfigPackage)
imupose_pkg_config_package(LCM lcm)
