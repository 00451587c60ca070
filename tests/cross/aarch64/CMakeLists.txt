# The aarch64 build of tests/cross/filter_check.cpp: the deployed decision
# path (backend/base, backend/nn, backend/filter, backend/policy) compiled for
# the robot's CPU with tests/cross/aarch64-linux-gnu.cmake. The libraries'
# own CMakeLists are used, so every source they list is in this build too.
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
# yaml-cpp: Debian 12's libyaml-cpp-dev cannot be installed for two
# architectures at once, so the (architecture-independent) headers are the
# build machine's and the library is libyaml-cpp0.7:arm64's.
find_library(S2C_YAML_CPP_AARCH64 NAMES yaml-cpp libyaml-cpp.so.0.7 REQUIRED)
# (/usr/include is on the cross compiler's own search path, after its libc.)
find_file(S2C_YAML_CPP_HEADER yaml-cpp/yaml.h PATHS /usr/include NO_DEFAULT_PATH REQUIRED)
add_library(yaml-cpp SHARED IMPORTED)
set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION ${S2C_YAML_CPP_AARCH64})
find_package(OpenSSL REQUIRED)

include_directories(${S2C_ROOT})
add_compile_definitions(S2C_SOURCE_DIR="${S2C_ROOT}" S2C_INSTALL_DATADIR="/usr/share/s2c" S2C_VERSION="cross")

foreach(lib base nn filter policy)
  add_subdirectory(${S2C_ROOT}/backend/${lib} backend/${lib})
endforeach()

add_executable(filter_check ${S2C_ROOT}/tests/cross/filter_check.cpp)
target_link_libraries(filter_check PRIVATE s2c_filter s2c_policy)
