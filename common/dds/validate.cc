#include "common/dds/validate.h"

#include <cmath>
#include <string>
#include <vector>

namespace fg::dds {
namespace {

constexpr double kQuaternionTolerance = 1e-6;
constexpr std::size_t kMinPolytopeVertices = 3;

// A field's path ("obstacles[3].center[1]"), spelled out only when a check on it fails: a valid
// sample costs no string. It refers to its parent, so it lives no longer than the expression that
// names it.
class Field {
 public:
  Field(const char* name) : name_(name) {}  // NOLINT(google-explicit-constructor): a top-level field
  Field(const Field& parent, const char* member) : parent_(&parent), name_(member) {}
  Field(const Field& parent, std::size_t index) : parent_(&parent), index_(index) {}

  std::string str() const {
    std::string head = parent_ != nullptr ? parent_->str() : std::string();
    if (name_ == nullptr) return head + "[" + std::to_string(index_) + "]";
    return head.empty() ? std::string(name_) : head + "." + name_;
  }

 private:
  const Field* parent_ = nullptr;
  const char* name_ = nullptr;  // null: an element of the parent, at index_
  std::size_t index_ = 0;
};

// Collects the first violation; every check after it is a no-op.
class Check {
 public:
  explicit Check(std::string* why) : why_(why) {}

  bool ok() const { return ok_; }

  void fail(const Field& field, const std::string& problem) {
    if (!ok_) return;
    ok_ = false;
    if (why_ != nullptr) *why_ = field.str() + ": " + problem;
  }

  void finite(double value, const Field& field) {
    if (!std::isfinite(value)) fail(field, "not finite (" + std::to_string(value) + ")");
  }
  void not_nan(double value, const Field& field) {
    if (std::isnan(value)) fail(field, "NaN");
  }
  void finite_non_negative(double value, const Field& field) {
    finite(value, field);
    if (value < 0.0) fail(field, "negative (" + std::to_string(value) + ")");
  }
  template <class Container>
  void all_finite(const Container& values, const Field& field) {
    for (std::size_t i = 0; i < values.size() && ok_; ++i) finite(values[i], Field(field, i));
  }
  void non_negative(long long value, const Field& field) {
    if (value < 0) fail(field, "negative (" + std::to_string(value) + ")");
  }
  void in_range(long long value, long long low, long long high, const Field& field) {
    if (value < low || value > high)
      fail(field, std::to_string(value) + " outside " + std::to_string(low) + ".." + std::to_string(high));
  }
  void at_most(std::size_t size, int bound, const Field& field) {
    if (size > static_cast<std::size_t>(bound))
      fail(field, "size " + std::to_string(size) + " exceeds its bound " + std::to_string(bound));
  }
  void size_is(std::size_t size, long long expected, const Field& field, const char* rule) {
    if (static_cast<long long>(size) != expected)
      fail(field, "size " + std::to_string(size) + ", expected " + rule + " = " + std::to_string(expected));
  }
  template <class E>
  void enumerator(E value, const Field& field) {
    const auto raw = static_cast<std::int64_t>(value);
    if (!enum_from_wire<E>(raw).has_value())
      fail(field, "enum value " + std::to_string(raw) + " is no enumerator (0.." +
                      std::to_string(EnumCount<E>::value - 1) + ")");
  }
  void text(const std::string& value, int bound, const Field& field) {
    at_most(value.size(), bound, field);
    for (const char c : value) {
      if (c == '\0') {
        fail(field, "contains a NUL character");
        return;
      }
    }
  }
  void vehicle_id(const std::string& value) {
    if (value.empty()) fail("vehicle_id", "empty");
    text(value, bounds::kMaxVehicleId, "vehicle_id");
    for (const char c : value) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) {
        fail("vehicle_id", "contains a control character");
        return;
      }
    }
  }

 private:
  std::string* why_;
  bool ok_ = true;
};

void check_dims(Check& c, std::int32_t horizon, std::int32_t state_dim, std::int32_t input_dim) {
  c.in_range(horizon, 1, bounds::kMaxHorizon, "horizon");
  c.in_range(state_dim, 1, bounds::kMaxStateDim, "state_dim");
  c.in_range(input_dim, 1, bounds::kMaxInputDim, "input_dim");
}

// Flat stage-major trajectories of N + 1 states and N inputs.
void check_trajectories(Check& c, std::int32_t horizon, std::int32_t state_dim, std::int32_t input_dim,
                        const std::vector<double>& states, const std::vector<double>& inputs, const char* states_field,
                        const char* inputs_field) {
  c.at_most(states.size(), bounds::kMaxTrajStates, states_field);
  c.at_most(inputs.size(), bounds::kMaxTrajInputs, inputs_field);
  if (!c.ok()) return;
  c.size_is(states.size(), (static_cast<long long>(horizon) + 1) * state_dim, states_field,
            "(horizon + 1) * state_dim");
  c.size_is(inputs.size(), static_cast<long long>(horizon) * input_dim, inputs_field, "horizon * input_dim");
  c.all_finite(states, states_field);
  c.all_finite(inputs, inputs_field);
}

void check_dsm(Check& c, const DsmParts& dsm, const Field& field) {
  c.not_nan(dsm.value, Field(field, "value"));
  c.not_nan(dsm.trajectory, Field(field, "trajectory"));
  c.not_nan(dsm.terminal_energy, Field(field, "terminal_energy"));
  c.not_nan(dsm.obstacles, Field(field, "obstacles"));
  c.not_nan(dsm.energy, Field(field, "energy"));
  c.not_nan(dsm.energy_max, Field(field, "energy_max"));
  c.non_negative(dsm.critical_step, Field(field, "critical_step"));
}

bool check_obstacle(Check& c, const Obstacle& o, const Field& field) {
  c.enumerator(o.kind, Field(field, "kind"));
  c.all_finite(o.center, Field(field, "center"));
  c.finite(o.radius, Field(field, "radius"));
  c.all_finite(o.extent, Field(field, "extent"));
  c.all_finite(o.orientation, Field(field, "orientation"));
  const Field vertices(field, "vertices");
  c.at_most(o.vertices.size(), bounds::kMaxVertices, vertices);
  for (std::size_t i = 0; i < o.vertices.size() && c.ok(); ++i) c.all_finite(o.vertices[i], Field(vertices, i));
  if (!c.ok()) return false;
  const auto& q = o.orientation;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > kQuaternionTolerance)
    c.fail(Field(field, "orientation"), "not a unit quaternion (norm " + std::to_string(norm) + ")");
  const bool positive_extent = o.extent[0] > 0.0 && o.extent[1] > 0.0 && o.extent[2] > 0.0;
  switch (o.kind) {
    case ShapeKind::kSphere:
      if (!(o.radius > 0.0)) c.fail(Field(field, "radius"), "a sphere needs a positive radius");
      break;
    case ShapeKind::kEllipsoid:
      if (!positive_extent) c.fail(Field(field, "extent"), "an ellipsoid needs positive semi-axes");
      break;
    case ShapeKind::kBox:
      if (!positive_extent) c.fail(Field(field, "extent"), "a box needs positive side lengths");
      break;
    case ShapeKind::kConvexPolytope:
      if (o.vertices.size() < kMinPolytopeVertices)
        c.fail(vertices, "a convex polytope needs at least " + std::to_string(kMinPolytopeVertices) +
                             " vertices, got " + std::to_string(o.vertices.size()));
      break;
  }
  if (o.kind != ShapeKind::kConvexPolytope && !o.vertices.empty())
    c.fail(vertices, "only a convex polytope has vertices");
  return c.ok();
}

}  // namespace

bool validate(const PlantState& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  c.finite(msg.sim_time_s, "sim_time_s");
  if (msg.x.empty()) c.fail("x", "empty");
  c.at_most(msg.x.size(), bounds::kMaxStateDim, "x");
  c.at_most(msg.u_applied.size(), bounds::kMaxInputDim, "u_applied");
  c.all_finite(msg.x, "x");
  c.all_finite(msg.u_applied, "u_applied");
  return c.ok();
}

bool validate(const ControlCommand& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  if (msg.u.empty()) c.fail("u", "empty");
  c.at_most(msg.u.size(), bounds::kMaxInputDim, "u");
  c.all_finite(msg.u, "u");
  c.all_finite(msg.v, "v");
  c.enumerator(msg.source, "source");
  c.at_most(msg.backup_states.size(), bounds::kMaxTrajStates, "backup_states");
  c.at_most(msg.backup_inputs.size(), bounds::kMaxTrajInputs, "backup_inputs");
  c.all_finite(msg.backup_states, "backup_states");
  c.all_finite(msg.backup_inputs, "backup_inputs");
  // M steps of u's dimension, and M + 1 states of one dimension within bounds.
  if (!msg.u.empty() && msg.backup_inputs.size() % msg.u.size() != 0)
    c.fail("backup_inputs", "not a whole number of inputs of u's dimension");
  const std::size_t steps = msg.u.empty() ? 0 : msg.backup_inputs.size() / msg.u.size();
  if (msg.backup_inputs.empty() != msg.backup_states.empty() ||
      (steps > 0 && (msg.backup_states.size() % (steps + 1) != 0 ||
                     msg.backup_states.size() / (steps + 1) > static_cast<std::size_t>(bounds::kMaxStateDim))))
    c.fail("backup_states", "not M + 1 states for the M inputs of backup_inputs");
  return c.ok();
}

bool validate(const TargetReference& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  c.all_finite(msg.r, "r");
  c.finite(msg.requested_at_s, "requested_at_s");
  return c.ok();
}

bool validate(const Obstacle& msg, std::string* why) {
  Check c(why);
  return check_obstacle(c, msg, "obstacle");
}

bool validate(const ObstacleMap& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.finite_non_negative(msg.vehicle_radius, "vehicle_radius");
  c.finite_non_negative(msg.sensing_radius, "sensing_radius");
  c.all_finite(msg.sensed_at, Field("sensed_at"));
  c.at_most(msg.obstacles.size(), bounds::kMaxObstacles, "obstacles");
  const Field obstacles("obstacles");
  for (std::size_t i = 0; i < msg.obstacles.size() && c.ok(); ++i)
    check_obstacle(c, msg.obstacles[i], Field(obstacles, i));
  return c.ok();
}

bool validate(const NmpcRequest& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  check_dims(c, msg.horizon, msg.state_dim, msg.input_dim);
  if (!c.ok()) return false;
  c.size_is(msg.x.size(), msg.state_dim, "x", "state_dim");
  c.all_finite(msg.x, "x");
  c.all_finite(msg.v, "v");
  check_trajectories(c, msg.horizon, msg.state_dim, msg.input_dim, msg.warm_states, msg.warm_inputs, "warm_states",
                     "warm_inputs");
  c.finite(msg.deadline_s, "deadline_s");
  if (msg.deadline_s <= 0.0) c.fail("deadline_s", "not positive (" + std::to_string(msg.deadline_s) + ")");
  return c.ok();
}

// A solved answer carries full trajectories; an unsolved one may carry none (empty) or full ones.
bool validate(const NmpcSolution& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  c.enumerator(msg.status, "status");
  c.text(msg.reason, bounds::kMaxText, "reason");
  c.non_negative(msg.sqp_iterations, "sqp_iterations");
  c.non_negative(msg.qp_iterations, "qp_iterations");
  c.finite_non_negative(msg.solve_time_s, "solve_time_s");
  c.not_nan(msg.kkt_residual, "kkt_residual");
  if (!c.ok()) return false;
  const bool carries_trajectories = msg.solved || !msg.states.empty() || !msg.inputs.empty();
  if (carries_trajectories) {
    check_dims(c, msg.horizon, msg.state_dim, msg.input_dim);
    if (!c.ok()) return false;
    check_trajectories(c, msg.horizon, msg.state_dim, msg.input_dim, msg.states, msg.inputs, "states", "inputs");
  } else {
    c.in_range(msg.horizon, 0, bounds::kMaxHorizon, "horizon");
    c.in_range(msg.state_dim, 0, bounds::kMaxStateDim, "state_dim");
    c.in_range(msg.input_dim, 0, bounds::kMaxInputDim, "input_dim");
  }
  return c.ok();
}

bool validate(const GovernorStatus& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  c.all_finite(msg.v, "v");
  c.all_finite(msg.r, "r");
  c.finite(msg.kappa, "kappa");
  check_dsm(c, msg.dsm, "dsm");
  check_dsm(c, msg.dsm_candidate, "dsm_candidate");
  c.enumerator(msg.decision, "decision");
  c.text(msg.reason, bounds::kMaxText, "reason");
  c.enumerator(msg.source, "source");
  c.non_negative(msg.static_iterations, "static_iterations");
  c.non_negative(msg.sqp_iterations, "sqp_iterations");
  c.finite_non_negative(msg.governor_time_s, "governor_time_s");
  c.finite_non_negative(msg.nmpc_time_s, "nmpc_time_s");
  c.finite(msg.transport_time_s, "transport_time_s");
  c.finite_non_negative(msg.total_time_s, "total_time_s");
  return c.ok();
}

bool validate(const SafetyStatus& msg, std::string* why) {
  Check c(why);
  c.vehicle_id(msg.vehicle_id);
  c.non_negative(msg.seq, "seq");
  c.finite(msg.sim_time_s, "sim_time_s");
  c.not_nan(msg.min_clearance_m, "min_clearance_m");
  if (msg.nearest_obstacle < -1) c.fail("nearest_obstacle", "below -1 (" + std::to_string(msg.nearest_obstacle) + ")");
  return c.ok();
}

}  // namespace fg::dds
