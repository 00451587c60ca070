# libFuzzer targets, one per input surface (tests/fuzz/README.md):
#   fuzz_NAME.cpp  defines LLVMFuzzerTestOneInput; corpus/NAME/ holds its seeds,
#   regressions/NAME/ every input that once crashed it (added once fixed),
#   NAME.dict an optional libFuzzer dictionary.
#
# S2C_FUZZ build (clang, build-fuzz/): each target links libFuzzer
# (-fsanitize=fuzzer); `make fuzz` / `make fuzz-smoke` run them.
# Normal build: each target links replay_main.cpp instead and ctest (label
# `fuzz`) replays its corpus and regressions, so every test run re-checks
# every input that ever crashed.
set(S2C_FUZZ_TARGETS lcm console checkpoint config manifest store go2)
set(S2C_FUZZ_LIBS_lcm s2c_comm)
set(S2C_FUZZ_LIBS_console s2c_console s2c_comm s2c_trial)
set(S2C_FUZZ_LIBS_checkpoint s2c_nn s2c_filter s2c_policy)
set(S2C_FUZZ_LIBS_config s2c_nn s2c_sim s2c_base)  # the schema names methods, robots and strategies
set(S2C_FUZZ_LIBS_manifest s2c_console)
set(S2C_FUZZ_LIBS_store s2c_trial)
# The Go2 pieces without the rest of s2c_hardware (which pulls in the console and DDS).
set(S2C_FUZZ_GO2_SOURCES
  ${PROJECT_SOURCE_DIR}/hardware/go2/crc.cpp ${PROJECT_SOURCE_DIR}/hardware/go2/joint_map.cpp
  ${PROJECT_SOURCE_DIR}/hardware/go2/frames.cpp ${PROJECT_SOURCE_DIR}/hardware/go2/limits.cpp
  ${PROJECT_SOURCE_DIR}/hardware/go2/bridge_core.cpp)
set(S2C_FUZZ_LIBS_go2 s2c_unitree_idl s2c_sim s2c_comm s2c_base)
# The config schema names the twin's human strategies (hardware/twin/human.cpp,
# without the rest of s2c_hardware) and the training methods (their registry,
# training/safe: the methods need only nn and sim, not the rest of s2c_training,
# which the fuzz build does not build).
set(S2C_FUZZ_CONFIG_SOURCES ${PROJECT_SOURCE_DIR}/hardware/twin/human.cpp)
# Every method folder, as training/safe/CMakeLists.txt finds them.
file(GLOB S2C_FUZZ_METHOD_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/training/safe/*/*.cpp)
list(APPEND S2C_FUZZ_CONFIG_SOURCES ${PROJECT_SOURCE_DIR}/training/safe/registry.cpp ${S2C_FUZZ_METHOD_SOURCES})

foreach(t ${S2C_FUZZ_TARGETS})
  set(exe fuzz_${t})
  add_executable(${exe} fuzz_${t}.cpp fuzz_util.cpp)
  target_link_libraries(${exe} PRIVATE ${S2C_FUZZ_LIBS_${t}})
  if(t STREQUAL "go2")
    target_sources(${exe} PRIVATE ${S2C_FUZZ_GO2_SOURCES})
  endif()
  if(t STREQUAL "config")
    target_sources(${exe} PRIVATE ${S2C_FUZZ_CONFIG_SOURCES})
  endif()
  if(S2C_FUZZ)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${exe} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_replay_${t}
             COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endforeach()
if(S2C_FUZZ)
  list(TRANSFORM S2C_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE fuzz_exes)
  add_custom_target(fuzz_all DEPENDS ${fuzz_exes})
endif()

# The seed generator (normal build only): fuzz_make_seeds tests/fuzz/corpus
if(NOT S2C_FUZZ)
  add_executable(fuzz_make_seeds make_seeds.cpp fuzz_util.cpp ${S2C_FUZZ_GO2_SOURCES}
                                 ${S2C_FUZZ_CONFIG_SOURCES})
  target_link_libraries(fuzz_make_seeds PRIVATE s2c_filter s2c_policy s2c_trial s2c_nn ${S2C_FUZZ_LIBS_go2})
endif()
