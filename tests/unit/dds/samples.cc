#include "tests/unit/dds/samples.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace fg::dds::testing {
namespace {

// Distinct values: every call gives the next one.
class Distinct {
 public:
  explicit Distinct(double start) : next_(start) {}
  double operator()() {
    next_ += 0.125;
    return next_;
  }
  std::vector<double> values(std::size_t n) {
    std::vector<double> out(n);
    for (auto& v : out) v = (*this)();
    return out;
  }
  Vec3 vec3() { return {(*this)(), (*this)(), (*this)()}; }

 private:
  double next_;
};

class Description {
 public:
  Description& field(const char* name, double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    out_ << name << '=' << text << ' ';
    return *this;
  }
  Description& field(const char* name, long long v) {
    out_ << name << '=' << v << ' ';
    return *this;
  }
  Description& field(const char* name, const std::string& v) {
    out_ << name << "='" << v << "' ";
    return *this;
  }
  template <class Container>
  Description& list(const char* name, const Container& values) {
    out_ << name << "=[";
    for (const double v : values) field("", v);
    out_ << "] ";
    return *this;
  }
  Description& dsm(const char* name, const DsmParts& d) {
    out_ << name << "{";
    field("value", d.value).field("trajectory", d.trajectory).field("terminal_energy", d.terminal_energy);
    field("obstacles", d.obstacles).field("energy", d.energy).field("energy_max", d.energy_max);
    field("critical_step", static_cast<long long>(d.critical_step));
    out_ << "} ";
    return *this;
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

long long as_int(bool b) { return b ? 1 : 0; }
template <class E>
long long as_int(E e) {
  return static_cast<long long>(e);
}

Obstacle obstacle(ShapeKind kind, std::uint32_t id, Distinct& d) {
  Obstacle o;
  o.id = id;
  o.kind = kind;
  o.center = d.vec3();
  o.radius = d();
  o.extent = d.vec3();
  const double half = 0.5;
  o.orientation = {half, half, -half, half};
  if (kind == ShapeKind::kConvexPolytope) {
    for (int i = 0; i < 8; ++i) o.vertices.push_back(d.vec3());
  }
  return o;
}

}  // namespace

PlantState plant_state_sample() {
  Distinct d(1.0);
  PlantState m;
  m.vehicle_id = "quad-plant";
  m.run_id = 0x1F000000000001ULL;
  m.seq = 101;
  m.sim_time_s = d();
  m.x = d.values(6);
  m.u_applied = d.values(2);
  return m;
}

ControlCommand control_command_sample() {
  Distinct d(2.0);
  ControlCommand m;
  m.vehicle_id = "quad-command";
  m.run_id = 0x2F000000000002ULL;
  m.seq = 202;
  m.u = d.values(2);
  m.v = d.vec3();
  m.source = CommandSource::kFallback;
  m.backup_states = d.values(18);  // M = 2 steps of a 6-state model
  m.backup_inputs = d.values(4);
  return m;
}

TargetReference target_reference_sample() {
  Distinct d(3.0);
  TargetReference m;
  m.vehicle_id = "quad-target";
  m.run_id = 0x3F000000000003ULL;
  m.seq = 303;
  m.r = d.vec3();
  m.requested_at_s = d();
  return m;
}

ObstacleMap obstacle_map_sample() {
  Distinct d(4.0);
  ObstacleMap m;
  m.vehicle_id = "quad-map";
  m.run_id = 0x4F000000000004ULL;
  m.version = 404;
  m.vehicle_radius = d();
  m.obstacles = {obstacle(ShapeKind::kSphere, 11, d), obstacle(ShapeKind::kEllipsoid, 12, d),
                 obstacle(ShapeKind::kBox, 13, d), obstacle(ShapeKind::kConvexPolytope, 14, d)};
  m.sensing_radius = d();
  m.sensed_at = {d(), d(), d()};
  return m;
}

ObstacleMap large_obstacle_map(int obstacles) {
  Distinct d(5.0);
  ObstacleMap m;
  m.vehicle_id = "quad-large-map";
  m.run_id = 0x5F000000000005ULL;
  m.version = 505;
  m.vehicle_radius = d();
  for (int i = 0; i < obstacles; ++i) {
    m.obstacles.push_back(
        obstacle(static_cast<ShapeKind>(i % kShapeKindCount), static_cast<std::uint32_t>(1000 + i), d));
  }
  return m;
}

NmpcRequest nmpc_request_sample() {
  Distinct d(6.0);
  NmpcRequest m;
  m.vehicle_id = "quad-request";
  m.run_id = 0x6F000000000006ULL;
  m.seq = 606;
  m.map_version = 607;
  m.horizon = 3;
  m.state_dim = 6;
  m.input_dim = 2;
  m.x = d.values(6);
  m.v = d.vec3();
  m.warm_states = d.values(4 * 6);
  m.warm_inputs = d.values(3 * 2);
  m.deadline_s = d();
  return m;
}

NmpcSolution nmpc_solution_sample() {
  Distinct d(7.0);
  NmpcSolution m;
  m.vehicle_id = "quad-solution";
  m.run_id = 0x7F000000000007ULL;
  m.seq = 707;
  m.status = SolverStatus::kIterationLimit;
  m.solved = true;
  m.reason = "iteration limit, best iterate kept";
  m.map_version = 708;
  m.horizon = 4;
  m.state_dim = 6;
  m.input_dim = 2;
  m.sqp_iterations = 9;
  m.qp_iterations = 31;
  m.solve_time_s = d();
  m.kkt_residual = d();
  m.states = d.values(5 * 6);
  m.inputs = d.values(4 * 2);
  return m;
}

GovernorStatus governor_status_sample() {
  Distinct d(8.0);
  auto dsm = [&d](std::int32_t step) {
    DsmParts p;
    p.value = d();
    p.trajectory = d();
    p.terminal_energy = d();
    p.obstacles = d();
    p.energy = d();
    p.energy_max = d();
    p.critical_step = step;
    return p;
  };
  GovernorStatus m;
  m.vehicle_id = "quad-governor";
  m.run_id = 0x8F000000000008ULL;
  m.seq = 808;
  m.v = d.vec3();
  m.r = d.vec3();
  m.kappa = d();
  m.dsm = dsm(17);
  m.dsm_candidate = dsm(23);
  m.candidate_evaluated = true;
  m.decision = Decision::kDynamicCheckFailed;
  m.reason = "DSM of the candidate negative at step 23";
  m.source = CommandSource::kPsc;
  m.static_iterations = 4;
  m.sqp_iterations = 6;
  m.governor_time_s = d();
  m.nmpc_time_s = d();
  m.transport_time_s = d();
  m.total_time_s = d();
  return m;
}

SafetyStatus safety_status_sample() {
  Distinct d(9.0);
  SafetyStatus m;
  m.vehicle_id = "quad-safety";
  m.run_id = 0x9F000000000009ULL;
  m.seq = 909;
  m.sim_time_s = d();
  m.min_clearance_m = d();
  m.nearest_obstacle = 12;
  m.clearance_violated = true;
  m.state_bound_violated = true;
  m.input_bound_violated = true;
  return m;
}

std::string describe(const PlantState& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .field("sim_time_s", m.sim_time_s)
      .list("x", m.x)
      .list("u_applied", m.u_applied)
      .str();
}

std::string describe(const ControlCommand& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .list("u", m.u)
      .list("v", m.v)
      .field("source", as_int(m.source))
      .list("backup_states", m.backup_states)
      .list("backup_inputs", m.backup_inputs)
      .str();
}

std::string describe(const TargetReference& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .list("r", m.r)
      .field("requested_at_s", m.requested_at_s)
      .str();
}

std::string describe(const ObstacleMap& m) {
  Description out;
  out.field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("version", static_cast<long long>(m.version))
      .field("vehicle_radius", m.vehicle_radius)
      .field("obstacles", static_cast<long long>(m.obstacles.size()))
      .field("sensing_radius", m.sensing_radius)
      .list("sensed_at", m.sensed_at);
  for (const auto& o : m.obstacles) {
    out.field("id", static_cast<long long>(o.id))
        .field("kind", as_int(o.kind))
        .list("center", o.center)
        .field("radius", o.radius)
        .list("extent", o.extent)
        .list("orientation", o.orientation);
    for (const auto& v : o.vertices) out.list("vertex", v);
  }
  return out.str();
}

std::string describe(const NmpcRequest& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .field("map_version", static_cast<long long>(m.map_version))
      .field("horizon", static_cast<long long>(m.horizon))
      .field("state_dim", static_cast<long long>(m.state_dim))
      .field("input_dim", static_cast<long long>(m.input_dim))
      .list("x", m.x)
      .list("v", m.v)
      .list("warm_states", m.warm_states)
      .list("warm_inputs", m.warm_inputs)
      .field("deadline_s", m.deadline_s)
      .str();
}

std::string describe(const NmpcSolution& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .field("status", as_int(m.status))
      .field("solved", as_int(m.solved))
      .field("reason", m.reason)
      .field("map_version", static_cast<long long>(m.map_version))
      .field("horizon", static_cast<long long>(m.horizon))
      .field("state_dim", static_cast<long long>(m.state_dim))
      .field("input_dim", static_cast<long long>(m.input_dim))
      .field("sqp_iterations", static_cast<long long>(m.sqp_iterations))
      .field("qp_iterations", static_cast<long long>(m.qp_iterations))
      .field("solve_time_s", m.solve_time_s)
      .field("kkt_residual", m.kkt_residual)
      .list("states", m.states)
      .list("inputs", m.inputs)
      .str();
}

std::string describe(const GovernorStatus& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .list("v", m.v)
      .list("r", m.r)
      .field("kappa", m.kappa)
      .dsm("dsm", m.dsm)
      .dsm("dsm_candidate", m.dsm_candidate)
      .field("candidate_evaluated", as_int(m.candidate_evaluated))
      .field("decision", as_int(m.decision))
      .field("reason", m.reason)
      .field("source", as_int(m.source))
      .field("static_iterations", static_cast<long long>(m.static_iterations))
      .field("sqp_iterations", static_cast<long long>(m.sqp_iterations))
      .field("governor_time_s", m.governor_time_s)
      .field("nmpc_time_s", m.nmpc_time_s)
      .field("transport_time_s", m.transport_time_s)
      .field("total_time_s", m.total_time_s)
      .str();
}

std::string describe(const SafetyStatus& m) {
  return Description()
      .field("vehicle_id", m.vehicle_id)
      .field("run_id", static_cast<long long>(m.run_id))
      .field("seq", static_cast<long long>(m.seq))
      .field("sim_time_s", m.sim_time_s)
      .field("min_clearance_m", m.min_clearance_m)
      .field("nearest_obstacle", static_cast<long long>(m.nearest_obstacle))
      .field("clearance_violated", as_int(m.clearance_violated))
      .field("state_bound_violated", as_int(m.state_bound_violated))
      .field("input_bound_violated", as_int(m.input_bound_violated))
      .str();
}

}  // namespace fg::dds::testing
