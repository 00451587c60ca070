# backend/trial: store (CRUD, overrides, crash recovery incl. SIGKILL), human
# metrics on synthetic tracks, exports and the report; and `s2c trials` end to end.
s2c_add_test(test_trial SOURCES test_store.cpp test_human_metrics.cpp test_export.cpp test_response.cpp
             LIBS s2c_trial SQLite::SQLite3 nlohmann_json::nlohmann_json)

s2c_add_test(test_trials_cli SOURCES test_trials_cli.cpp
             LIBS s2c_trial s2c_comm nlohmann_json::nlohmann_json)
target_compile_definitions(test_trials_cli PRIVATE S2C_EXE="${S2C_EXE}")
add_dependencies(test_trials_cli s2c)

# `s2c trials export-log` (round logs as MCAP): the CLI end to end, and the
# reference reader test: `mcap_npm_install` (a fixture: npm installs the pinned
# @mcap/core into the build folder) then `mcap_reference_reader` plays a console
# round on memq://, exports it and reads it with @mcap/core's stream and indexed
# readers (tests/trial/mcap_read.mjs) against the LCM log. nodejs and npm come
# from scripts/install-deps.sh.
find_program(S2C_NODE_EXE node)
find_program(S2C_NPM_EXE npm)
set(S2C_NPM_MCAP ${PROJECT_BINARY_DIR}/npm-mcap)
set(S2C_MCAP_CORE_VERSION 2.2.2)
add_executable(test_trials_mcap test_trials_mcap.cpp)
target_link_libraries(test_trials_mcap PRIVATE s2c_trial s2c_mcap nlohmann_json::nlohmann_json GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(test_trials_mcap PRIVATE S2C_EXE="${S2C_EXE}" S2C_NODE="${S2C_NODE_EXE}"
                           S2C_NPM_MCAP="${S2C_NPM_MCAP}")
add_dependencies(test_trials_mcap s2c)
gtest_discover_tests(test_trials_mcap TEST_FILTER "-McapReference.*" PROPERTIES LABELS e2e TIMEOUT 300
                     DISCOVERY_TIMEOUT 60)
add_test(NAME mcap_npm_install
         COMMAND ${S2C_NPM_EXE} install --prefix ${S2C_NPM_MCAP} --no-audit --no-fund --prefer-offline
                 @mcap/core@${S2C_MCAP_CORE_VERSION})
set_tests_properties(mcap_npm_install PROPERTIES FIXTURES_SETUP mcap_npm LABELS npm TIMEOUT 300)
add_test(NAME mcap_reference_reader COMMAND test_trials_mcap --gtest_filter=McapReference.*)
set_tests_properties(mcap_reference_reader PROPERTIES FIXTURES_REQUIRED mcap_npm LABELS e2e-npm TIMEOUT 180)
