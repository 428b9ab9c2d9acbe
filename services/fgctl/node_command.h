#pragma once
namespace fg::fgctl {
// `fgctl node list`: the participants (services) on the domain, by DDS discovery.
int node_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
