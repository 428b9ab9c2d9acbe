#pragma once
namespace fg::fgctl {
// `fgctl bench services`: the services over DDS beside the in-process loop (added cycle time, peak RSS).
int bench_services(int argc, char** argv, int first);
}  // namespace fg::fgctl
