#pragma once
namespace fg::fgctl {
// `fgctl topic list|echo|hz|pub`: the live topics of a domain, in the habits of `ros2 topic`.
int topic_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
