# CMake toolchain for the robot's CPU: 64-bit Arm Linux (the Go2's and the
# Jetson's), with Debian's cross compiler (g++-aarch64-linux-gnu) and the
# arm64 libraries of Debian multiarch (libssl-dev:arm64 in
# /usr/lib/aarch64-linux-gnu; scripts/install-deps.sh installs it).
#   cmake -S tests/cross/aarch64 -B build-cross-aarch64 \
#         -DCMAKE_TOOLCHAIN_FILE=tests/cross/aarch64-linux-gnu.cmake
# Code is generic ARMv8-A tuned for the Cortex-A57 (Jetson Nano, TX2); it
# runs on every later core (Cortex-A72/A78AE, Carmel). S2C_NATIVE's
# -march=native is never used here: the build machine is not the robot.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(S2C_AARCH64_CPU "cortex-a57" CACHE STRING "-mcpu for the aarch64 build (generic ARMv8-A tuning target)")
# Multiarch headers (openssl/opensslconf.h) come after the cross libc's, so
# nothing of the build machine's own architecture is ever picked up.
set(CMAKE_C_FLAGS_INIT "-mcpu=${S2C_AARCH64_CPU} -idirafter /usr/include/aarch64-linux-gnu")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=${S2C_AARCH64_CPU} -idirafter /usr/include/aarch64-linux-gnu")
# Programs come from the build machine; libraries and packages only from the
# arm64 directories (/usr/lib/aarch64-linux-gnu via CMAKE_LIBRARY_ARCHITECTURE,
# the arch-independent Eigen headers and package files under /usr).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# The build machine's own multiarch directories are never searched, and
# pkg-config (FindOpenSSL asks it first) sees only the arm64 .pc files.
list(APPEND CMAKE_IGNORE_PATH /usr/lib/${CMAKE_HOST_SYSTEM_PROCESSOR}-linux-gnu
     /lib/${CMAKE_HOST_SYSTEM_PROCESSOR}-linux-gnu)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
# try_run and add_test run targets through the emulator.
find_program(S2C_QEMU_AARCH64 qemu-aarch64)
if(S2C_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${S2C_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
endif()
