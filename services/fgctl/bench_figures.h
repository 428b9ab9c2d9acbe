#pragma once
namespace fg::fgctl {
// `fgctl bench fig4`: state/input traces of FG-NMPC for each N (Fig. 4).
int bench_fig4(int argc, char** argv, int first);
// `fgctl bench fig5`: the terminal LQR's input penalty rescaled, with and without obstacles (Fig. 5).
int bench_fig5(int argc, char** argv, int first);
}  // namespace fg::fgctl
