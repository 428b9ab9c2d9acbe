#include "common/dds/fastdds/conversions.h"

#include "common/dds/participant.h"
#include "common/dds/validate.h"

#include <cstddef>
#include <cstdint>
#include <optional>

namespace fg::dds::fastdds {
namespace {

template <std::size_t N>
void copy_bounded(const std::string& value, const char* field, eprosima::fastrtps::fixed_string<N>* out) {
  if (value.size() > N) {
    throw DdsError(std::string(field) + ": length " + std::to_string(value.size()) + " exceeds its bound " +
                   std::to_string(N));
  }
  if (value.find('\0') != std::string::npos) throw DdsError(std::string(field) + ": contains a NUL character");
  *out = value;
}

template <std::size_t N>
std::string from_bounded(const eprosima::fastrtps::fixed_string<N>& value) {
  return std::string(value.c_str(), value.size());
}

template <class VendorEnum, class ProjectEnum>
VendorEnum enum_to_vendor(ProjectEnum value) {
  return static_cast<VendorEnum>(static_cast<std::uint32_t>(value));
}

// The wire integer is checked against the enumeration before it becomes an fg::dds enum.
template <class ProjectEnum, class VendorEnum>
bool enum_from_vendor(VendorEnum value, const std::string& field, ProjectEnum* out, std::string* why) {
  const auto raw = static_cast<std::int64_t>(static_cast<std::uint32_t>(value));
  const std::optional<ProjectEnum> known = enum_from_wire<ProjectEnum>(raw);
  if (!known) {
    if (why != nullptr) {
      *why = field + ": enum value " + std::to_string(raw) + " is no enumerator (0.." +
             std::to_string(EnumCount<ProjectEnum>::value - 1) + ")";
    }
    return false;
  }
  *out = *known;
  return true;
}

void dsm_to_vendor(const DsmParts& in, fg::msg::DsmParts* out) {
  out->value(in.value);
  out->trajectory(in.trajectory);
  out->terminal_energy(in.terminal_energy);
  out->obstacles(in.obstacles);
  out->energy(in.energy);
  out->energy_max(in.energy_max);
  out->critical_step(in.critical_step);
}

DsmParts dsm_from_vendor(const fg::msg::DsmParts& in) {
  DsmParts out;
  out.value = in.value();
  out.trajectory = in.trajectory();
  out.terminal_energy = in.terminal_energy();
  out.obstacles = in.obstacles();
  out.energy = in.energy();
  out.energy_max = in.energy_max();
  out.critical_step = in.critical_step();
  return out;
}

void obstacle_to_vendor(const Obstacle& in, fg::msg::Obstacle* out) {
  out->id(in.id);
  out->kind(enum_to_vendor<fg::msg::ShapeKind>(in.kind));
  out->center(in.center);
  out->radius(in.radius);
  out->extent(in.extent);
  out->orientation(in.orientation);
  out->vertices().resize(in.vertices.size());
  for (std::size_t i = 0; i < in.vertices.size(); ++i) out->vertices()[i].p(in.vertices[i]);
}

bool obstacle_from_vendor(const fg::msg::Obstacle& in, const std::string& field, Obstacle* out, std::string* why) {
  out->id = in.id();
  if (!enum_from_vendor(in.kind(), field + ".kind", &out->kind, why)) return false;
  out->center = in.center();
  out->radius = in.radius();
  out->extent = in.extent();
  out->orientation = in.orientation();
  out->vertices.resize(in.vertices().size());
  for (std::size_t i = 0; i < in.vertices().size(); ++i) out->vertices[i] = in.vertices()[i].p();
  return true;
}

}  // namespace

void to_vendor(const PlantState& in, fg::msg::PlantState* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->sim_time_s(in.sim_time_s);
  out->x(in.x);
  out->u_applied(in.u_applied);
}

void to_vendor(const ControlCommand& in, fg::msg::ControlCommand* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->u(in.u);
  out->v(in.v);
  out->source(enum_to_vendor<fg::msg::CommandSource>(in.source));
  out->backup_states(in.backup_states);
  out->backup_inputs(in.backup_inputs);
}

void to_vendor(const TargetReference& in, fg::msg::TargetReference* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->r(in.r);
  out->requested_at_s(in.requested_at_s);
}

void to_vendor(const ObstacleMap& in, fg::msg::ObstacleMap* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->version(in.version);
  out->vehicle_radius(in.vehicle_radius);
  out->obstacles().resize(in.obstacles.size());
  for (std::size_t i = 0; i < in.obstacles.size(); ++i) obstacle_to_vendor(in.obstacles[i], &out->obstacles()[i]);
  out->sensing_radius(in.sensing_radius);
  out->sensed_at(in.sensed_at);
}

void to_vendor(const NmpcRequest& in, fg::msg::NmpcRequest* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->map_version(in.map_version);
  out->horizon(in.horizon);
  out->state_dim(in.state_dim);
  out->input_dim(in.input_dim);
  out->x(in.x);
  out->v(in.v);
  out->warm_states(in.warm_states);
  out->warm_inputs(in.warm_inputs);
  out->deadline_s(in.deadline_s);
}

void to_vendor(const NmpcSolution& in, fg::msg::NmpcSolution* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->status(enum_to_vendor<fg::msg::SolverStatus>(in.status));
  out->solved(in.solved);
  copy_bounded(in.reason, "reason", &out->reason());
  out->map_version(in.map_version);
  out->horizon(in.horizon);
  out->state_dim(in.state_dim);
  out->input_dim(in.input_dim);
  out->sqp_iterations(in.sqp_iterations);
  out->qp_iterations(in.qp_iterations);
  out->solve_time_s(in.solve_time_s);
  out->kkt_residual(in.kkt_residual);
  out->states(in.states);
  out->inputs(in.inputs);
}

void to_vendor(const GovernorStatus& in, fg::msg::GovernorStatus* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->v(in.v);
  out->r(in.r);
  out->kappa(in.kappa);
  dsm_to_vendor(in.dsm, &out->dsm());
  dsm_to_vendor(in.dsm_candidate, &out->dsm_candidate());
  out->candidate_evaluated(in.candidate_evaluated);
  out->decision(enum_to_vendor<fg::msg::Decision>(in.decision));
  copy_bounded(in.reason, "reason", &out->reason());
  out->source(enum_to_vendor<fg::msg::CommandSource>(in.source));
  out->static_iterations(in.static_iterations);
  out->sqp_iterations(in.sqp_iterations);
  out->governor_time_s(in.governor_time_s);
  out->nmpc_time_s(in.nmpc_time_s);
  out->transport_time_s(in.transport_time_s);
  out->total_time_s(in.total_time_s);
}

void to_vendor(const SafetyStatus& in, fg::msg::SafetyStatus* out) {
  copy_bounded(in.vehicle_id, "vehicle_id", &out->vehicle_id());
  out->run_id(in.run_id);
  out->seq(in.seq);
  out->sim_time_s(in.sim_time_s);
  out->min_clearance_m(in.min_clearance_m);
  out->nearest_obstacle(in.nearest_obstacle);
  out->clearance_violated(in.clearance_violated);
  out->state_bound_violated(in.state_bound_violated);
  out->input_bound_violated(in.input_bound_violated);
}

bool from_vendor(const fg::msg::PlantState& in, PlantState* out, std::string* /*why*/) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->sim_time_s = in.sim_time_s();
  out->x = in.x();
  out->u_applied = in.u_applied();
  return true;
}

bool from_vendor(const fg::msg::ControlCommand& in, ControlCommand* out, std::string* why) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->u = in.u();
  out->v = in.v();
  out->backup_states = in.backup_states();
  out->backup_inputs = in.backup_inputs();
  return enum_from_vendor(in.source(), "source", &out->source, why);
}

bool from_vendor(const fg::msg::TargetReference& in, TargetReference* out, std::string* /*why*/) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->r = in.r();
  out->requested_at_s = in.requested_at_s();
  return true;
}

bool from_vendor(const fg::msg::ObstacleMap& in, ObstacleMap* out, std::string* why) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->version = in.version();
  out->vehicle_radius = in.vehicle_radius();
  out->obstacles.resize(in.obstacles().size());
  for (std::size_t i = 0; i < in.obstacles().size(); ++i) {
    const std::string field = "obstacles[" + std::to_string(i) + "]";
    if (!obstacle_from_vendor(in.obstacles()[i], field, &out->obstacles[i], why)) return false;
  }
  out->sensing_radius = in.sensing_radius();
  out->sensed_at = in.sensed_at();
  return true;
}

bool from_vendor(const fg::msg::NmpcRequest& in, NmpcRequest* out, std::string* /*why*/) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->map_version = in.map_version();
  out->horizon = in.horizon();
  out->state_dim = in.state_dim();
  out->input_dim = in.input_dim();
  out->x = in.x();
  out->v = in.v();
  out->warm_states = in.warm_states();
  out->warm_inputs = in.warm_inputs();
  out->deadline_s = in.deadline_s();
  return true;
}

bool from_vendor(const fg::msg::NmpcSolution& in, NmpcSolution* out, std::string* why) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  if (!enum_from_vendor(in.status(), "status", &out->status, why)) return false;
  out->solved = in.solved();
  out->reason = from_bounded(in.reason());
  out->map_version = in.map_version();
  out->horizon = in.horizon();
  out->state_dim = in.state_dim();
  out->input_dim = in.input_dim();
  out->sqp_iterations = in.sqp_iterations();
  out->qp_iterations = in.qp_iterations();
  out->solve_time_s = in.solve_time_s();
  out->kkt_residual = in.kkt_residual();
  out->states = in.states();
  out->inputs = in.inputs();
  return true;
}

bool from_vendor(const fg::msg::GovernorStatus& in, GovernorStatus* out, std::string* why) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->v = in.v();
  out->r = in.r();
  out->kappa = in.kappa();
  out->dsm = dsm_from_vendor(in.dsm());
  out->dsm_candidate = dsm_from_vendor(in.dsm_candidate());
  out->candidate_evaluated = in.candidate_evaluated();
  if (!enum_from_vendor(in.decision(), "decision", &out->decision, why)) return false;
  out->reason = from_bounded(in.reason());
  if (!enum_from_vendor(in.source(), "source", &out->source, why)) return false;
  out->static_iterations = in.static_iterations();
  out->sqp_iterations = in.sqp_iterations();
  out->governor_time_s = in.governor_time_s();
  out->nmpc_time_s = in.nmpc_time_s();
  out->transport_time_s = in.transport_time_s();
  out->total_time_s = in.total_time_s();
  return true;
}

bool from_vendor(const fg::msg::SafetyStatus& in, SafetyStatus* out, std::string* /*why*/) {
  out->vehicle_id = from_bounded(in.vehicle_id());
  out->run_id = in.run_id();
  out->seq = in.seq();
  out->sim_time_s = in.sim_time_s();
  out->min_clearance_m = in.min_clearance_m();
  out->nearest_obstacle = in.nearest_obstacle();
  out->clearance_violated = in.clearance_violated();
  out->state_bound_violated = in.state_bound_violated();
  out->input_bound_violated = in.input_bound_violated();
  return true;
}

}  // namespace fg::dds::fastdds
