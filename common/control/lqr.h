#pragma once
// Discrete-time LQR: the DARE  P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q  and the gain
// K = (R + BᵀPB)⁻¹ BᵀPA, so that u = ū_v + K(x̄_v − x) is the PSC (29) and P the terminal cost of (28).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <stdexcept>

namespace fg::control {

template <int NX, int NU>
struct LqrSolution {
  Eigen::Matrix<double, NX, NX> P;
  Eigen::Matrix<double, NU, NX> K;
  double relative_residual = 0.0;  // ‖DARE(P) − P‖_F / max(1, ‖P‖_F)
  int iterations = 0;
};

template <int NX, int NU>
double dare_relative_residual(const Eigen::Matrix<double, NX, NX>& a, const Eigen::Matrix<double, NX, NU>& b,
                              const Eigen::Matrix<double, NX, NX>& q, const Eigen::Matrix<double, NU, NU>& r,
                              const Eigen::Matrix<double, NX, NX>& p) {
  const Eigen::Matrix<double, NU, NU> gram = r + b.transpose() * p * b;
  const Eigen::Matrix<double, NU, NX> bpa = b.transpose() * p * a;
  const Eigen::Matrix<double, NX, NX> rhs = a.transpose() * p * a - bpa.transpose() * gram.ldlt().solve(bpa) + q;
  return (rhs - p).norm() / std::max(1.0, p.norm());
}

// Structure-preserving doubling algorithm (Chu, Fan, Lin 2005): quadratic convergence to the
// stabilising solution when (A, B) is stabilisable and (A, Q^½) detectable; Q ⪰ 0, R ≻ 0.
template <int NX, int NU>
LqrSolution<NX, NU> solve_dare(const Eigen::Matrix<double, NX, NX>& a, const Eigen::Matrix<double, NX, NU>& b,
                               const Eigen::Matrix<double, NX, NX>& q, const Eigen::Matrix<double, NU, NU>& r,
                               int max_iterations = 100, double tolerance = 1e-14) {
  using MatX = Eigen::Matrix<double, NX, NX>;
  const Eigen::LLT<Eigen::Matrix<double, NU, NU>> r_llt(r);
  if (r_llt.info() != Eigen::Success) throw std::invalid_argument("solve_dare: R must be positive definite");
  if (!a.allFinite() || !b.allFinite() || !q.allFinite()) throw std::invalid_argument("solve_dare: non-finite data");
  MatX ak = a;
  MatX gk = b * r_llt.solve(b.transpose());  // G_0 = B R⁻¹ Bᵀ
  MatX hk = q;                               // H_0 = Q
  const MatX identity = MatX::Identity();
  LqrSolution<NX, NU> out;
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::PartialPivLU<MatX> w(identity + gk * hk);  // W_k = I + G_k H_k
    const MatX w_inv_a = w.solve(ak);
    const MatX w_inv_g = w.solve(gk);
    const MatX h_next = hk + ak.transpose() * hk * w_inv_a;  // H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k
    gk = gk + ak * w_inv_g * ak.transpose();                 // G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ
    ak = ak * w_inv_a;                                       // A_{k+1} = A_k W_k⁻¹ A_k
    const double change = (h_next - hk).norm() / std::max(1.0, h_next.norm());
    hk = h_next;
    out.iterations = it;
    if (!hk.allFinite()) throw std::runtime_error("solve_dare: diverged (is (A, B) stabilisable?)");
    if (change < tolerance) break;
  }
  out.P = 0.5 * (hk + hk.transpose());
  const Eigen::Matrix<double, NU, NU> gram = r + b.transpose() * out.P * b;
  out.K = gram.ldlt().solve(b.transpose() * out.P * a);
  out.relative_residual = dare_relative_residual<NX, NU>(a, b, q, r, out.P);
  return out;
}

}  // namespace fg::control
