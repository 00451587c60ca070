# hardware/: drivers that connect s2c's LCM messages to real devices, and the
# ports a simulated twin uses to stand in for them. May include backend/ only.
#
#   go2/   the Unitree Go2 low-level DDS driver (`s2c go2-bridge`): rt/lowcmd and
#          rt/lowstate (types generated from assets/idl/unitree_go.idl by
#          Cyclone DDS's idlc), CRC, joint mapping, driver-side safety; and the
#          robot side of the same contract (DdsRobotPort, Go2SimPort); sport mode
#          (`s2c go2-bridge --mode sport`): the robot's own locomotion service
#          through rt/api/sport/request|response and rt/sportmodestate (sport_*).
#   twin/     the simulated twin; tracker/  the overhead-camera tracker (s2c tracker).
find_package(CycloneDDS REQUIRED)
find_program(S2C_IDLC idlc REQUIRED)

# --- the Unitree types: idlc -> C at build time -----------------------------
set(S2C_UNITREE_IDL ${PROJECT_SOURCE_DIR}/assets/idl/unitree_go.idl)
set(S2C_UNITREE_API_IDL ${PROJECT_SOURCE_DIR}/assets/idl/unitree_api.idl)
set(S2C_UNITREE_GEN ${PROJECT_BINARY_DIR}/generated/unitree_go)
add_custom_command(
  OUTPUT ${S2C_UNITREE_GEN}/unitree_go.c ${S2C_UNITREE_GEN}/unitree_go.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${S2C_UNITREE_GEN}
  COMMAND ${S2C_IDLC} -o ${S2C_UNITREE_GEN} ${S2C_UNITREE_IDL}
  DEPENDS ${S2C_UNITREE_IDL}
  COMMENT "idlc: C types for unitree_go::msg::dds_ (LowCmd_, LowState_, SportModeState_)"
  VERBATIM)
add_custom_command(  # sport mode: the service API's Request_/Response_
  OUTPUT ${S2C_UNITREE_GEN}/unitree_api.c ${S2C_UNITREE_GEN}/unitree_api.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${S2C_UNITREE_GEN}
  COMMAND ${S2C_IDLC} -o ${S2C_UNITREE_GEN} ${S2C_UNITREE_API_IDL}
  DEPENDS ${S2C_UNITREE_API_IDL}
  COMMENT "idlc: C types for unitree_api::msg::dds_ (Request_, Response_)"
  VERBATIM)
add_library(s2c_unitree_idl STATIC ${S2C_UNITREE_GEN}/unitree_go.c ${S2C_UNITREE_GEN}/unitree_api.c)
# Generated C is not ours to keep warning-free: this target drops the project's
# warning flags (some are C++-only and cc1 warns about them) and compiles with -w.
set_target_properties(s2c_unitree_idl PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(s2c_unitree_idl SYSTEM PUBLIC ${S2C_UNITREE_GEN})
target_link_libraries(s2c_unitree_idl PUBLIC CycloneDDS::ddsc)

# --- the drivers ---------------------------------------------------------------
add_library(s2c_hardware STATIC
  go2/crc.cpp go2/joint_map.cpp go2/frames.cpp go2/limits.cpp go2/bridge_core.cpp
  go2/dds.cpp go2/dds_robot_port.cpp go2/sim_body.cpp go2/sim_port.cpp go2/bridge.cpp
  go2/sport_types.cpp go2/sport_core.cpp go2/sport_service.cpp go2/sport_dds.cpp go2/sport_bridge.cpp)
target_link_libraries(s2c_hardware PUBLIC s2c_comm s2c_sim s2c_base s2c_unitree_idl
                      Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
add_subdirectory(twin)  # the simulated twin (s2c twin, s2c console --twin)
add_subdirectory(tracker)  # the overhead-camera fiducial tracker (s2c tracker; its own library s2c_tracker)
