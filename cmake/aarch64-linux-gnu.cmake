# Cross build for 64-bit ARM Linux with Debian's g++-aarch64-linux-gnu, run under qemu-user.
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
#         -DSIGHTLINE_KERNELS_ONLY=ON -DSIGHTLINE_ARM64_SYSROOT=<extracted arm64 packages>
# scripts/test-arm64.sh does all of it. SIGHTLINE_ARM64_SYSROOT holds Debian's arm64 libhwy and
# libgtest packages unpacked (dpkg -x, not installed); the C and C++ runtime is the cross
# toolchain's, in /usr/aarch64-linux-gnu. No -march: Highway compiles every attainable target
# (NEON, SVE, SVE2, ...) with its own per-function target attributes and picks one at run time.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# try_compile projects read this file again: hand them the sysroot too.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SIGHTLINE_ARM64_SYSROOT)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu ${SIGHTLINE_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Test programs (and gtest discovery) run under qemu; the guest's loader and libc come from the
# cross toolchain's tree. `-cpu max` offers NEON, SVE and SVE2; scripts/test-arm64.sh picks CPUs.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu -cpu max)
