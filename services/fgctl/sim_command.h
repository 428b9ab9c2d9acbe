#pragma once
namespace fg::fgctl {
// `fgctl sim`: the closed loop in one process. Returns an exit code of fg::cli::ExitCode.
int sim_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
