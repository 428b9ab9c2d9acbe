// validate(): a good sample of every type passes; NaN, out-of-range enums, oversize sequences and
// inconsistent sizes are rejected with a reason naming the field.
#include "common/dds/validate.h"

#include "tests/unit/dds/samples.h"

#include <gtest/gtest.h>

#include <limits>

namespace fg::dds {
namespace {

using testing::sample;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class T>
std::string rejection(const T& msg) {
  std::string why;
  EXPECT_FALSE(validate(msg, &why));
  EXPECT_FALSE(why.empty());
  return why;
}

template <class T>
void expect_valid(const T& msg) {
  std::string why;
  EXPECT_TRUE(validate(msg, &why)) << why;
}

TEST(DdsValidate, EverySampleIsValid) {
  expect_valid(sample<PlantState>());
  expect_valid(sample<ControlCommand>());
  expect_valid(sample<TargetReference>());
  expect_valid(sample<ObstacleMap>());
  expect_valid(testing::large_obstacle_map(bounds::kMaxObstacles));
  expect_valid(sample<NmpcRequest>());
  expect_valid(sample<NmpcSolution>());
  expect_valid(sample<GovernorStatus>());
  expect_valid(sample<SafetyStatus>());
}

TEST(DdsValidate, NullReasonIsAllowed) {
  auto m = sample<PlantState>();
  m.x[0] = kNaN;
  EXPECT_FALSE(validate(m, nullptr));
}

TEST(DdsValidate, VehicleId) {
  auto m = sample<PlantState>();
  m.vehicle_id.clear();
  EXPECT_NE(rejection(m).find("vehicle_id"), std::string::npos);
  m.vehicle_id = std::string(bounds::kMaxVehicleId, 'q');
  expect_valid(m);
  m.vehicle_id += "q";
  EXPECT_NE(rejection(m).find("exceeds its bound 63"), std::string::npos);
  m.vehicle_id = std::string("quad\n1");
  EXPECT_NE(rejection(m).find("control character"), std::string::npos);
}

TEST(DdsValidate, PlantState) {
  auto m = sample<PlantState>();
  m.x[3] = kNaN;
  EXPECT_NE(rejection(m).find("x[3]: not finite"), std::string::npos);
  m = sample<PlantState>();
  m.u_applied.assign(bounds::kMaxInputDim + 1, 0.0);
  EXPECT_NE(rejection(m).find("u_applied: size 9 exceeds its bound 8"), std::string::npos);
  m = sample<PlantState>();
  m.x.clear();
  EXPECT_NE(rejection(m).find("x: empty"), std::string::npos);
  m = sample<PlantState>();
  m.seq = -1;
  EXPECT_NE(rejection(m).find("seq: negative"), std::string::npos);
  m = sample<PlantState>();
  m.sim_time_s = std::numeric_limits<double>::infinity();
  EXPECT_NE(rejection(m).find("sim_time_s"), std::string::npos);
}

TEST(DdsValidate, ControlCommand) {
  auto m = sample<ControlCommand>();
  m.source = static_cast<CommandSource>(kCommandSourceCount);
  EXPECT_NE(rejection(m).find("source: enum value 5 is no enumerator"), std::string::npos);
  m = sample<ControlCommand>();
  m.source = static_cast<CommandSource>(-1);
  EXPECT_NE(rejection(m).find("source"), std::string::npos);
  m = sample<ControlCommand>();
  m.v[2] = kNaN;
  EXPECT_NE(rejection(m).find("v[2]"), std::string::npos);
  m = sample<ControlCommand>();
  m.u.assign(bounds::kMaxInputDim + 1, 1.0);
  EXPECT_NE(rejection(m).find("u: size 9"), std::string::npos);
  // The backup: finite, M inputs of u's dimension and M + 1 states, or none at all.
  m = sample<ControlCommand>();
  m.backup_inputs.pop_back();
  EXPECT_NE(rejection(m).find("backup_inputs: not a whole number of inputs"), std::string::npos) << rejection(m);
  m = sample<ControlCommand>();
  m.backup_states.pop_back();
  EXPECT_NE(rejection(m).find("backup_states: not M + 1 states"), std::string::npos) << rejection(m);
  m = sample<ControlCommand>();
  m.backup_inputs.clear();
  EXPECT_NE(rejection(m).find("backup_states"), std::string::npos) << rejection(m);
  m = sample<ControlCommand>();
  m.backup_states[3] = kNaN;
  EXPECT_NE(rejection(m).find("backup_states[3]"), std::string::npos) << rejection(m);
  m.backup_states.clear();
  m.backup_inputs.clear();
  expect_valid(m);
}

TEST(DdsValidate, TargetReference) {
  auto m = sample<TargetReference>();
  m.r[1] = kNaN;
  EXPECT_NE(rejection(m).find("r[1]"), std::string::npos);
  m = sample<TargetReference>();
  m.requested_at_s = -std::numeric_limits<double>::infinity();
  EXPECT_NE(rejection(m).find("requested_at_s"), std::string::npos);
}

TEST(DdsValidate, ObstacleMap) {
  auto m = sample<ObstacleMap>();
  m.obstacles[1].kind = static_cast<ShapeKind>(kShapeKindCount);
  EXPECT_NE(rejection(m).find("obstacles[1].kind: enum value 4"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[0].orientation = {1.0, 0.1, 0.0, 0.0};
  EXPECT_NE(rejection(m).find("obstacles[0].orientation: not a unit quaternion"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[2].center[0] = kNaN;
  EXPECT_NE(rejection(m).find("obstacles[2].center[0]"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[0].radius = 0.0;
  EXPECT_NE(rejection(m).find("positive radius"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[2].extent[1] = -1.0;
  EXPECT_NE(rejection(m).find("obstacles[2].extent"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[3].vertices.resize(2);
  EXPECT_NE(rejection(m).find("at least 3 vertices"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[3].vertices.resize(bounds::kMaxVertices + 1);
  EXPECT_NE(rejection(m).find("obstacles[3].vertices: size 65 exceeds its bound 64"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[3].vertices[2][1] = kNaN;
  EXPECT_NE(rejection(m).find("obstacles[3].vertices[2][1]: not finite"), std::string::npos);
  m = sample<ObstacleMap>();
  m.obstacles[0].vertices.push_back({0.0, 0.0, 0.0});
  EXPECT_NE(rejection(m).find("only a convex polytope has vertices"), std::string::npos);
  m = testing::large_obstacle_map(bounds::kMaxObstacles + 1);
  EXPECT_NE(rejection(m).find("obstacles: size 4097 exceeds its bound 4096"), std::string::npos);
  m = sample<ObstacleMap>();
  m.vehicle_radius = -0.1;
  EXPECT_NE(rejection(m).find("vehicle_radius: negative"), std::string::npos);
}

TEST(DdsValidate, NmpcRequest) {
  auto m = sample<NmpcRequest>();
  m.warm_states.pop_back();
  EXPECT_NE(rejection(m).find("warm_states: size 23, expected (horizon + 1) * state_dim = 24"), std::string::npos);
  m = sample<NmpcRequest>();
  m.warm_inputs.push_back(0.0);
  EXPECT_NE(rejection(m).find("warm_inputs: size 7, expected horizon * input_dim = 6"), std::string::npos);
  m = sample<NmpcRequest>();
  m.x.pop_back();
  EXPECT_NE(rejection(m).find("x: size 5, expected state_dim = 6"), std::string::npos);
  m = sample<NmpcRequest>();
  m.horizon = bounds::kMaxHorizon + 1;
  EXPECT_NE(rejection(m).find("horizon: 201 outside 1..200"), std::string::npos);
  m = sample<NmpcRequest>();
  m.warm_states.assign(bounds::kMaxTrajStates + 1, 0.0);
  EXPECT_NE(rejection(m).find("warm_states: size 3217 exceeds its bound 3216"), std::string::npos);
  m = sample<NmpcRequest>();
  m.warm_inputs[4] = kNaN;
  EXPECT_NE(rejection(m).find("warm_inputs[4]"), std::string::npos);
  m = sample<NmpcRequest>();
  m.deadline_s = 0.0;
  EXPECT_NE(rejection(m).find("deadline_s: not positive"), std::string::npos);
}

TEST(DdsValidate, NmpcSolution) {
  auto m = sample<NmpcSolution>();
  m.status = static_cast<SolverStatus>(kSolverStatusCount);
  EXPECT_NE(rejection(m).find("status: enum value 7"), std::string::npos);
  m = sample<NmpcSolution>();
  m.states.pop_back();
  EXPECT_NE(rejection(m).find("states: size 29, expected (horizon + 1) * state_dim = 30"), std::string::npos);
  m = sample<NmpcSolution>();
  m.inputs[0] = kNaN;
  EXPECT_NE(rejection(m).find("inputs[0]"), std::string::npos);
  m = sample<NmpcSolution>();
  m.reason = std::string(bounds::kMaxText + 1, 'r');
  EXPECT_NE(rejection(m).find("reason: size 256 exceeds its bound 255"), std::string::npos);
  m = sample<NmpcSolution>();
  m.kkt_residual = kNaN;
  EXPECT_NE(rejection(m).find("kkt_residual: NaN"), std::string::npos);
  m = sample<NmpcSolution>();
  m.inputs.assign(bounds::kMaxTrajInputs + 1, 0.0);
  EXPECT_NE(rejection(m).find("inputs: size 1601 exceeds its bound 1600"), std::string::npos);
}

TEST(DdsValidate, UnsolvedSolutionMayCarryNoTrajectories) {
  auto m = sample<NmpcSolution>();
  m.solved = false;
  m.status = SolverStatus::kRejected;
  m.horizon = 0;
  m.state_dim = 0;
  m.input_dim = 0;
  m.states.clear();
  m.inputs.clear();
  expect_valid(m);
  m.solved = true;
  EXPECT_NE(rejection(m).find("horizon: 0 outside 1..200"), std::string::npos);
}

TEST(DdsValidate, GovernorStatus) {
  auto m = sample<GovernorStatus>();
  m.decision = static_cast<Decision>(kDecisionCount);
  EXPECT_NE(rejection(m).find("decision: enum value 7"), std::string::npos);
  m = sample<GovernorStatus>();
  m.source = static_cast<CommandSource>(99);
  EXPECT_NE(rejection(m).find("source: enum value 99"), std::string::npos);
  m = sample<GovernorStatus>();
  m.dsm_candidate.energy = kNaN;
  EXPECT_NE(rejection(m).find("dsm_candidate.energy: NaN"), std::string::npos);
  m = sample<GovernorStatus>();
  m.dsm.obstacles = std::numeric_limits<double>::infinity();
  expect_valid(m);
  m = sample<GovernorStatus>();
  m.kappa = kNaN;
  EXPECT_NE(rejection(m).find("kappa"), std::string::npos);
  m = sample<GovernorStatus>();
  m.total_time_s = -1.0;
  EXPECT_NE(rejection(m).find("total_time_s: negative"), std::string::npos);
}

TEST(DdsValidate, SafetyStatus) {
  auto m = sample<SafetyStatus>();
  m.min_clearance_m = kNaN;
  EXPECT_NE(rejection(m).find("min_clearance_m: NaN"), std::string::npos);
  m = sample<SafetyStatus>();
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  m.nearest_obstacle = -1;
  expect_valid(m);
  m.nearest_obstacle = -2;
  EXPECT_NE(rejection(m).find("nearest_obstacle"), std::string::npos);
  m = sample<SafetyStatus>();
  m.sim_time_s = kNaN;
  EXPECT_NE(rejection(m).find("sim_time_s"), std::string::npos);
}

TEST(DdsValidate, EnumFromWire) {
  EXPECT_EQ(enum_from_wire<ShapeKind>(3), ShapeKind::kConvexPolytope);
  EXPECT_FALSE(enum_from_wire<ShapeKind>(4).has_value());
  EXPECT_FALSE(enum_from_wire<Decision>(-1).has_value());
  EXPECT_EQ(enum_from_wire<SolverStatus>(6), SolverStatus::kRejected);
}

}  // namespace
}  // namespace fg::dds
