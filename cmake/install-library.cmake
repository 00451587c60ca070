# The installable library (component `dev`, the s2c-dev package): headers,
# static libraries, a CMake package and a pkg-config file, so another
# controller can embed the deployed safety filter (examples/embed_filter).
# Included from packaging/CMakeLists.txt.
#
#   include/s2c/backend/{base,game,nn,filter,policy,comm}/*.h
#   include/s2c/s2c_lcm/*.hpp                the generated LCM message types
#   lib/libs2c_{base,game,nn,filter,policy,comm}.a
#   lib/cmake/s2c/s2cConfig.cmake ...        find_package(s2c): s2c::base ... s2c::comm
#   lib/pkgconfig/s2c.pc                     pkg-config --cflags --libs s2c
#
# The include root is include/s2c (not include/): the headers include each
# other as "backend/nn/mlp.h", exactly as inside the repository, so nothing is
# rewritten on installation, and the generic names backend/ and s2c_lcm/ stay
# out of the shared include/ folder. Consumers add -I<prefix>/include/s2c
# (the CMake targets and s2c.pc do) and write #include "backend/filter/learned.h".
#
# Exported are the libraries the filter, the policies and the messages need:
# base (configs, errors, files), game, nn, filter, policy and comm. sim,
# trial and console stay inside s2c: they bring MuJoCo, SQLite and the rest of
# the executable's dependencies.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(S2C_EXPORTED_LIBS base game nn filter policy comm)
set(S2C_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/s2c)

foreach(lib ${S2C_EXPORTED_LIBS})
  set_target_properties(s2c_${lib} PROPERTIES EXPORT_NAME ${lib})
  # Headers by folder, matched at install time: a header added to one of
  # these folders is installed without touching this file.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/backend/${lib}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/s2c/backend/${lib}
          COMPONENT dev FILES_MATCHING PATTERN "*.h")
endforeach()
# The generated LCM headers of backend/comm (s2c_lcm/*.hpp).
install(DIRECTORY ${PROJECT_BINARY_DIR}/generated/s2c_lcm
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/s2c COMPONENT dev FILES_MATCHING PATTERN "*.hpp")

# The headers use C++20.
target_compile_features(s2c_base INTERFACE cxx_std_20)
# A native build's libraries hold -march=native code, and the headers' inline
# Eigen code must agree with it (Eigen's allocation alignment follows the
# vector ISA: memory the library allocates must be freed the same way by the
# consumer's inline destructors). Consumers of such an install compile with
# the same flag; a portable install (-DS2C_NATIVE=OFF, as `make deb` builds)
# needs nothing.
set(S2C_CONSUMER_CFLAGS "")
if(S2C_NATIVE)
  target_compile_options(s2c_base INTERFACE $<INSTALL_INTERFACE:-march=native>)
  set(S2C_CONSUMER_CFLAGS " -march=native")
endif()

install(TARGETS s2c_base s2c_game s2c_nn s2c_filter s2c_policy s2c_comm
        EXPORT s2cTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/s2c)
install(EXPORT s2cTargets NAMESPACE s2c:: DESTINATION ${S2C_INSTALL_CMAKEDIR} COMPONENT dev)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/s2cConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/s2cConfig.cmake
                              INSTALL_DESTINATION ${S2C_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/s2cConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/s2cConfig.cmake ${PROJECT_BINARY_DIR}/cmake/s2cConfigVersion.cmake
        DESTINATION ${S2C_INSTALL_CMAKEDIR} COMPONENT dev)

# pkg-config: relocatable (prefix from the .pc file's own folder), so the
# same file serves /usr (the package), /usr/local and a temporary prefix.
file(RELATIVE_PATH S2C_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" S2C_PC_TO_PREFIX "${S2C_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/s2c.pc.in ${PROJECT_BINARY_DIR}/cmake/s2c.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/s2c.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
