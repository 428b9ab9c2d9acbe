#pragma once
// Between the control core's types and the DDS message structs (common/dds/messages.h). Exact:
// doubles cross unchanged, so a lockstep run over DDS computes what the in-process run computes.
// Every from_* function throws ConversionError naming what does not fit (sizes, an obstacle the map
// refuses); validate() in common/dds has already checked numbers and bounds at the boundary.
#include "common/control/controller.h"
#include "common/control/nmpc/nmpc_client.h"
#include "common/dds/messages.h"
#include "common/geometry/obstacle_map.h"
#include "services/common/control_stack.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::services {

class ConversionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

using Trajectory = control::Trajectory<Model>;
using Request = control::nmpc::NmpcRequest<Model>;
using Reply = control::nmpc::NmpcReply<Model>;

dds::Vec3 to_vec3(const Eigen::Vector3d& p);
Eigen::Vector3d from_vec3(const dds::Vec3& p);

std::vector<double> to_vector(const Model::State& x);
std::vector<double> to_vector(const Model::Input& u);
Model::State state_from(const std::vector<double>& values, const char* what);
Model::Input input_from(const std::vector<double>& values, const char* what);

// Stage-major flat arrays (the IDL's warm_states / warm_inputs layout).
void flatten(const Trajectory& trajectory, std::vector<double>* states, std::vector<double>* inputs);
Trajectory unflatten(const std::vector<double>& states, const std::vector<double>& inputs, int horizon);

// The map with its obstacles in index order; ids are the obstacles' ground-truth ids (one per obstacle).
dds::ObstacleMap to_message(const geometry::ObstacleMap& map, const std::vector<std::uint32_t>& ids,
                            const std::string& vehicle_id, std::uint64_t version);
geometry::ObstacleMap map_from(const dds::ObstacleMap& message);
geometry::ObstacleSpec spec_from(const dds::Obstacle& obstacle);
dds::Obstacle to_message(const geometry::ObstacleSpec& spec, std::uint32_t id);

dds::NmpcRequest to_message(const Request& request, const std::string& vehicle_id, std::uint64_t map_version,
                            double deadline_s);
Request request_from(const dds::NmpcRequest& message);  // deadline left at its default (none)

dds::SolverStatus to_message(control::nmpc::SqpStatus status);
dds::NmpcSolution to_message(const Reply& reply, const std::string& vehicle_id, std::int64_t seq,
                             std::uint64_t map_version, int horizon);
Reply reply_from(const dds::NmpcSolution& message, int horizon);

dds::CommandSource to_message(control::CommandSource source);
control::CommandSource source_from(dds::CommandSource source);
dds::Decision to_message(control::Decision decision);
control::Decision decision_from(dds::Decision decision);

dds::DsmParts to_message(const control::DsmParts& parts);
control::DsmParts dsm_from(const dds::DsmParts& parts);
dds::GovernorStatus to_message(const control::StepRecord& record, const std::string& vehicle_id);
control::StepRecord record_from(const dds::GovernorStatus& status);

}  // namespace fg::services
