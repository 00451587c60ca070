# backend/trial: store (CRUD, overrides, crash recovery incl. SIGKILL), human
# metrics on synthetic tracks, exports and the report; and `s2c trials` end to end.
s2c_add_test(test_trial SOURCES test_store.cpp test_human_metrics.cpp test_export.cpp test_response.cpp
             LIBS s2c_trial SQLite::SQLite3 nlohmann_json::nlohmann_json)

s2c_add_test(test_trials_cli SOURCES test_trials_cli.cpp
             LIBS s2c_trial s2c_comm nlohmann_json::nlohmann_json)
target_compile_definitions(test_trials_cli PRIVATE S2C_EXE="${S2C_EXE}")
add_dependencies(test_trials_cli s2c)
