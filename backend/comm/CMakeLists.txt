# backend/comm: LCM message types (generated from assets/lcmtypes/*.lcm at build
# time), the bus wrapper, operator-command authentication and LCM log files.
#
# Any target that links s2c_comm can `#include "s2c_lcm/trial_state_t.hpp"`.

set(S2C_LCM_TYPE_DIR ${PROJECT_SOURCE_DIR}/assets/lcmtypes)
set(S2C_LCM_GEN_DIR ${PROJECT_BINARY_DIR}/generated)
file(GLOB S2C_LCM_FILES CONFIGURE_DEPENDS ${S2C_LCM_TYPE_DIR}/*.lcm)
list(SORT S2C_LCM_FILES)

# lcm-gen writes one header per struct, named after the struct, into a folder
# named after the package. Read both from the .lcm files (one `struct NAME` per
# line start) so the OUTPUT list is exact whatever the file names are.
set(S2C_LCM_HEADERS)
foreach(lcm_file ${S2C_LCM_FILES})
  file(READ ${lcm_file} lcm_text)
  string(REGEX MATCH "package[ \t\r\n]+([A-Za-z0-9_]+)[ \t\r\n]*;" _ "${lcm_text}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "${lcm_file}: no 'package NAME;' line")
  endif()
  set(lcm_package ${CMAKE_MATCH_1})
  file(STRINGS ${lcm_file} lcm_structs REGEX "^[ \t]*struct[ \t]+[A-Za-z0-9_]+")
  foreach(decl ${lcm_structs})
    string(REGEX REPLACE "^[ \t]*struct[ \t]+([A-Za-z0-9_]+).*$" "\\1" lcm_struct "${decl}")
    list(APPEND S2C_LCM_HEADERS ${S2C_LCM_GEN_DIR}/${lcm_package}/${lcm_struct}.hpp)
  endforeach()
endforeach()
if(NOT S2C_LCM_HEADERS)
  message(FATAL_ERROR "no LCM structs found in ${S2C_LCM_TYPE_DIR}")
endif()

add_custom_command(
  OUTPUT ${S2C_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${S2C_LCM_GEN_DIR}
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${S2C_LCM_GEN_DIR} ${S2C_LCM_FILES}
  # Bounds checks lcm-gen 1.3.1 lacks (see the script); this also rewrites
  # every header, so the outputs are always newer than the inputs.
  COMMAND ${CMAKE_COMMAND} "-DHEADERS=${S2C_LCM_HEADERS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_lcm_headers.cmake
  DEPENDS ${S2C_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/harden_lcm_headers.cmake
  COMMENT "lcm-gen: C++ headers for the s2c_lcm message types"
  VERBATIM)
add_custom_target(s2c_lcm_headers DEPENDS ${S2C_LCM_HEADERS})

add_library(s2c_comm STATIC bus.cpp link_health.cpp auth.cpp log.cpp json.cpp relay.cpp)
add_dependencies(s2c_comm s2c_lcm_headers)
# SYSTEM: the generated code is not ours to keep warning-free.
# (Installed, the headers are under include/s2c/s2c_lcm: cmake/install-library.cmake.)
target_include_directories(s2c_comm SYSTEM PUBLIC $<BUILD_INTERFACE:${S2C_LCM_GEN_DIR}>)
target_link_libraries(s2c_comm PUBLIC s2c_base PkgConfig::LCM Threads::Threads
                      PRIVATE OpenSSL::Crypto)
# json.h (messages as JSON) includes nlohmann/json.hpp, header-only; the
# installed package does not name it (a consumer of json.h needs
# nlohmann-json3-dev, one of the rest of backend/comm does not).
target_link_libraries(s2c_comm PUBLIC $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# MCAP files (mcap.h): the writer and an LCM log exported as MCAP. A library of
# its own, outside the installed package: it needs zlib (crc32), which the
# installed s2c_comm does not name.
find_package(ZLIB REQUIRED)
add_library(s2c_mcap STATIC mcap.cpp)
target_link_libraries(s2c_mcap PUBLIC s2c_comm PRIVATE ${ZLIB_LIBRARIES})
target_include_directories(s2c_mcap SYSTEM PRIVATE ${ZLIB_INCLUDE_DIRS})
