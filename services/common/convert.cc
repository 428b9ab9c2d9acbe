#include "services/common/convert.h"

namespace fg::services {

static_assert(config::kMaxObstacles == dds::bounds::kMaxObstacles && config::kMaxHorizon == dds::bounds::kMaxHorizon,
              "a scenario's caps are the bounds of the DDS types");

namespace {

template <int N>
std::vector<double> vector_of(const Eigen::Matrix<double, N, 1>& v) {
  return std::vector<double>(v.data(), v.data() + N);
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_from(const std::vector<double>& values, const char* what) {
  if (static_cast<int>(values.size()) != N)
    throw ConversionError(std::string(what) + ": " + std::to_string(values.size()) + " values, the model has " +
                          std::to_string(N));
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(values.data());
}

geometry::ShapeKind kind_from(dds::ShapeKind kind) {
  switch (kind) {
    case dds::ShapeKind::kSphere:
      return geometry::ShapeKind::kSphere;
    case dds::ShapeKind::kEllipsoid:
      return geometry::ShapeKind::kEllipsoid;
    case dds::ShapeKind::kBox:
      return geometry::ShapeKind::kBox;
    case dds::ShapeKind::kConvexPolytope:
      return geometry::ShapeKind::kConvexPolytope;
  }
  throw ConversionError("obstacle: unknown shape kind " + std::to_string(static_cast<int>(kind)));
}

dds::ShapeKind to_kind(geometry::ShapeKind kind) {
  switch (kind) {
    case geometry::ShapeKind::kSphere:
      return dds::ShapeKind::kSphere;
    case geometry::ShapeKind::kEllipsoid:
      return dds::ShapeKind::kEllipsoid;
    case geometry::ShapeKind::kBox:
      return dds::ShapeKind::kBox;
    case geometry::ShapeKind::kConvexPolytope:
      return dds::ShapeKind::kConvexPolytope;
  }
  return dds::ShapeKind::kSphere;
}

}  // namespace

dds::Vec3 to_vec3(const Eigen::Vector3d& p) { return {p(0), p(1), p(2)}; }
Eigen::Vector3d from_vec3(const dds::Vec3& p) { return {p[0], p[1], p[2]}; }

std::vector<double> to_vector(const Model::State& x) { return vector_of<Model::kStates>(x); }
std::vector<double> to_vector(const Model::Input& u) { return vector_of<Model::kInputs>(u); }
Model::State state_from(const std::vector<double>& values, const char* what) {
  return fixed_from<Model::kStates>(values, what);
}
Model::Input input_from(const std::vector<double>& values, const char* what) {
  return fixed_from<Model::kInputs>(values, what);
}

void flatten(const Trajectory& trajectory, std::vector<double>* states, std::vector<double>* inputs) {
  states->clear();
  inputs->clear();
  states->reserve(trajectory.states.size() * Model::kStates);
  inputs->reserve(trajectory.inputs.size() * Model::kInputs);
  for (const auto& x : trajectory.states) states->insert(states->end(), x.data(), x.data() + Model::kStates);
  for (const auto& u : trajectory.inputs) inputs->insert(inputs->end(), u.data(), u.data() + Model::kInputs);
}

Trajectory unflatten(const std::vector<double>& states, const std::vector<double>& inputs, int horizon) {
  const auto n = static_cast<std::size_t>(horizon);
  if (horizon < 1 || states.size() != (n + 1) * Model::kStates || inputs.size() != n * Model::kInputs)
    throw ConversionError("trajectory: " + std::to_string(states.size()) + " state and " +
                          std::to_string(inputs.size()) + " input values do not make a horizon of " +
                          std::to_string(horizon));
  Trajectory t;
  t.states.resize(n + 1);
  t.inputs.resize(n);
  for (std::size_t i = 0; i <= n; ++i) t.states[i] = Eigen::Map<const Model::State>(states.data() + i * Model::kStates);
  for (std::size_t i = 0; i < n; ++i) t.inputs[i] = Eigen::Map<const Model::Input>(inputs.data() + i * Model::kInputs);
  return t;
}

dds::Obstacle to_message(const geometry::ObstacleSpec& spec, std::uint32_t id) {
  dds::Obstacle o;
  o.id = id;
  o.kind = to_kind(spec.kind);
  o.center = to_vec3(spec.center);
  o.radius = spec.radius;
  o.extent = to_vec3(spec.extent);
  o.orientation = {spec.orientation.w(), spec.orientation.x(), spec.orientation.y(), spec.orientation.z()};
  for (const auto& v : spec.vertices) o.vertices.push_back(to_vec3(v));
  return o;
}

geometry::ObstacleSpec spec_from(const dds::Obstacle& o) {
  geometry::ObstacleSpec spec;
  spec.kind = kind_from(o.kind);
  spec.center = from_vec3(o.center);
  spec.radius = o.radius;
  spec.extent = from_vec3(o.extent);
  spec.orientation = Eigen::Quaterniond(o.orientation[0], o.orientation[1], o.orientation[2], o.orientation[3]);
  for (const auto& v : o.vertices) spec.vertices.push_back(from_vec3(v));
  return spec;
}

dds::ObstacleMap to_message(const geometry::ObstacleMap& map, const std::vector<std::uint32_t>& ids,
                            const std::string& vehicle_id, std::uint64_t version) {
  if (static_cast<int>(ids.size()) != map.size())
    throw ConversionError("obstacle map: " + std::to_string(ids.size()) + " ids for " + std::to_string(map.size()) +
                          " obstacles");
  dds::ObstacleMap m;
  m.vehicle_id = vehicle_id;
  m.version = version;
  m.vehicle_radius = map.vehicle_radius();
  m.obstacles.reserve(static_cast<std::size_t>(map.size()));
  for (int i = 0; i < map.size(); ++i) m.obstacles.push_back(to_message(map.spec(i), ids[static_cast<std::size_t>(i)]));
  return m;
}

geometry::ObstacleMap map_from(const dds::ObstacleMap& message) {
  if (!(message.vehicle_radius >= 0.0)) throw ConversionError("obstacle map: vehicle_radius must be >= 0");
  geometry::ObstacleMap map(message.vehicle_radius);
  std::vector<geometry::ObstacleSpec> specs;
  specs.reserve(message.obstacles.size());
  for (std::size_t i = 0; i < message.obstacles.size(); ++i) {
    try {
      specs.push_back(spec_from(message.obstacles[i]));
    } catch (const std::invalid_argument& e) {
      throw ConversionError("obstacle map v" + std::to_string(message.version) + ": obstacle " + std::to_string(i) +
                            " (id " + std::to_string(message.obstacles[i].id) + "): " + e.what());
    }
  }
  try {
    map.add_all(specs);  // validates each
  } catch (const std::invalid_argument& e) {
    throw ConversionError("obstacle map v" + std::to_string(message.version) + ": " + e.what());
  }
  return map;
}

dds::NmpcRequest to_message(const Request& request, const std::string& vehicle_id, std::uint64_t map_version,
                            double deadline_s) {
  dds::NmpcRequest m;
  m.vehicle_id = vehicle_id;
  m.seq = request.seq;
  m.map_version = map_version;
  m.horizon = request.warm_start.horizon();
  m.state_dim = Model::kStates;
  m.input_dim = Model::kInputs;
  m.x = to_vector(request.x);
  m.v = {request.v(0), request.v(1), 0.0};
  flatten(request.warm_start, &m.warm_states, &m.warm_inputs);
  m.deadline_s = deadline_s;
  return m;
}

Request request_from(const dds::NmpcRequest& m) {
  if (m.state_dim != Model::kStates || m.input_dim != Model::kInputs)
    throw ConversionError("nmpc request: dimensions " + std::to_string(m.state_dim) + "x" +
                          std::to_string(m.input_dim) + " do not match the model's " + std::to_string(Model::kStates) +
                          "x" + std::to_string(Model::kInputs));
  Request r;
  r.seq = m.seq;
  r.x = state_from(m.x, "nmpc request x");
  r.v = Model::Reference(m.v[0], m.v[1]);
  r.warm_start = unflatten(m.warm_states, m.warm_inputs, m.horizon);
  return r;
}

dds::SolverStatus to_message(control::nmpc::SqpStatus status) {
  using S = control::nmpc::SqpStatus;
  switch (status) {
    case S::kConverged:
      return dds::SolverStatus::kConverged;
    case S::kIterationLimit:
      return dds::SolverStatus::kIterationLimit;
    case S::kQpFailure:
      return dds::SolverStatus::kQpFailure;
    case S::kLineSearchFailure:
      return dds::SolverStatus::kLineSearchFailure;
    case S::kNonFiniteInput:
      return dds::SolverStatus::kNonFiniteInput;
    case S::kDeadline:
      return dds::SolverStatus::kDeadline;
  }
  return dds::SolverStatus::kRejected;
}

namespace {
control::nmpc::SqpStatus status_from(dds::SolverStatus status) {
  using S = control::nmpc::SqpStatus;
  switch (status) {
    case dds::SolverStatus::kConverged:
      return S::kConverged;
    case dds::SolverStatus::kIterationLimit:
      return S::kIterationLimit;
    case dds::SolverStatus::kQpFailure:
      return S::kQpFailure;
    case dds::SolverStatus::kLineSearchFailure:
      return S::kLineSearchFailure;
    case dds::SolverStatus::kDeadline:
      return S::kDeadline;
    case dds::SolverStatus::kNonFiniteInput:
    case dds::SolverStatus::kRejected:
      return S::kNonFiniteInput;
  }
  return S::kNonFiniteInput;
}
}  // namespace

dds::NmpcSolution to_message(const Reply& reply, const std::string& vehicle_id, std::int64_t seq,
                             std::uint64_t map_version, int horizon) {
  dds::NmpcSolution m;
  m.vehicle_id = vehicle_id;
  m.seq = seq;
  m.status = to_message(reply.status);
  m.solved = reply.solved;
  m.reason = reply.reason.substr(0, dds::bounds::kMaxText);
  m.map_version = map_version;
  m.horizon = horizon;
  m.state_dim = Model::kStates;
  m.input_dim = Model::kInputs;
  m.sqp_iterations = reply.sqp_iterations;
  m.qp_iterations = reply.qp_iterations;
  m.solve_time_s = reply.solve_seconds;
  m.kkt_residual = reply.kkt_residual;
  if (!reply.solution.inputs.empty()) flatten(reply.solution, &m.states, &m.inputs);
  return m;
}

Reply reply_from(const dds::NmpcSolution& m, int horizon) {
  Reply r;
  r.status = status_from(m.status);
  r.solved = m.solved && m.status == dds::SolverStatus::kConverged;
  r.reason = m.reason;
  r.sqp_iterations = m.sqp_iterations;
  r.qp_iterations = m.qp_iterations;
  r.solve_seconds = m.solve_time_s;
  r.kkt_residual = m.kkt_residual;
  if (r.solved) {
    if (m.horizon != horizon)
      throw ConversionError("nmpc solution: horizon " + std::to_string(m.horizon) + ", asked for " +
                            std::to_string(horizon));
    r.solution = unflatten(m.states, m.inputs, horizon);
  }
  return r;
}

dds::CommandSource to_message(control::CommandSource source) {
  switch (source) {
    case control::CommandSource::kInit:
      return dds::CommandSource::kInit;
    case control::CommandSource::kNmpc:
      return dds::CommandSource::kNmpc;
    case control::CommandSource::kFallback:
      return dds::CommandSource::kFallback;
    case control::CommandSource::kPsc:
      return dds::CommandSource::kPsc;
    case control::CommandSource::kFailsafe:
      return dds::CommandSource::kFailsafe;
  }
  return dds::CommandSource::kInit;
}

control::CommandSource source_from(dds::CommandSource source) {
  switch (source) {
    case dds::CommandSource::kInit:
      return control::CommandSource::kInit;
    case dds::CommandSource::kNmpc:
      return control::CommandSource::kNmpc;
    case dds::CommandSource::kFallback:
      return control::CommandSource::kFallback;
    case dds::CommandSource::kPsc:
      return control::CommandSource::kPsc;
    case dds::CommandSource::kFailsafe:
      return control::CommandSource::kFailsafe;
  }
  return control::CommandSource::kInit;
}

dds::Decision to_message(control::Decision decision) {
  // Both enumerations list Algorithm 1's branches in the same order.
  return static_cast<dds::Decision>(static_cast<std::int32_t>(decision));
}

control::Decision decision_from(dds::Decision decision) {
  return static_cast<control::Decision>(static_cast<std::int32_t>(decision));
}
static_assert(control::kDecisionCount == dds::kDecisionCount, "fg::msg::Decision mirrors fg::control::Decision");

dds::DsmParts to_message(const control::DsmParts& p) {
  dds::DsmParts m;
  m.value = p.value;
  m.trajectory = p.trajectory;
  m.terminal_energy = p.terminal_energy;
  m.obstacles = p.obstacles;
  m.inputs = p.inputs;
  m.states = p.states;
  m.energy = p.energy;
  m.energy_max = p.energy_max;
  m.critical_step = p.critical_step;
  return m;
}

control::DsmParts dsm_from(const dds::DsmParts& m) {
  control::DsmParts p;
  p.value = m.value;
  p.trajectory = m.trajectory;
  p.terminal_energy = m.terminal_energy;
  p.obstacles = m.obstacles;
  p.inputs = m.inputs;
  p.states = m.states;
  p.energy = m.energy;
  p.energy_max = m.energy_max;
  p.critical_step = m.critical_step;
  return p;
}

dds::GovernorStatus to_message(const control::StepRecord& record, const std::string& vehicle_id) {
  dds::GovernorStatus m;
  m.vehicle_id = vehicle_id;
  m.seq = record.k;
  m.v = to_vec3(record.v);
  m.r = to_vec3(record.r);
  m.kappa = record.kappa;
  m.dsm = to_message(record.dsm);
  m.dsm_candidate = to_message(record.dsm_candidate);
  m.candidate_evaluated = record.candidate_evaluated;
  m.decision = to_message(record.decision);
  m.reason = record.reason.substr(0, dds::bounds::kMaxText);
  m.source = to_message(record.source);
  m.static_iterations = record.static_iterations;
  m.sqp_iterations = record.solver_iterations;
  m.governor_time_s = record.governor_seconds;
  m.total_time_s = record.controller_seconds;
  return m;
}

control::StepRecord record_from(const dds::GovernorStatus& m) {
  control::StepRecord r;
  r.k = static_cast<int>(m.seq);
  r.v = from_vec3(m.v);
  r.r = from_vec3(m.r);
  r.kappa = m.kappa;
  r.dsm = dsm_from(m.dsm);
  r.dsm_candidate = dsm_from(m.dsm_candidate);
  r.candidate_evaluated = m.candidate_evaluated;
  r.decision = decision_from(m.decision);
  r.reason = m.reason;
  r.source = source_from(m.source);
  r.static_iterations = m.static_iterations;
  r.solver_iterations = m.sqp_iterations;
  r.governor_seconds = m.governor_time_s;
  r.controller_seconds = m.total_time_s;
  return r;
}

}  // namespace fg::services
