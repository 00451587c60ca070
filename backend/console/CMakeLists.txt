# backend/console: the live console — round state machine, 50 Hz control loop
# with deadline monitoring, state estimation from ROBOT_STATE + TRACKER_POSE,
# watchdog, methods from a deploy folder, background jobs.
add_library(s2c_console STATIC
  console.cpp controller.cpp estimator.cpp io_worker.cpp methods.cpp round_machine.cpp timing.cpp jobs.cpp
  synthetic.cpp)
target_link_libraries(s2c_console PUBLIC s2c_comm s2c_trial s2c_sim s2c_filter s2c_policy s2c_game
                      s2c_base PRIVATE nlohmann_json::nlohmann_json)
