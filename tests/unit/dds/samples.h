#pragma once
// Test samples of every topic type: valid, every field set to a distinct non-default value, and a
// description of every field (to compare two samples field by field with a readable diff).
#include "common/dds/messages.h"

#include <string>

namespace fg::dds::testing {

PlantState plant_state_sample();
ControlCommand control_command_sample();
TargetReference target_reference_sample();
ObstacleMap obstacle_map_sample();              // one obstacle of every kind
ObstacleMap large_obstacle_map(int obstacles);  // every kind in turn, polytopes with 8 vertices
NmpcRequest nmpc_request_sample();
NmpcSolution nmpc_solution_sample();
GovernorStatus governor_status_sample();
SafetyStatus safety_status_sample();

template <class T>
T sample();
template <>
inline PlantState sample<PlantState>() {
  return plant_state_sample();
}
template <>
inline ControlCommand sample<ControlCommand>() {
  return control_command_sample();
}
template <>
inline TargetReference sample<TargetReference>() {
  return target_reference_sample();
}
template <>
inline ObstacleMap sample<ObstacleMap>() {
  return obstacle_map_sample();
}
template <>
inline NmpcRequest sample<NmpcRequest>() {
  return nmpc_request_sample();
}
template <>
inline NmpcSolution sample<NmpcSolution>() {
  return nmpc_solution_sample();
}
template <>
inline GovernorStatus sample<GovernorStatus>() {
  return governor_status_sample();
}
template <>
inline SafetyStatus sample<SafetyStatus>() {
  return safety_status_sample();
}

// Every field, doubles with 17 significant digits.
std::string describe(const PlantState& m);
std::string describe(const ControlCommand& m);
std::string describe(const TargetReference& m);
std::string describe(const ObstacleMap& m);
std::string describe(const NmpcRequest& m);
std::string describe(const NmpcSolution& m);
std::string describe(const GovernorStatus& m);
std::string describe(const SafetyStatus& m);

// The topic name of docs/ARCHITECTURE.md for each type.
template <class T>
const char* topic_of();
template <>
inline const char* topic_of<PlantState>() {
  return topics::kPlantState;
}
template <>
inline const char* topic_of<ControlCommand>() {
  return topics::kControlCommand;
}
template <>
inline const char* topic_of<TargetReference>() {
  return topics::kTarget;
}
template <>
inline const char* topic_of<ObstacleMap>() {
  return topics::kObstacles;
}
template <>
inline const char* topic_of<NmpcRequest>() {
  return topics::kNmpcRequest;
}
template <>
inline const char* topic_of<NmpcSolution>() {
  return topics::kNmpcSolution;
}
template <>
inline const char* topic_of<GovernorStatus>() {
  return topics::kGovernorStatus;
}
template <>
inline const char* topic_of<SafetyStatus>() {
  return topics::kSafety;
}

}  // namespace fg::dds::testing
