# Cross build for 64-bit Arm rig boards with Debian's g++-aarch64-linux-gnu and multiarch
# (:arm64) -dev packages: scripts/setup.sh --cross installs them. Usage:
#   cmake -S . -B build/cross-aarch64 -G Ninja --toolchain cmake/toolchains/aarch64-linux-gnu.cmake -DHEAVE_BUILD_HOST=OFF
# Tests run under qemu-user with the cross sysroot (CMAKE_CROSSCOMPILING_EMULATOR).
set(HEAVE_CROSS_TRIPLET aarch64-linux-gnu)
set(HEAVE_CROSS_DEB_ARCH arm64)
set(HEAVE_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/DebianMultiarch.cmake)
# GCC 12's -Wmaybe-uninitialized at -O3 flags the std::string destructor of a RigConfig temporary
# (inside libstdc++'s basic_string.h, GCC PR 107138's family); every member has an initializer.
set(CMAKE_CXX_FLAGS_INIT "-Wno-maybe-uninitialized")
