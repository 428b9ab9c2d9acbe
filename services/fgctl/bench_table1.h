#pragma once
namespace fg::fgctl {
// `fgctl bench table1`: ERG+PSC and FG-NMPC for each N, Table I beside the paper's.
int bench_table1(int argc, char** argv, int first);
}  // namespace fg::fgctl
