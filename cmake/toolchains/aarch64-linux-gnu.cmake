# Cross-compiles for arm64 Debian with Debian's cross compiler (g++-aarch64-linux-gnu) against the
# multiarch :arm64 development packages (scripts/test-arm64 installs both). Test programs run under
# user-mode emulation: ctest and gtest_discover_tests call them through CMAKE_CROSSCOMPILING_EMULATOR.
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)


# pkg-config (LCM, glib) must read the arm64 .pc files.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# The emulated programs load the multiarch arm64 glibc (libc6:arm64, which the :arm64 libraries pull
# in) with its own loader: `-L /`. Not the cross compiler's copy in /usr/aarch64-linux-gnu
# (libc6-arm64-cross): with that prefix qemu takes the cross package's ld-linux-aarch64.so.1 while the
# loader finds libc.so.6 in /lib/aarch64-linux-gnu, and a loader and a libc of two glibc builds
# (Debian updates libc6 before the cross package) disagree on their private data: the first
# pthread_create spins forever, so every program that starts a thread (LCM, spdlog, the daemon) hangs.
find_program(IMUPOSE_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(IMUPOSE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${IMUPOSE_QEMU_AARCH64};-L;/")
endif()

# Debian package architecture of what this build produces (cmake/ImuposePackaging.cmake).
set(IMUPOSE_DEB_ARCHITECTURE arm64)

# Debian's LCM packages are not multi-arch co-installable (liblcm-dev:arm64 would replace the build
# machine's liblcm-dev and lcm-gen), so scripts/test-arm64 unpacks liblcm1:arm64 and liblcm-dev:arm64
# into a folder of the build (IMUPOSE_ARM64_OVERLAY) whose lcm.pc points at itself.
set(IMUPOSE_ARM64_OVERLAY "" CACHE PATH "Folder with arm64 libraries unpacked outside dpkg (usr/lib/...)")
# try_compile projects include this file again, in the same process: without the overlay they would
# reset PKG_CONFIG_LIBDIR for the rest of the configure.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES IMUPOSE_ARM64_OVERLAY)
if(IMUPOSE_ARM64_OVERLAY)
  set(ENV{PKG_CONFIG_LIBDIR} "${IMUPOSE_ARM64_OVERLAY}/usr/lib/aarch64-linux-gnu/pkgconfig:$ENV{PKG_CONFIG_LIBDIR}")
endif()
