# backend/trial: the trial store (SQLite), human metrics (HPS/HPA) and the
# exports and report of hardware trials.
add_library(s2c_trial STATIC store.cpp sqlite.cpp human_metrics.cpp export.cpp response.cpp)
target_link_libraries(s2c_trial PUBLIC s2c_base PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
