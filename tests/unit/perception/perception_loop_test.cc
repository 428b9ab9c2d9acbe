// Perception's loop over in-memory topics, without DDS, on Fig. 3's world: the first map holds every
// obstacle (or, with a sensing radius, those within it of the start); a state that comes near an
// unknown obstacle brings a newer map with it; every valid state gets its true clearance on the
// ground truth; a state that is not one is rejected; a late map (fault injection) comes late.
#include "services/perception/perception_loop.h"

#include "common/config/scenario.h"
#include "services/common/convert.h"
#include "tests/support/in_memory_topics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>

namespace fg::services {
namespace {

using namespace std::chrono_literals;
using test_support::reader_of;
using test_support::Topic;
using test_support::writer_of;

class PerceptionLoopTest : public ::testing::Test {
 protected:
  PerceptionLoopTest()
      : scenario_(config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto")) {}

  PerceptionLoop loop(double sensing_radius, PerceptionLoop::Clock::duration lateness = 0s) {
    return PerceptionLoop(scenario_, "uav0", sensing_radius, lateness, kFirstVersion, {&states_, &maps_, &safety_});
  }
  // The vehicle at rest at (y, z) under the hover input.
  dds::PlantState state_at(std::int64_t seq, double y, double z) const {
    Model::State x = scenario_.initial_state;
    x(0) = y;
    x(1) = z;
    const model::PlanarQuadrotor plant(scenario_.vehicle);
    dds::PlantState s;
    s.vehicle_id = "uav0";
    s.seq = seq;
    s.x = to_vector(x);
    s.u_applied = to_vector(Model::Input(plant.equilibrium_input(plant.reference_of_state(x))));
    return s;
  }
  static bool has_id(const dds::ObstacleMap& m, std::uint32_t id) {
    return std::any_of(m.obstacles.begin(), m.obstacles.end(), [id](const dds::Obstacle& o) { return o.id == id; });
  }

  static constexpr std::uint64_t kFirstVersion = 1000;
  config::LoadedScenario scenario_;
  Topic<dds::PlantState> states_topic_;
  Topic<dds::ObstacleMap> maps_topic_;
  Topic<dds::SafetyStatus> safety_topic_;
  dds::Reader<dds::PlantState> states_ = reader_of(states_topic_);
  dds::Writer<dds::ObstacleMap> maps_ = writer_of(maps_topic_);
  dds::Writer<dds::SafetyStatus> safety_ = writer_of(safety_topic_);
};

TEST_F(PerceptionLoopTest, TheFirstMapHoldsEveryObstacleWithoutASensingRadius) {
  PerceptionLoop perception = loop(0.0);
  perception.start();
  const auto maps = maps_topic_.written_so_far();
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0].version, kFirstVersion + 1);
  EXPECT_EQ(maps[0].obstacles.size(), scenario_.obstacles.size());
  EXPECT_EQ(maps[0].vehicle_id, "uav0");
}

TEST_F(PerceptionLoopTest, ASensedObstacleBringsANewerMap) {
  PerceptionLoop perception = loop(2.0);
  perception.start();
  // o2 (index 1) is a circle of 0.6 m at [3.0, 0.1], 2.4 m from the start: unknown at first.
  ASSERT_EQ(maps_topic_.written_so_far().size(), 1u);
  const dds::ObstacleMap first = maps_topic_.written_so_far()[0];
  EXPECT_LT(first.obstacles.size(), scenario_.obstacles.size());
  EXPECT_FALSE(has_id(first, 1));
  states_topic_.deliver(state_at(1, 2.0, 0.0), "plant-w");
  ASSERT_TRUE(perception.step(10ms));
  const auto maps = maps_topic_.written_so_far();
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_GT(maps[1].version, first.version);
  EXPECT_TRUE(has_id(maps[1], 1)) << "o2, 0.4 m away, is not in the new map";
  EXPECT_EQ(perception.version(), maps[1].version);
}

TEST_F(PerceptionLoopTest, EachStateGetsItsTrueClearance) {
  PerceptionLoop perception = loop(0.0);
  perception.start();
  states_topic_.deliver(state_at(1, 0.0, 0.0), "plant-w");
  states_topic_.deliver(state_at(2, 3.0, 0.3), "plant-w");  // inside o2
  ASSERT_TRUE(perception.step(10ms));
  ASSERT_TRUE(perception.step(10ms));
  EXPECT_FALSE(perception.step(1ms)) << "a step without a state";
  const auto statuses = safety_topic_.written_so_far();
  ASSERT_EQ(statuses.size(), 2u);
  EXPECT_EQ(statuses[0].seq, 1);
  const model::PlanarQuadrotor plant(scenario_.vehicle);
  const geometry::DistanceQuery truth =
      scenario_.make_map().nearest(plant.position(state_from(state_at(1, 0.0, 0.0).x, "x")));
  EXPECT_DOUBLE_EQ(statuses[0].min_clearance_m, truth.distance);
  EXPECT_FALSE(statuses[0].clearance_violated);
  EXPECT_TRUE(statuses[1].clearance_violated);
  EXPECT_LT(statuses[1].min_clearance_m, 0.0);
  EXPECT_FALSE(statuses[1].input_bound_violated);
}

TEST_F(PerceptionLoopTest, AStateThatIsNotOneIsRejected) {
  PerceptionLoop perception = loop(0.0);
  perception.start();
  dds::PlantState broken = state_at(1, 0.0, 0.0);
  broken.x.resize(2);
  states_topic_.deliver(broken, "plant-w");
  EXPECT_TRUE(perception.step(10ms));
  EXPECT_TRUE(safety_topic_.written_so_far().empty());
}

TEST_F(PerceptionLoopTest, ALateMapComesLate) {
  PerceptionLoop perception = loop(0.0, 200ms);
  perception.start();
  EXPECT_TRUE(maps_topic_.written_so_far().empty()) << "the map was published on time";
  EXPECT_EQ(perception.wait(), 10ms) << "a map is due: the loop should poll often";
  for (const auto until = std::chrono::steady_clock::now() + 3s;
       maps_topic_.written_so_far().empty() && std::chrono::steady_clock::now() < until;)
    perception.step(perception.wait());
  EXPECT_EQ(maps_topic_.written_so_far().size(), 1u);
}

}  // namespace
}  // namespace fg::services
