#pragma once
// The project's own message structs, one per type of idl/fg_msgs.idl (module fg::msg). Services and
// fgctl use only these; the backends convert them to and from the vendors' generated types. Field
// names, order and meaning are those of the IDL; the bounds are its constants.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fg::dds {

namespace bounds {
inline constexpr int kMaxStateDim = 16;
inline constexpr int kMaxInputDim = 8;
inline constexpr int kMaxHorizon = 200;
inline constexpr int kMaxTrajStates = 3216;
inline constexpr int kMaxTrajInputs = 1600;
inline constexpr int kMaxObstacles = 4096;
inline constexpr int kMaxVertices = 64;
inline constexpr int kMaxText = 255;
inline constexpr int kMaxVehicleId = 63;
}  // namespace bounds

// Enumerators in IDL order; the integer values are the wire values.
enum class CommandSource : std::int32_t { kInit, kNmpc, kFallback, kPsc, kFailsafe };
inline constexpr std::int32_t kCommandSourceCount = 5;
enum class Decision : std::int32_t {
  kInit,
  kApplied,
  kHeld,
  kStaticInadmissible,
  kDynamicCheckFailed,
  kSolverFailed,
  kUngoverned
};
inline constexpr std::int32_t kDecisionCount = 7;
enum class SolverStatus : std::int32_t {
  kConverged,
  kIterationLimit,
  kQpFailure,
  kLineSearchFailure,
  kNonFiniteInput,
  kDeadline,
  kRejected
};
inline constexpr std::int32_t kSolverStatusCount = 7;
enum class ShapeKind : std::int32_t { kSphere, kEllipsoid, kBox, kConvexPolytope };
inline constexpr std::int32_t kShapeKindCount = 4;

using Vec3 = std::array<double, 3>;

struct PlantState {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  double sim_time_s = 0.0;
  std::vector<double> x;
  std::vector<double> u_applied;
};

struct ControlCommand {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  std::vector<double> u;
  Vec3 v{};
  CommandSource source = CommandSource::kInit;
  std::vector<double> backup_states;  // ξ(0..M), flat: the backup from step seq + 1 on (fg_msgs.idl)
  std::vector<double> backup_inputs;  // μ(0..M−1), flat
};

struct TargetReference {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  Vec3 r{};
  double requested_at_s = 0.0;
};

struct Obstacle {
  std::uint32_t id = 0;
  ShapeKind kind = ShapeKind::kSphere;
  Vec3 center{};
  double radius = 0.0;
  Vec3 extent{};
  std::array<double, 4> orientation{1.0, 0.0, 0.0, 0.0};  // (w, x, y, z)
  std::vector<Vec3> vertices;
};

struct ObstacleMap {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::uint64_t version = 0;
  double vehicle_radius = 0.0;
  std::vector<Obstacle> obstacles;
  double sensing_radius = 0.0;  // 0: the whole world; else every obstacle within it of sensed_at
  Vec3 sensed_at{};
};

struct NmpcRequest {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  std::uint64_t map_version = 0;
  std::int32_t horizon = 0;
  std::int32_t state_dim = 0;
  std::int32_t input_dim = 0;
  std::vector<double> x;
  Vec3 v{};
  std::vector<double> warm_states;  // (horizon + 1) * state_dim, stage-major
  std::vector<double> warm_inputs;  // horizon * input_dim, stage-major
  double deadline_s = 0.0;
};

struct NmpcSolution {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  SolverStatus status = SolverStatus::kRejected;
  bool solved = false;
  std::string reason;
  std::uint64_t map_version = 0;
  std::int32_t horizon = 0;
  std::int32_t state_dim = 0;
  std::int32_t input_dim = 0;
  std::int32_t sqp_iterations = 0;
  std::int32_t qp_iterations = 0;
  double solve_time_s = 0.0;
  double kkt_residual = 0.0;
  std::vector<double> states;
  std::vector<double> inputs;
};

struct DsmParts {
  double value = 0.0;
  double trajectory = 0.0;
  double terminal_energy = 0.0;
  double obstacles = 0.0;
  std::vector<double> inputs;  // per input bound
  std::vector<double> states;  // per state bound
  double energy = 0.0;
  double energy_max = 0.0;
  std::int32_t critical_step = 0;
};

struct GovernorStatus {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  Vec3 v{};
  Vec3 r{};
  double kappa = 0.0;
  DsmParts dsm;
  DsmParts dsm_candidate;
  bool candidate_evaluated = false;
  Decision decision = Decision::kInit;
  std::string reason;
  CommandSource source = CommandSource::kInit;
  std::int32_t static_iterations = 0;
  std::int32_t sqp_iterations = 0;
  double governor_time_s = 0.0;
  double nmpc_time_s = 0.0;
  double transport_time_s = 0.0;
  double total_time_s = 0.0;
};

struct SafetyStatus {
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // stamped by the writer's participant (ParticipantConfig::run_id)
  std::int64_t seq = 0;
  double sim_time_s = 0.0;
  double min_clearance_m = 0.0;
  std::int32_t nearest_obstacle = -1;
  bool clearance_violated = false;
  bool state_bound_violated = false;
  bool input_bound_violated = false;
};

// The closed set of topic types; backends switch on it.
enum class TypeId {
  kPlantState,
  kControlCommand,
  kTargetReference,
  kObstacleMap,
  kNmpcRequest,
  kNmpcSolution,
  kGovernorStatus,
  kSafetyStatus
};

template <class T>
struct TypeTraits;
#define FG_DDS_TYPE(T)                                       \
  template <>                                                \
  struct TypeTraits<T> {                                     \
    static constexpr TypeId id = TypeId::k##T;               \
    static constexpr const char* type_name = "fg::msg::" #T; \
  };
FG_DDS_TYPE(PlantState)
FG_DDS_TYPE(ControlCommand)
FG_DDS_TYPE(TargetReference)
FG_DDS_TYPE(ObstacleMap)
FG_DDS_TYPE(NmpcRequest)
FG_DDS_TYPE(NmpcSolution)
FG_DDS_TYPE(GovernorStatus)
FG_DDS_TYPE(SafetyStatus)
#undef FG_DDS_TYPE

const char* type_name(TypeId id);

// The topic names of docs/ARCHITECTURE.md.
namespace topics {
inline constexpr const char* kPlantState = "fg/plant/state";
inline constexpr const char* kControlCommand = "fg/control/command";
inline constexpr const char* kTarget = "fg/mission/target";
inline constexpr const char* kObstacles = "fg/perception/obstacles";
inline constexpr const char* kNmpcRequest = "fg/nmpc/request";
inline constexpr const char* kNmpcSolution = "fg/nmpc/solution";
inline constexpr const char* kGovernorStatus = "fg/governor/status";
inline constexpr const char* kSafety = "fg/safety/clearance";
}  // namespace topics

}  // namespace fg::dds
