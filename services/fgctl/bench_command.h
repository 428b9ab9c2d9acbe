#pragma once
namespace fg::fgctl {
// `fgctl bench table1|fig4|fig5`: the paper's Table I, Fig. 4 and Fig. 5 reproduced in one process,
// written as Markdown/CSV (and figures) and, with --results, into docs/RESULTS.md. Returns an exit
// code of fg::cli::ExitCode (4 if any run violated a constraint).
int bench_command(int argc, char** argv, int first);
}  // namespace fg::fgctl
