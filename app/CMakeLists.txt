add_executable(s2c main.cpp commands.cpp cmd_config.cpp cmd_sim.cpp cmd_train.cpp cmd_synthesize.cpp cmd_filter_eval.cpp cmd_experiment.cpp cmd_report.cpp cmd_trials.cpp)
target_link_libraries(s2c PRIVATE s2c_backend s2c_training s2c_hardware s2c_ui CLI11::CLI11)
target_sources(s2c PRIVATE cmd_go2_bridge.cpp cmd_go2_sim_port.cpp)  # Go2 driver (hardware/go2)
# `s2c bench`: Google Benchmark suites, one app/bench_NAME.cpp each (listed here and in cmd_bench.cpp).
find_package(benchmark REQUIRED)
target_sources(s2c PRIVATE cmd_bench.cpp bench_nn.cpp)
target_sources(s2c PRIVATE bench_env.cpp bench_raw.cpp bench_filter.cpp bench_walker.cpp)  # s2c bench env / filter / walker
target_link_libraries(s2c PRIVATE benchmark::benchmark)
target_sources(s2c PRIVATE cmd_ui.cpp cmd_ctl.cpp cmd_render.cpp bench_render.cpp)  # operator UI: s2c ui / ctl / render, bench render (ui/)
target_sources(s2c PRIVATE cmd_console.cpp cmd_twin.cpp cmd_deploy.cpp bench_console.cpp)  # console (backend/console, hardware/twin)
target_sources(s2c PRIVATE cmd_ckpt.cpp cmd_completion.cpp)  # s2c ckpt inspect/export; s2c completion (man pages, bash)
target_sources(s2c PRIVATE cmd_lcm.cpp)  # s2c lcm spy/echo/stats (backend/comm/json.h)
target_sources(s2c PRIVATE cmd_foxglove.cpp)  # s2c foxglove: the bus in Foxglove (backend/foxglove)
target_link_libraries(s2c PRIVATE s2c_foxglove)
# `s2c --version` prints the source revision: git describe, refreshed at every build (app/revision.cmake).
add_custom_target(s2c_revision BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/revision.cpp VERBATIM
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/revision.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/revision.cmake)
target_sources(s2c PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/revision.cpp)
add_dependencies(s2c s2c_revision)
target_sources(s2c PRIVATE cmd_walker.cpp)  # s2c walker train/eval (training/walker)
target_sources(s2c PRIVATE cmd_exploit.cpp)  # s2c exploit: a trained best response (training/exploit)
target_sources(s2c PRIVATE cmd_compare.cpp)  # s2c compare: two runs of one experiment within seed-level noise (training/eval/compare.h)
target_sources(s2c PRIVATE cmd_tracker.cpp bench_tracker.cpp)  # s2c tracker, bench tracker: the overhead-camera tracker (hardware/tracker)
target_link_libraries(s2c PRIVATE s2c_tracker)
