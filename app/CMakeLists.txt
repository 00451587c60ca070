add_executable(s2c main.cpp commands.cpp cmd_config.cpp cmd_sim.cpp cmd_trials.cpp)
target_link_libraries(s2c PRIVATE s2c_backend s2c_training s2c_hardware s2c_ui CLI11::CLI11)
