#pragma once
namespace fg::fgctl {
// `fgctl run`: the four services as separate processes over DDS, recorded and reported.
int run_command(int argc, char** argv, int first);
// `fgctl record`: joins a running system and records every topic.
int record_command(int argc, char** argv, int first);
// `fgctl report RECORD`: summary, trajectory and figures rebuilt from a record alone.
int report_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
