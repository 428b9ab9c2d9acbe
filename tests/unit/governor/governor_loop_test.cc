// The governor's loop over in-memory endpoints, without DDS: it starts once it has the map and a
// target, steps Algorithm 1 (here ERG+PSC, which asks no NMPC) on each plant state, and writes one
// command and one status per step; it takes targets and maps only from their topics' writers
// (fgctl's mission, perception), and refuses states out of the plant's sequence.
#include "services/governor/governor_loop.h"

#include "common/config/scenario.h"
#include "common/control/erg_psc.h"
#include "tests/support/in_memory_topics.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace fg::services {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

using test_support::reader_of;
using test_support::Topic;
using test_support::writer_of;

// Which participant wrote what ("" not of this run).
const auto participant_of = test_support::discovery_of(
    {{"perception-w", "perception"}, {"mission-w", "fgctl"}, {"stranger-w", ""}, {"nmpc-w", "nmpc"}});

class GovernorLoopTest : public ::testing::Test {
 protected:
  GovernorLoopTest()
      : scenario_(config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto")),
        stack_(scenario_, 5),
        loop_("uav0", scenario_.vehicle.collision_radius, scenario_.governor.sample_time, participant_of),
        client_(stack_.model, requests_, solutions_, "uav0", loop_.map(), [this] { return loop_.map_version(); }),
        controller_(stack_.law, loop_.map(), scenario_.governor) {
    loop_.attach(
        {&controller_, &client_, &states_, &solutions_, &maps_, &targets_, &requests_, &commands_, &statuses_});
  }
  ~GovernorLoopTest() override {
    loop_.stop();
    if (runner_.joinable()) runner_.join();
    loop_.detach();
  }

  void start() {
    runner_ = std::thread([this] {
      try {
        loop_.run(false);
      } catch (const std::exception& e) {
        failure_ = e.what();
      }
    });
  }

  dds::ObstacleMap map() const {
    dds::ObstacleMap m;
    m.vehicle_id = "uav0";
    m.version = 1'000'000;
    m.vehicle_radius = scenario_.vehicle.collision_radius;
    m.sensing_radius = 0.0;  // the whole world is known
    return m;                // no obstacle: the vehicle may fly straight
  }
  dds::TargetReference target(std::int64_t seq, double y, double z) const {
    dds::TargetReference t;
    t.vehicle_id = "uav0";
    t.seq = seq;
    t.r = {y, z, 0.0};
    t.requested_at_s = 0.0;
    return t;
  }
  dds::PlantState state(std::int64_t seq) const {
    dds::PlantState s;
    s.vehicle_id = "uav0";
    s.seq = seq;
    s.sim_time_s = static_cast<double>(seq) * scenario_.governor.sample_time;
    s.x = to_vector(scenario_.initial_state);
    return s;
  }
  // Delivers `s` and waits until the loop has written `commands` commands in all.
  bool step(const dds::PlantState& s, std::size_t commands) {
    states_topic_.deliver(s, "plant-w");
    loop_.on_states();
    for (const auto until = Clock::now() + 5s; Clock::now() < until;) {
      if (commands_topic_.written_so_far().size() >= commands) return true;
      std::this_thread::sleep_for(1ms);
    }
    return false;
  }

  config::LoadedScenario scenario_;
  ControlStack stack_;
  Topic<dds::PlantState> states_topic_;
  Topic<dds::NmpcSolution> solutions_topic_;
  Topic<dds::ObstacleMap> maps_topic_;
  Topic<dds::TargetReference> targets_topic_;
  Topic<dds::NmpcRequest> requests_topic_;
  Topic<dds::ControlCommand> commands_topic_;
  Topic<dds::GovernorStatus> statuses_topic_;
  dds::Reader<dds::PlantState> states_ = reader_of(states_topic_);
  dds::Reader<dds::NmpcSolution> solutions_ = reader_of(solutions_topic_);
  dds::Reader<dds::ObstacleMap> maps_ = reader_of(maps_topic_);
  dds::Reader<dds::TargetReference> targets_ = reader_of(targets_topic_);
  dds::Writer<dds::NmpcRequest> requests_ = writer_of(requests_topic_);
  dds::Writer<dds::ControlCommand> commands_ = writer_of(commands_topic_);
  dds::Writer<dds::GovernorStatus> statuses_ = writer_of(statuses_topic_);
  GovernorLoop loop_;
  DdsNmpcClient client_;
  control::ErgPsc<Model> controller_;
  std::thread runner_;
  std::string failure_;
};

TEST_F(GovernorLoopTest, StepsEachStateOnceWithTheMissionsTargetOnly) {
  maps_topic_.deliver(map(), "stranger-w");  // refused: not perception's
  maps_topic_.deliver(map(), "perception-w");
  targets_topic_.deliver(target(0, 9.0, 0.0), "mission-w");
  targets_topic_.deliver(target(0, 100.0, 0.0),
                         "stranger-w");  // refused: not fgctl's mission (else it would replace it)
  start();
  ASSERT_TRUE(step(state(0), 1)) << "no command for state 0";
  ASSERT_TRUE(step(state(1), 2)) << "no command for state 1";
  ASSERT_TRUE(step(state(1), 3)) << "a repeated state (the plant asking again) gets the last command again";
  const auto commands = commands_topic_.written_so_far();
  EXPECT_EQ(commands[0].seq, 0);
  EXPECT_EQ(commands[1].seq, 1);
  EXPECT_EQ(commands[2].seq, 1);
  const auto statuses = statuses_topic_.written_so_far();
  ASSERT_EQ(statuses.size(), 2u) << "one status per step, none for the repeat";
  // The governor heads for the mission's target, not the stranger's: v moves toward +y, never past 9.
  EXPECT_GE(commands[1].v[0], 0.0);
  EXPECT_LE(commands[1].v[0], 9.0);
  EXPECT_EQ(loop_.targets_refused(), 1u);
  EXPECT_EQ(loop_.map_refusals(), "not perception's 1");
  EXPECT_EQ(loop_.last_seq(), 1);
  EXPECT_TRUE(requests_topic_.written_so_far().empty()) << "ERG+PSC asks no NMPC";
  EXPECT_EQ(failure_, "");
}

TEST_F(GovernorLoopTest, RefusesAStateThatDoesNotFitThePlantsSequence) {
  maps_topic_.deliver(map(), "perception-w");
  targets_topic_.deliver(target(0, 9.0, 0.0), "mission-w");
  start();
  ASSERT_TRUE(step(state(0), 1));
  dds::PlantState forged = state(2);
  forged.sim_time_s = 123.0;  // its time is not its step's
  states_topic_.deliver(forged, "plant-w");
  loop_.on_states();
  ASSERT_TRUE(step(state(1), 2));
  EXPECT_EQ(loop_.states_refused(), 1u);
  EXPECT_EQ(commands_topic_.written_so_far().back().seq, 1);
}

}  // namespace
}  // namespace fg::services
