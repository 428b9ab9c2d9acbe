#include "common/dds/cyclonedds/cyclone_convert.h"

#include "common/dds/validate.h"

#include <algorithm>
#include <cstring>

namespace fg::dds::cyclone {
namespace {

template <std::size_t N>
void copy_text(const std::string& in, char (&out)[N]) {
  const std::size_t length = std::min(in.size(), N - 1);
  std::memcpy(out, in.data(), length);
  out[length] = '\0';
}

template <std::size_t N>
std::string text_of(const char (&in)[N]) {
  return std::string(in, strnlen(in, N));
}

// A sequence borrowing the vector's storage; Cyclone only reads it during dds_write.
dds_sequence_double borrow(const std::vector<double>& in) {
  dds_sequence_double out{};
  out._length = static_cast<uint32_t>(in.size());
  out._maximum = out._length;
  out._buffer = const_cast<double*>(in.data());
  out._release = false;
  return out;
}

std::vector<double> values_of(const dds_sequence_double& in) {
  if (in._length == 0 || in._buffer == nullptr) return {};
  return std::vector<double>(in._buffer, in._buffer + in._length);
}

template <std::size_t N>
void copy_array(const std::array<double, N>& in, double (&out)[N]) {
  std::copy(in.begin(), in.end(), out);
}

template <std::size_t N>
std::array<double, N> array_of(const double (&in)[N]) {
  std::array<double, N> out{};
  std::copy(in, in + N, out.begin());
  return out;
}

template <class E>
bool enum_of(std::int64_t raw, E* out, const char* field, std::string* why) {
  const auto value = enum_from_wire<E>(raw);
  if (!value) {
    if (why != nullptr) {
      *why = std::string(field) + ": enum value " + std::to_string(raw) + " is no enumerator (0.." +
             std::to_string(EnumCount<E>::value - 1) + ")";
    }
    return false;
  }
  *out = *value;
  return true;
}

void dsm_to_wire(const DsmParts& in, fg_msg_DsmParts* out) {
  out->value = in.value;
  out->trajectory = in.trajectory;
  out->terminal_energy = in.terminal_energy;
  out->obstacles = in.obstacles;
  out->energy = in.energy;
  out->energy_max = in.energy_max;
  out->critical_step = in.critical_step;
}

DsmParts dsm_of(const fg_msg_DsmParts& in) {
  DsmParts out;
  out.value = in.value;
  out.trajectory = in.trajectory;
  out.terminal_energy = in.terminal_energy;
  out.obstacles = in.obstacles;
  out.energy = in.energy;
  out.energy_max = in.energy_max;
  out.critical_step = in.critical_step;
  return out;
}

}  // namespace

void Wire<PlantState>::to_wire(const PlantState& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->sim_time_s = in.sim_time_s;
  out->x = borrow(in.x);
  out->u_applied = borrow(in.u_applied);
}

bool Wire<PlantState>::from_wire(const C& in, PlantState* out, std::string*) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->sim_time_s = in.sim_time_s;
  out->x = values_of(in.x);
  out->u_applied = values_of(in.u_applied);
  return true;
}

void Wire<ControlCommand>::to_wire(const ControlCommand& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->u = borrow(in.u);
  copy_array(in.v, out->v);
  out->source = static_cast<fg_msg_CommandSource>(in.source);
  out->backup_states = borrow(in.backup_states);
  out->backup_inputs = borrow(in.backup_inputs);
}

bool Wire<ControlCommand>::from_wire(const C& in, ControlCommand* out, std::string* why) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->u = values_of(in.u);
  out->v = array_of(in.v);
  out->backup_states = values_of(in.backup_states);
  out->backup_inputs = values_of(in.backup_inputs);
  return enum_of(static_cast<std::int64_t>(in.source), &out->source, "source", why);
}

void Wire<TargetReference>::to_wire(const TargetReference& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  copy_array(in.r, out->r);
  out->requested_at_s = in.requested_at_s;
}

bool Wire<TargetReference>::from_wire(const C& in, TargetReference* out, std::string*) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->r = array_of(in.r);
  out->requested_at_s = in.requested_at_s;
  return true;
}

void Wire<ObstacleMap>::to_wire(const ObstacleMap& in, C* out, WireScratch* scratch) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->version = in.version;
  out->vehicle_radius = in.vehicle_radius;
  scratch->obstacles.assign(in.obstacles.size(), fg_msg_Obstacle{});
  scratch->vertices.resize(in.obstacles.size());
  for (std::size_t i = 0; i < in.obstacles.size(); ++i) {
    const Obstacle& o = in.obstacles[i];
    fg_msg_Obstacle& w = scratch->obstacles[i];
    w.id = o.id;
    w.kind = static_cast<fg_msg_ShapeKind>(o.kind);
    copy_array(o.center, w.center);
    w.radius = o.radius;
    copy_array(o.extent, w.extent);
    copy_array(o.orientation, w.orientation);
    auto& vertices = scratch->vertices[i];
    vertices.resize(o.vertices.size());
    for (std::size_t j = 0; j < o.vertices.size(); ++j) copy_array(o.vertices[j], vertices[j].p);
    w.vertices._length = static_cast<uint32_t>(vertices.size());
    w.vertices._maximum = w.vertices._length;
    w.vertices._buffer = vertices.data();
    w.vertices._release = false;
  }
  out->obstacles._length = static_cast<uint32_t>(scratch->obstacles.size());
  out->obstacles._maximum = out->obstacles._length;
  out->obstacles._buffer = scratch->obstacles.data();
  out->obstacles._release = false;
  out->sensing_radius = in.sensing_radius;
  copy_array(in.sensed_at, out->sensed_at);
}

bool Wire<ObstacleMap>::from_wire(const C& in, ObstacleMap* out, std::string* why) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->version = in.version;
  out->vehicle_radius = in.vehicle_radius;
  out->obstacles.resize(in.obstacles._length);
  for (std::uint32_t i = 0; i < in.obstacles._length; ++i) {
    const fg_msg_Obstacle& w = in.obstacles._buffer[i];
    Obstacle& o = out->obstacles[i];
    o.id = w.id;
    const std::string field = "obstacles[" + std::to_string(i) + "].kind";
    if (!enum_of(static_cast<std::int64_t>(w.kind), &o.kind, field.c_str(), why)) return false;
    o.center = array_of(w.center);
    o.radius = w.radius;
    o.extent = array_of(w.extent);
    o.orientation = array_of(w.orientation);
    o.vertices.resize(w.vertices._length);
    for (std::uint32_t j = 0; j < w.vertices._length; ++j) o.vertices[j] = array_of(w.vertices._buffer[j].p);
  }
  out->sensing_radius = in.sensing_radius;
  out->sensed_at = array_of(in.sensed_at);
  return true;
}

void Wire<NmpcRequest>::to_wire(const NmpcRequest& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->map_version = in.map_version;
  out->horizon = in.horizon;
  out->state_dim = in.state_dim;
  out->input_dim = in.input_dim;
  out->x = borrow(in.x);
  copy_array(in.v, out->v);
  out->warm_states = borrow(in.warm_states);
  out->warm_inputs = borrow(in.warm_inputs);
  out->deadline_s = in.deadline_s;
}

bool Wire<NmpcRequest>::from_wire(const C& in, NmpcRequest* out, std::string*) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->map_version = in.map_version;
  out->horizon = in.horizon;
  out->state_dim = in.state_dim;
  out->input_dim = in.input_dim;
  out->x = values_of(in.x);
  out->v = array_of(in.v);
  out->warm_states = values_of(in.warm_states);
  out->warm_inputs = values_of(in.warm_inputs);
  out->deadline_s = in.deadline_s;
  return true;
}

void Wire<NmpcSolution>::to_wire(const NmpcSolution& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->status = static_cast<fg_msg_SolverStatus>(in.status);
  out->solved = in.solved;
  copy_text(in.reason, out->reason);
  out->map_version = in.map_version;
  out->horizon = in.horizon;
  out->state_dim = in.state_dim;
  out->input_dim = in.input_dim;
  out->sqp_iterations = in.sqp_iterations;
  out->qp_iterations = in.qp_iterations;
  out->solve_time_s = in.solve_time_s;
  out->kkt_residual = in.kkt_residual;
  out->states = borrow(in.states);
  out->inputs = borrow(in.inputs);
}

bool Wire<NmpcSolution>::from_wire(const C& in, NmpcSolution* out, std::string* why) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  if (!enum_of(static_cast<std::int64_t>(in.status), &out->status, "status", why)) return false;
  out->solved = in.solved;
  out->reason = text_of(in.reason);
  out->map_version = in.map_version;
  out->horizon = in.horizon;
  out->state_dim = in.state_dim;
  out->input_dim = in.input_dim;
  out->sqp_iterations = in.sqp_iterations;
  out->qp_iterations = in.qp_iterations;
  out->solve_time_s = in.solve_time_s;
  out->kkt_residual = in.kkt_residual;
  out->states = values_of(in.states);
  out->inputs = values_of(in.inputs);
  return true;
}

void Wire<GovernorStatus>::to_wire(const GovernorStatus& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  copy_array(in.v, out->v);
  copy_array(in.r, out->r);
  out->kappa = in.kappa;
  dsm_to_wire(in.dsm, &out->dsm);
  dsm_to_wire(in.dsm_candidate, &out->dsm_candidate);
  out->candidate_evaluated = in.candidate_evaluated;
  out->decision = static_cast<fg_msg_Decision>(in.decision);
  copy_text(in.reason, out->reason);
  out->source = static_cast<fg_msg_CommandSource>(in.source);
  out->static_iterations = in.static_iterations;
  out->sqp_iterations = in.sqp_iterations;
  out->governor_time_s = in.governor_time_s;
  out->nmpc_time_s = in.nmpc_time_s;
  out->transport_time_s = in.transport_time_s;
  out->total_time_s = in.total_time_s;
}

bool Wire<GovernorStatus>::from_wire(const C& in, GovernorStatus* out, std::string* why) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->v = array_of(in.v);
  out->r = array_of(in.r);
  out->kappa = in.kappa;
  out->dsm = dsm_of(in.dsm);
  out->dsm_candidate = dsm_of(in.dsm_candidate);
  out->candidate_evaluated = in.candidate_evaluated;
  if (!enum_of(static_cast<std::int64_t>(in.decision), &out->decision, "decision", why)) return false;
  out->reason = text_of(in.reason);
  if (!enum_of(static_cast<std::int64_t>(in.source), &out->source, "source", why)) return false;
  out->static_iterations = in.static_iterations;
  out->sqp_iterations = in.sqp_iterations;
  out->governor_time_s = in.governor_time_s;
  out->nmpc_time_s = in.nmpc_time_s;
  out->transport_time_s = in.transport_time_s;
  out->total_time_s = in.total_time_s;
  return true;
}

void Wire<SafetyStatus>::to_wire(const SafetyStatus& in, C* out, WireScratch*) {
  copy_text(in.vehicle_id, out->vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->sim_time_s = in.sim_time_s;
  out->min_clearance_m = in.min_clearance_m;
  out->nearest_obstacle = in.nearest_obstacle;
  out->clearance_violated = in.clearance_violated;
  out->state_bound_violated = in.state_bound_violated;
  out->input_bound_violated = in.input_bound_violated;
}

bool Wire<SafetyStatus>::from_wire(const C& in, SafetyStatus* out, std::string*) {
  out->vehicle_id = text_of(in.vehicle_id);
  out->run_id = in.run_id;
  out->seq = in.seq;
  out->sim_time_s = in.sim_time_s;
  out->min_clearance_m = in.min_clearance_m;
  out->nearest_obstacle = in.nearest_obstacle;
  out->clearance_violated = in.clearance_violated;
  out->state_bound_violated = in.state_bound_violated;
  out->input_bound_violated = in.input_bound_violated;
  return true;
}

}  // namespace fg::dds::cyclone
