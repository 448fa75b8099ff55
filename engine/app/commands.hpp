#pragma once
// Entry points of the `bws` subcommands. Each takes the arguments after the
// subcommand name and returns the process exit code; usage errors throw
// app::UsageError, runtime failures throw std::exception.

#include <string>
#include <vector>

namespace bws::app {

int cmd_simulate(const std::vector<std::string>& args);
int cmd_kinematics(const std::vector<std::string>& args);
int cmd_dataset(const std::vector<std::string>& args);
int cmd_train(const std::vector<std::string>& args);
int cmd_eval(const std::vector<std::string>& args);
int cmd_adapt(const std::vector<std::string>& args);
int cmd_estimate(const std::vector<std::string>& args);
int cmd_can(const std::vector<std::string>& args);
int cmd_identify(const std::vector<std::string>& args);
int cmd_sim_drive(const std::vector<std::string>& args);
int cmd_sim_rig(const std::vector<std::string>& args);
int cmd_protocol(const std::vector<std::string>& args);
int cmd_run(const std::vector<std::string>& args);
int cmd_check(const std::vector<std::string>& args);
int cmd_sessions(const std::vector<std::string>& args);
int cmd_export(const std::vector<std::string>& args);
int cmd_replay(const std::vector<std::string>& args);
int cmd_analyze(const std::vector<std::string>& args);
int cmd_report(const std::vector<std::string>& args);
int cmd_monitor(const std::vector<std::string>& args);
int cmd_console(const std::vector<std::string>& args);

}  // namespace bws::app
