#include "app/commands.h"

namespace s2c::app {

static int g_exit_code = 0;
void set_exit_code(int code) { g_exit_code = code; }
int exit_code() { return g_exit_code; }

void add_config_options(CLI::App* cmd, ConfigOptions& o, const std::string& what) {
  cmd->add_option("--config", o.file, "YAML file with " + what + " (every key has a default)");
  cmd->add_option("--set", o.sets, "override one key: --set key.path=value (repeatable)");
}

// One line per subcommand (declaration here, definition in app/cmd_NAME.cpp).
void add_config_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_synthesize_command(CLI::App& app);
void add_filter_eval_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_go2_bridge_command(CLI::App& app);
void add_go2_sim_port_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_trials_command(CLI::App& app);
void add_ui_commands(CLI::App& app);  // ui, ctl, render (app/cmd_ui.cpp)
void add_console_command(CLI::App& app);
void add_twin_command(CLI::App& app);
void add_deploy_command(CLI::App& app);
void add_ckpt_command(CLI::App& app);        // app/cmd_ckpt.cpp
void add_completion_command(CLI::App& app);  // app/cmd_completion.cpp
void add_lcm_command(CLI::App& app);         // app/cmd_lcm.cpp
void add_walker_command(CLI::App& app);      // app/cmd_walker.cpp
void add_exploit_command(CLI::App& app);     // app/cmd_exploit.cpp
void add_compare_command(CLI::App& app);     // app/cmd_compare.cpp
void add_foxglove_command(CLI::App& app);    // app/cmd_foxglove.cpp
void add_tracker_command(CLI::App& app);     // app/cmd_tracker.cpp
void add_plan_command(CLI::App& app);        // app/cmd_plan.cpp

void add_all_commands(CLI::App& app) {
  add_bench_command(app);
  add_sim_command(app);
  add_synthesize_command(app);
  add_filter_eval_command(app);
  add_experiment_command(app);
  add_plan_command(app);
  add_train_command(app);
  add_exploit_command(app);
  add_config_command(app);
  add_report_command(app);
  add_compare_command(app);
  add_go2_bridge_command(app);
  add_go2_sim_port_command(app);
  add_trials_command(app);
  add_ui_commands(app);
  add_console_command(app);
  add_twin_command(app);
  add_deploy_command(app);
  add_ckpt_command(app);
  add_completion_command(app);
  add_lcm_command(app);
  add_foxglove_command(app);
  add_walker_command(app);
  add_tracker_command(app);
}

}  // namespace s2c::app
