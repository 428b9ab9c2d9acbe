#pragma once
// `fgctl bench convergence`: every NMPC solve of FG-NMPC in closed loop on Fig. 3 and seeded arrival
// worlds, per horizon and per Hessian of the SQP's QPs: converged share, iterations, time, KKT residual.
namespace fg::fgctl {

int bench_convergence(int argc, char** argv, int first);

}  // namespace fg::fgctl
