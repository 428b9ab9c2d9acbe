#pragma once
// Every tuning number of the paper (section VI; docs/PAPER-NUMBERS.md), defaults = the paper.
#include <vector>

namespace fg::control {

// Which navigation field (23) moves v.
enum class NavigationFieldMode {
  kSummed,         // (24): repulsion and circulation summed over the obstacles within ζ
  kWorstCase,      // (25): only the worst-case obstacle j*
  kCommittedSide,  // beyond the paper (navigation_field.h): a way round chosen once and kept
};

struct CostTuning {
  std::vector<double> state_weights{200, 200, 20, 0, 0, 0};  // Q = diag(...) of (28), (31)
  std::vector<double> input_weights{2, 20};                  // R = diag(...)
  double slack_weight = 1e6;                                 // Rs = 1e6 I
  double terminal_input_weight_scale = 1.0;                  // the terminal LQR uses (scale · R) (Fig. 5)
};

struct GovernorTuning {
  double sample_time = 0.05;   // Ts of the FG and its prediction step [s]
  int prediction_steps = 100;  // N_FG = M − N of (21)
  // sdist scale per constraint kind (21d), (21e) ("a large factor of 50").
  double input_margin_scale = 50.0;
  double state_margin_scale = 50.0;
  double obstacle_margin_scale = 50.0;
  double terminal_energy_scale = 50.0;
  double obstacle_margin = 0.02;  // robustness margin around obstacles [m] (NMPC and FG)
  // Robustness margin inside the state bounds (|ẏ| <= ẏ_max − margin in the predictions). Not in the
  // paper: in the NMPC, whose constraints hold at its nodes, it covers the peaks between samples
  // (seen here: |ẏ| = 3.0006 m/s between samples with no margin); the DSM checks between samples
  // itself (inter_sample.h) and keeps the margin as robustness.
  double state_bound_margin = 0.01;
  // κ schedule of Algorithm 1 (lines 8, 18, 29, 35).
  double kappa_initial = 1.0;  // κ0
  double kappa_rate = 0.8;     // λ
  double kappa_min = 1e-3;     // κ̲ > 0
  double kappa_max = 1.0;      // κ̄
  int static_iterations = 5;   // l̄ (lines 12-18)
  // Navigation field (23)-(25).
  double nf_smoothing = 0.01;      // η [m]
  double nf_influence = 0.75;      // ζ [m]
  double nf_static_margin = 0.07;  // δ_o [m]: also the obstacle part of V_δ (4)
  double nf_circulation = 0.2;     // |α|; its sign is chosen per obstacle
  NavigationFieldMode nf_mode = NavigationFieldMode::kCommittedSide;
  // Beyond the paper, the committed-side mode: the circulation round a blocking obstacle (the paper's
  // |α| by default; docs/RESULTS.md has 0.5 measured beside it).
  double nf_boundary_circulation = 0.2;
  // V_δ (4) for box-constrained outputs: m_y(v) inside the boxes shrunk about their centre by δ.
  double static_box_margin_fraction = 0.07;
};

}  // namespace fg::control
