#pragma once
// Loading and validating a scenario file (protobuf text format, idl/scenario.proto). Every problem is
// one ScenarioError whose message names the file, line, column and field.
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"
#include "common/model/planar_quadrotor.h"
#include "idl/scenario.pb.h"

#include <Eigen/Core>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::config {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MissionTarget {
  double time = 0.0;
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
};

struct NmpcTuning {
  int horizon = 5;
  int sqp_max_iterations = 15;
  int qp_max_iterations = 25;
  bool exact_hessian = true;  // Tuning.sqp_exact_hessian
};

// Caps on what a scenario may ask, checked before any work: the bounds of the DDS types
// (common/dds/messages.h, the same numbers) and a file size far above any world of that many obstacles.
inline constexpr int kMaxObstacles = 4096;
inline constexpr int kMaxHorizon = 200;
inline constexpr std::size_t kMaxScenarioBytes = 16u << 20;
inline constexpr std::size_t kMaxNameLength = 64;

// Whether `name` may name an output folder: 1..kMaxNameLength of [A-Za-z0-9_.-], not starting with '.'.
bool is_safe_name(const std::string& name);

// A scenario with every default applied and every number checked.
struct LoadedScenario {
  std::string name;  // is_safe_name; the file's stem when the scenario names none
  std::string path;
  Scenario proto;  // as written, defaults resolvable through the proto2 accessors
  model::PlanarQuadrotorParameters vehicle;
  Eigen::Matrix<double, 6, 1> initial_state = Eigen::Matrix<double, 6, 1>::Zero();
  std::vector<geometry::ObstacleSpec> obstacles;
  std::vector<std::string> obstacle_names;
  double sensing_radius = 0.0;  // 0 = unlimited
  control::CostTuning cost;
  control::GovernorTuning governor;
  NmpcTuning nmpc;
  int model_substeps = 1;
  int plant_substeps = 20;
  std::vector<MissionTarget> targets;
  double duration = 0.0;

  geometry::ObstacleMap make_map() const;  // every obstacle of the world (ground truth)
};

LoadedScenario load_scenario_file(const std::string& path);
// `source_name` is what errors call the text (a path, or "<string>").
LoadedScenario parse_scenario(const std::string& text, const std::string& source_name);

}  // namespace fg::config
