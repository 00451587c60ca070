cmake_minimum_required(VERSION 3.25)
project(s2c VERSION 0.1.0 DESCRIPTION "Safety to Competence: safe, competitive robot policies"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(S2C_NATIVE "Optimize for this CPU (-march=native); turn off for portable packages" ON)
option(S2C_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(S2C_WERROR "Treat warnings as errors" ON)
option(S2C_BUILD_TESTS "Build the GoogleTest suites" ON)
option(S2C_FUZZ "Build only the libFuzzer targets of tests/fuzz (clang; see tests/fuzz/README.md)" OFF)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wnon-virtual-dtor)
# -Wshadow=local is GCC's (clang, for the S2C_FUZZ build, has no such option).
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
# GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329).
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(S2C_WERROR)
  add_compile_options(-Werror)
endif()
if(S2C_NATIVE)
  add_compile_options(-march=native)
endif()
if(S2C_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# --- S2C_FUZZ: the libFuzzer build (build-fuzz/, `make fuzz`) ---------------
# Every object is instrumented for coverage and sanitized; only the fuzz
# targets link libFuzzer's main (tests/fuzz/CMakeLists.txt adds -fsanitize=fuzzer).
if(S2C_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "S2C_FUZZ needs clang (-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g -DNDEBUG")
  set(CMAKE_C_FLAGS_RELEASE "-O1 -g -DNDEBUG")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined
                      # GCC-only names in `#pragma GCC diagnostic` lines
                      -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (all Debian packages; scripts/install-deps.sh lists them) ---
find_package(Threads REQUIRED)
find_package(mujoco REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
# MPI (OpenMPI from Debian): `mpirun -np K s2c experiment` (backend/dist owns the communicator).
find_package(MPI REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

# Everything includes from the repository root: #include "backend/game/rules.h".
include_directories(${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)

# Where installed assets live. A binary run from this build tree finds the
# source tree's assets through the marker file below, read at run time: the
# source path is compiled into no library or program (an installed copy must
# name no folder of the machine that built it; tests/packaging checks that).
set(S2C_INSTALL_DATADIR "share/s2c")
file(WRITE ${PROJECT_BINARY_DIR}/s2c-source-dir "${PROJECT_SOURCE_DIR}\n")
add_compile_definitions(S2C_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/${S2C_INSTALL_DATADIR}"
                        S2C_VERSION="${PROJECT_VERSION}")

add_subdirectory(backend)
if(S2C_FUZZ)
  # The fuzz targets need backend/ and hardware/ only: no training, UI, app,
  # GoogleTest suites or package.
  add_subdirectory(hardware)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(backend/dist)  # the only code that includes mpi.h
add_subdirectory(backend/foxglove)  # `s2c foxglove` only (websocketpp); not in the fuzz build or the installed library
add_subdirectory(training)
add_subdirectory(hardware)
add_subdirectory(ui)
add_subdirectory(app)
if(S2C_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
