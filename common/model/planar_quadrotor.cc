#include "common/model/planar_quadrotor.h"

#include <stdexcept>
#include <string>

namespace fg::model {
namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("planar quadrotor: " + what);
}
}  // namespace

void validate(const PlanarQuadrotorParameters& p) {
  require(std::isfinite(p.mass) && p.mass > 0.0, "mass must be finite and > 0");
  require(std::isfinite(p.inertia) && p.inertia > 0.0, "inertia must be finite and > 0");
  require(std::isfinite(p.gravity) && p.gravity >= 0.0, "gravity must be finite and >= 0");
  require(std::isfinite(p.thrust_min) && std::isfinite(p.thrust_max) && p.thrust_min < p.thrust_max,
          "thrust bounds must be finite with thrust_min < thrust_max");
  require(p.thrust_min <= p.mass * p.gravity && p.mass * p.gravity <= p.thrust_max,
          "hover thrust m g must lie within the thrust bounds");
  require(std::isfinite(p.torque_min) && std::isfinite(p.torque_max) && p.torque_min < 0.0 && p.torque_max > 0.0,
          "torque bounds must be finite with torque_min < 0 < torque_max");
  require(std::isfinite(p.lateral_speed_max) && p.lateral_speed_max > 0.0, "lateral_speed_max must be finite and > 0");
  require(std::isfinite(p.collision_radius) && p.collision_radius > 0.0, "collision_radius must be finite and > 0");
}

PlanarQuadrotor::PlanarQuadrotor(const PlanarQuadrotorParameters& parameters) : p_(parameters) {
  validate(p_);
  state_bounds_.push_back({kYDot, -p_.lateral_speed_max, p_.lateral_speed_max, "ydot"});
}

PlanarQuadrotor::State PlanarQuadrotor::equilibrium_state(const Reference& v) const {
  State x = State::Zero();
  x(kY) = v(0);
  x(kZ) = v(1);
  return x;
}

PlanarQuadrotor::Input PlanarQuadrotor::equilibrium_input(const Reference&) const {
  return {p_.mass * p_.gravity, 0.0};
}

PlanarQuadrotor::Reference PlanarQuadrotor::equilibrium_output(const Reference& v) const { return v; }

PlanarQuadrotor::Reference PlanarQuadrotor::reference_of_state(const State& x) const { return {x(kY), x(kZ)}; }

Eigen::Matrix<double, 3, PlanarQuadrotor::kStates> PlanarQuadrotor::position_jacobian(const State&) const {
  Eigen::Matrix<double, 3, kStates> j = Eigen::Matrix<double, 3, kStates>::Zero();
  j(0, kY) = 1.0;
  j(1, kZ) = 1.0;
  return j;
}

}  // namespace fg::model
