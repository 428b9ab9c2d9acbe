#pragma once
// The planar quadrotor of (26): x = [y, z, φ, ẏ, ż, φ̇], u = [T, τ], v = [v_y, v_z].
// It flies in the world plane spanned by the first two world axes: position (y, z) -> (y, z, 0).
#include "common/model/vehicle_model.h"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace fg::model {

struct PlanarQuadrotorParameters {
  double mass = 2.0;        // m [kg]
  double inertia = 0.0417;  // J [kg m²]
  double gravity = 9.81;    // g [m/s²]
  double thrust_min = 0.0;  // T bounds [N] (27)
  double thrust_max = 40.0;
  double torque_min = -5.0;  // τ bounds [N m] (27)
  double torque_max = 5.0;
  double lateral_speed_max = 3.0;   // |ẏ| <= ẏ_max [m/s] (27)
  double collision_radius = 0.375;  // R_UAV [m]
};

// Throws std::invalid_argument naming the first bad parameter.
void validate(const PlanarQuadrotorParameters& p);

class PlanarQuadrotor {
 public:
  static constexpr int kStates = 6;
  static constexpr int kInputs = 2;
  static constexpr int kReference = 2;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Input = Eigen::Matrix<double, kInputs, 1>;
  using Reference = Eigen::Matrix<double, kReference, 1>;

  enum StateIndex { kY = 0, kZ = 1, kPhi = 2, kYDot = 3, kZDot = 4, kPhiDot = 5 };
  enum InputIndex { kThrust = 0, kTorque = 1 };

  explicit PlanarQuadrotor(const PlanarQuadrotorParameters& parameters = {});

  const PlanarQuadrotorParameters& parameters() const { return p_; }

  // (26): ẋ = [ẏ, ż, φ̇, −T sin φ / m, T cos φ / m − g, τ / J].
  template <class S>
  Eigen::Matrix<S, kStates, 1> derivative(const Eigen::Matrix<S, kStates, 1>& x,
                                          const Eigen::Matrix<S, kInputs, 1>& u) const {
    using std::cos;
    using std::sin;
    Eigen::Matrix<S, kStates, 1> dx;
    dx(kY) = x(kYDot);
    dx(kZ) = x(kZDot);
    dx(kPhi) = x(kPhiDot);
    dx(kYDot) = -u(kThrust) * sin(x(kPhi)) / p_.mass;
    dx(kZDot) = u(kThrust) * cos(x(kPhi)) / p_.mass - p_.gravity;
    dx(kPhiDot) = u(kTorque) / p_.inertia;
    return dx;
  }

  State equilibrium_state(const Reference& v) const;       // m_x (3a): [v_y, v_z, 0, 0, 0, 0]
  Input equilibrium_input(const Reference& v) const;       // m_u (3b): [m g, 0]
  Reference equilibrium_output(const Reference& v) const;  // m_z (3c): the position
  Reference reference_of_state(const State& x) const;      // m_x^{-1}: the position of x

  Eigen::Vector3d position(const State& x) const { return {x(kY), x(kZ), 0.0}; }
  Eigen::Matrix<double, 3, kStates> position_jacobian(const State& x) const;
  Eigen::Vector3d reference_position(const Reference& v) const { return {v(0), v(1), 0.0}; }
  Reference reference_from_position(const Eigen::Vector3d& p) const { return {p(0), p(1)}; }

  Input input_lower() const { return {p_.thrust_min, p_.torque_min}; }
  Input input_upper() const { return {p_.thrust_max, p_.torque_max}; }
  const std::vector<StateBound>& state_bounds() const { return state_bounds_; }
  double collision_radius() const { return p_.collision_radius; }

 private:
  PlanarQuadrotorParameters p_;
  std::vector<StateBound> state_bounds_;
};

}  // namespace fg::model
