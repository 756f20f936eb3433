# Cross build for 32-bit x86 rig boards (Vortex86-class i686) with Debian's g++-i686-linux-gnu and
# multiarch (:i386) -dev packages: scripts/setup.sh --cross installs them. Usage:
#   cmake -S . -B build/cross-i686 -G Ninja --toolchain cmake/toolchains/i686-linux-gnu.cmake -DHEAVE_BUILD_HOST=OFF
# Tests run under qemu-user with the cross sysroot (CMAKE_CROSSCOMPILING_EMULATOR).
set(HEAVE_CROSS_TRIPLET i686-linux-gnu)
set(HEAVE_CROSS_LIB_TRIPLET i386-linux-gnu)   # Debian's multiarch directory for i386
set(HEAVE_CROSS_DEB_ARCH i386)
set(HEAVE_CROSS_QEMU qemu-i386)
set(HEAVE_CROSS_PROCESSOR i686)
include(${CMAKE_CURRENT_LIST_DIR}/DebianMultiarch.cmake)
# GCC 12 reports a false -Wrestrict overlap in std::string's operator+ on 32-bit targets at -O3
# (GCC PR 105329: bogus, inside libstdc++); our code has no overlapping copy, so that warning is off.
# Its -Wmaybe-uninitialized at -O3 flags the std::string destructor of a RigConfig temporary (inside
# libstdc++'s basic_string.h, GCC PR 107138's family); every member has an initializer, so it is off too.
set(CMAKE_CXX_FLAGS_INIT "-Wno-restrict -Wno-maybe-uninitialized")
