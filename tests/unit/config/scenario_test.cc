#include "common/config/scenario.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

namespace fg::config {
namespace {

const char* kMinimal = R"(name: "t"
world {
  obstacles { circle { center: [3, 0] radius: 0.5 } }
}
mission {
  targets { time: 0 r: [1, 0] }
  duration: 5
}
)";

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.textproto");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Scenario, DefaultsAreThePapers) {
  const LoadedScenario s = parse_scenario(kMinimal, "t");
  EXPECT_DOUBLE_EQ(s.vehicle.mass, 2.0);
  EXPECT_DOUBLE_EQ(s.vehicle.inertia, 0.0417);
  EXPECT_DOUBLE_EQ(s.vehicle.thrust_max, 40.0);
  EXPECT_DOUBLE_EQ(s.vehicle.lateral_speed_max, 3.0);
  EXPECT_DOUBLE_EQ(s.vehicle.collision_radius, 0.375);
  EXPECT_EQ(s.cost.state_weights, (std::vector<double>{200, 200, 20, 0, 0, 0}));
  EXPECT_EQ(s.cost.input_weights, (std::vector<double>{2, 20}));
  EXPECT_DOUBLE_EQ(s.cost.slack_weight, 1e6);
  EXPECT_EQ(s.nmpc.sqp_max_iterations, 15);
  EXPECT_EQ(s.nmpc.qp_max_iterations, 25);
  EXPECT_EQ(s.governor.prediction_steps, 100);
  EXPECT_DOUBLE_EQ(s.governor.obstacle_margin, 0.02);
  EXPECT_DOUBLE_EQ(s.governor.kappa_rate, 0.8);
  EXPECT_EQ(s.governor.static_iterations, 5);
  EXPECT_DOUBLE_EQ(s.governor.nf_influence, 0.75);
  EXPECT_DOUBLE_EQ(s.governor.nf_static_margin, 0.07);
  EXPECT_DOUBLE_EQ(s.governor.nf_circulation, 0.2);
  EXPECT_EQ(s.governor.nf_mode, control::NavigationFieldMode::kCommittedSide);
  EXPECT_DOUBLE_EQ(s.governor.sample_time, 0.05);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.targets.size(), 1u);
}

TEST(Scenario, ShippedScenariosLoad) {
  for (const char* name : {"paper_fig3", "paper_fig3_long"}) {
    const LoadedScenario s =
        load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/" + name + ".textproto");
    EXPECT_EQ(s.obstacles.size(), 15u) << name;
    EXPECT_EQ(s.targets.size(), 4u) << name;
    EXPECT_EQ(s.targets.back().r, Eigen::Vector2d(0.9, 1.1));
  }
}

TEST(Scenario, ErrorsNameFileLineAndField) {
  // Unknown field: the parser's own message, with line and column.
  std::string e = error_of(replace(kMinimal, "name: \"t\"", "name: \"t\"\nbogus: 3"));
  EXPECT_NE(e.find("bad.textproto:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("bogus"), std::string::npos) << e;
  // Wrong type.
  e = error_of(replace(kMinimal, "radius: 0.5", "radius: \"big\""));
  EXPECT_NE(e.find("bad.textproto:3:"), std::string::npos) << e;
  // radius <= 0.
  e = error_of(replace(kMinimal, "radius: 0.5", "radius: -0.5"));
  EXPECT_NE(e.find("bad.textproto:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("world.obstacles[0].circle.radius: must be > 0"), std::string::npos) << e;
  // NaN.
  e = error_of(replace(kMinimal, "center: [3, 0]", "center: [nan, 0]"));
  EXPECT_NE(e.find("bad.textproto:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("world.obstacles[0].circle.center[0]: must be a finite number"), std::string::npos) << e;
  // An obstacle over the start.
  e = error_of(replace(kMinimal, "center: [3, 0]", "center: [0.5, 0]"));
  EXPECT_NE(e.find("world.obstacles[0]: overlaps the vehicle at its initial position"), std::string::npos) << e;
  // Wrong arity and missing pieces.
  e = error_of(replace(kMinimal, "r: [1, 0]", "r: [1, 0, 2]"));
  EXPECT_NE(e.find("bad.textproto:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("mission.targets[0].r: expected 2 numbers"), std::string::npos) << e;
  e = error_of(replace(kMinimal, "duration: 5", ""));
  EXPECT_NE(e.find("mission: duration is missing"), std::string::npos) << e;
  e = error_of(replace(kMinimal, "name: \"t\"", "name: \"t\"\ntuning { kappa_rate: 1.5 }"));
  EXPECT_NE(e.find("tuning.kappa_rate: lambda must be in (0, 1)"), std::string::npos) << e;
  e = error_of(replace(kMinimal, "name: \"t\"", "name: \"t\"\nvehicle { thrust_max: 5 }"));
  EXPECT_NE(e.find("vehicle: planar quadrotor: hover thrust"), std::string::npos) << e;
  e = error_of(replace(
      kMinimal, "circle { center: [3, 0] radius: 0.5 }",
      "polygon { vertices { p: [2, 0] } vertices { p: [3, 1] } vertices { p: [2.5, 0.2] } vertices { p: [4, 0] } }"));
  EXPECT_NE(e.find("world.obstacles[0].polygon"), std::string::npos) << e;
}

TEST(Scenario, MissingFileIsAClearError) {
  try {
    load_scenario_file("/nonexistent/scenario.textproto");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.textproto: cannot open"), std::string::npos);
  }
}

// Caps and names, refused before any work: a name that could leave out/, a world or a horizon
// beyond what the DDS types carry, a file far beyond any world's size. Each within a second.
TEST(Scenario, CapsAndNamesAreCheckedBeforeAnyWork) {
  for (const char* bad : {"../escape", "a/b", ".hidden", "", "name with space"}) {
    const std::string e = error_of(replace(kMinimal, "name: \"t\"", std::string("name: \"") + bad + "\""));
    EXPECT_NE(e.find("name: '" + std::string(bad) + "' cannot name an output folder"), std::string::npos) << e;
  }
  EXPECT_EQ(parse_scenario(replace(kMinimal, "name: \"t\"\n", ""), "../dir/My World!.textproto").name, "My_World_");

  std::string obstacles;
  for (int i = 0; i < 100000; ++i)
    obstacles += "obstacles { circle { center: [" + std::to_string(10 + i) + ", 0] radius: 0.1 } }\n";
  const auto started = std::chrono::steady_clock::now();
  std::string e = error_of(replace(kMinimal, "world {\n", "world {\n" + obstacles));
  EXPECT_NE(e.find("world.obstacles: 100001 obstacles, over the cap of 4096"), std::string::npos) << e.substr(0, 300);
  e = error_of(replace(kMinimal, "name: \"t\"", "name: \"t\"\ntuning { horizon: 100000 }"));
  EXPECT_NE(e.find("tuning.horizon: must be <= 200"), std::string::npos) << e;
  RecordProperty(
      "refusals_ms",
      std::to_string(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count()));

  const std::string big = ::testing::TempDir() + "scenario_test_big.textproto";
  std::ofstream(big) << std::string(kMaxScenarioBytes + 1, ' ');
  try {
    load_scenario_file(big);
    FAIL() << "no error for a file over the cap";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("over the cap"), std::string::npos) << error.what();
  }
}

// A map of 4,096 obstacles (the cap) is built once, not once per obstacle: the same distances as
// one built by add() after add(), and one version step.
TEST(Scenario, AMapAtTheCapIsBuiltInOnePass) {
  std::string obstacles;
  for (int i = 0; i < kMaxObstacles; ++i)
    obstacles += "obstacles { circle { center: [" + std::to_string(5 + (i % 64)) + ", " + std::to_string(-32 + i / 64) +
                 "] radius: 0.2 } }\n";
  const LoadedScenario s = parse_scenario(
      replace(kMinimal, "world {\n  obstacles { circle { center: [3, 0] radius: 0.5 } }\n", "world {\n" + obstacles),
      "cap.textproto");
  ASSERT_EQ(s.obstacles.size(), static_cast<std::size_t>(kMaxObstacles));
  const geometry::ObstacleMap batch = s.make_map();
  geometry::ObstacleMap one_by_one(batch.vehicle_radius());
  for (int i = 0; i < 300; ++i) one_by_one.add(s.obstacles[static_cast<std::size_t>(i)]);
  geometry::ObstacleMap first_300(batch.vehicle_radius());
  first_300.add_all({s.obstacles.begin(), s.obstacles.begin() + 300});
  EXPECT_EQ(batch.version(), geometry::ObstacleMap(batch.vehicle_radius()).version() + 1);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20.5, 3.3, 0), Eigen::Vector3d(60, -40, 0)}) {
    EXPECT_EQ(first_300.min_distance(p), one_by_one.min_distance(p));
    EXPECT_GT(batch.min_distance(p), -1.0);
  }
}

}  // namespace
}  // namespace fg::config
