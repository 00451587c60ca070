# The aarch64 build of tests/cross/filter_check.cpp: the deployed decision
# path (backend/nn, backend/filter, backend/policy and the part of
# backend/base they use) compiled for the robot's CPU with
# tests/cross/aarch64-linux-gnu.cmake. nn, filter and policy come with their
# own CMakeLists, so every source they list is in this build too. Of
# backend/base only the files they include are built (s2c_base below):
# the rest of it (configs) needs yaml-cpp, which Debian 12 cannot install for
# two architectures at once (libyaml-cpp-dev is not Multi-Arch: same). A new
# dependency of nn/filter/policy on another base file shows up here as an
# undefined reference: add the file to kBaseSources.
# tests/cross/CMakeLists.txt builds this as an ExternalProject of the main
# build; standalone:
#   cmake -S tests/cross/aarch64 -B build-cross-aarch64 \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/tests/cross/aarch64-linux-gnu.cmake
#   cmake --build build-cross-aarch64 --target filter_check
cmake_minimum_required(VERSION 3.25)
project(s2c_cross_aarch64 LANGUAGES C CXX)

get_filename_component(S2C_ROOT ${CMAKE_CURRENT_LIST_DIR}/../../.. ABSOLUTE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  message(FATAL_ERROR "tests/cross/aarch64: configure with -DCMAKE_TOOLCHAIN_FILE=${S2C_ROOT}/tests/cross/aarch64-linux-gnu.cmake")
endif()

# The main build's language settings and warnings (CMakeLists.txt at the root).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wnon-virtual-dtor -Wshadow=local -Wno-restrict -Werror)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenSSL REQUIRED)

include_directories(${S2C_ROOT})
add_compile_definitions(S2C_SOURCE_DIR="${S2C_ROOT}" S2C_INSTALL_DATADIR="/usr/share/s2c" S2C_VERSION="cross")

# backend/base: errors and RNG are headers; files (checkpoints), SHA-256
# (checkpoint checksums, OpenSSL) and the thread pool (nn/parallel.cpp).
set(kBaseSources fileio.cpp hash.cpp thread_pool.cpp)
list(TRANSFORM kBaseSources PREPEND ${S2C_ROOT}/backend/base/)
add_library(s2c_base STATIC ${kBaseSources})
target_link_libraries(s2c_base PUBLIC Threads::Threads OpenSSL::Crypto)

foreach(lib nn filter policy)
  add_subdirectory(${S2C_ROOT}/backend/${lib} backend/${lib})
endforeach()

add_executable(filter_check ${S2C_ROOT}/tests/cross/filter_check.cpp)
target_link_libraries(filter_check PRIVATE s2c_filter s2c_policy)
