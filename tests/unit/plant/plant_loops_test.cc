// The plant simulator's loops over an in-memory command topic, without DDS: lockstep applies each
// command once, on its step; real time steps on the clock; both refuse a writer that is not the
// governor's, saturate a command outside the actuator limits, and fly the failsafe when commands
// stop. A state that is no longer finite ends the run in failure.
#include "services/plant_sim/plant_loops.h"

#include "common/config/scenario.h"
#include "tests/support/in_memory_topics.h"

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace fg::services {
namespace {

using namespace std::chrono_literals;
using test_support::reader_of;
using test_support::Topic;

class PlantLoops : public ::testing::Test {
 protected:
  PlantLoops()
      : scenario_(config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto")),
        stack_(scenario_, 1),
        plant_(scenario_, {}),
        failsafe_(Failsafe::kHover, plant_.vehicle(), stack_.law, plant_.x()),
        limits_(plant_.vehicle()),
        writers_(dds::topics::kControlCommand, "governor", WriterFilter::Unnamed::kTake,
                 test_support::discovery_of({{"governor-w", "governor"}, {"stranger-w", ""}})) {}

  dds::ControlCommand command(std::int64_t seq, const Model::Input& u) const {
    dds::ControlCommand c;
    c.vehicle_id = "uav0";
    c.seq = seq;
    c.u = to_vector(u);
    return c;
  }
  Model::Input hover() const { return plant_.hover(); }

  // The steps the loop took: each state published, and each input it stepped under.
  PlantSteps steps() {
    return {[this](int k) {
              std::lock_guard<std::mutex> lock(mutex_);
              published_.push_back(k);
            },
            [this](const Model::Input& u) {
              std::lock_guard<std::mutex> lock(mutex_);
              inputs_.push_back(u);
              return fails_at_ < 0 || static_cast<int>(inputs_.size()) < fails_at_;
            }};
  }
  CommandGate gate() { return {&failsafe_, &limits_, &writers_}; }
  std::vector<int> published() {
    std::lock_guard<std::mutex> lock(mutex_);
    return published_;
  }
  std::vector<Model::Input> inputs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return inputs_;
  }

  config::LoadedScenario scenario_;
  ControlStack stack_;
  SimulatedPlant plant_;
  PlantFailsafe failsafe_;
  ActuatorLimits limits_;
  WriterFilter writers_;
  Topic<dds::ControlCommand> commands_topic_;
  dds::Reader<dds::ControlCommand> commands_ = reader_of(commands_topic_);
  std::mutex mutex_;
  std::vector<int> published_;
  std::vector<Model::Input> inputs_;
  int fails_at_ = -1;  // the step whose integration reports a state no longer finite (1-based), -1 never
};

TEST_F(PlantLoops, LockstepAppliesEachCommandOnceOnItsStep) {
  LockstepLoop loop(steps(), gate(), 3, 5s, 5s, hover());
  const Model::Input u0(14.0, 0.1), u1(15.0, -0.2), u2(16.0, 0.0);
  commands_topic_.deliver(command(0, u0), "governor-w");
  commands_topic_.deliver(command(0, u1), "governor-w");  // a repeat of step 0: dropped
  loop.attach(commands_);
  commands_topic_.deliver(command(1, u1), "governor-w");
  commands_topic_.deliver(command(7, u0), "governor-w");  // not the awaited step: dropped
  loop.on_commands();
  commands_topic_.deliver(command(2, u2), "governor-w");
  loop.on_commands();
  ASSERT_TRUE(loop.run());
  EXPECT_EQ(inputs(), (std::vector<Model::Input>{u0, u1, u2}));
  EXPECT_EQ(published(), (std::vector<int>{1, 2, 3}));  // state 0 was the start's; each step's next state once
  EXPECT_EQ(loop.failsafes(), 0u);
}

TEST_F(PlantLoops, LockstepRefusesAStrangerAndSaturatesACommandOutsideTheLimits) {
  LockstepLoop loop(steps(), gate(), 1, 5s, 5s, hover());
  loop.attach(commands_);
  commands_topic_.deliver(command(0, Model::Input(1e4, 1e4)), "stranger-w");
  loop.on_commands();
  EXPECT_TRUE(inputs().empty()) << "a stranger's command was applied";
  EXPECT_EQ(writers_.refused(), 1u);
  commands_topic_.deliver(command(0, Model::Input(1e4, -50.0)), "governor-w");
  loop.on_commands();
  ASSERT_TRUE(loop.run());
  ASSERT_EQ(inputs().size(), 1u);
  const auto& vehicle = plant_.vehicle();
  EXPECT_EQ(inputs()[0], Model::Input(vehicle.input_upper()(0), vehicle.input_lower()(1)));
  EXPECT_EQ(limits_.outside(), 1u);
}

TEST_F(PlantLoops, LockstepAsksAgainThenFliesTheFailsafeWhenNoCommandComes) {
  // Command 0 comes; then none: state 1 is written again every kAskAgain until the command timeout,
  // and each step from then on flies the failsafe (here the hover where it began).
  LockstepLoop loop(steps(), gate(), 3, 5s, kAskAgain * 2 + 100ms, hover());
  loop.attach(commands_);
  commands_topic_.deliver(command(0, Model::Input(14.0, 0.0)), "governor-w");
  loop.on_commands();
  ASSERT_TRUE(loop.run());
  EXPECT_EQ(loop.failsafes(), 2u);
  ASSERT_EQ(inputs().size(), 3u);
  EXPECT_TRUE(failsafe_.on());
  const auto states = published();
  EXPECT_GE(std::count(states.begin(), states.end(), 1), 3)
      << "state 1 was not written again while its command was awaited";
}

TEST_F(PlantLoops, LockstepEndsInFailureWhenTheStateIsNoLongerFinite) {
  fails_at_ = 2;
  LockstepLoop loop(steps(), gate(), 5, 5s, 5s, hover());
  loop.attach(commands_);
  for (int k = 0; k < 5; ++k) {
    commands_topic_.deliver(command(k, hover()), "governor-w");
    loop.on_commands();
  }
  EXPECT_FALSE(loop.run());
  EXPECT_EQ(inputs().size(), 2u) << "the loop stepped on past a state that is no longer finite";
}

TEST_F(PlantLoops, RealtimeStepsOnTheClockHoldingLateCommandsThenTheFailsafe) {
  // The governor's commands for steps 0 and 1, a stranger's for step 2, then none; 60 steps of 5 ms;
  // a command timeout of 100 ms: the steps right after the last command hold it (late), the later
  // ones fly the failsafe.
  constexpr int kSteps = 60;
  const Model::Input u(14.5, 0.05);
  for (int k = 0; k < 3; ++k) commands_topic_.deliver(command(k, u), k == 2 ? "stranger-w" : "governor-w");
  RealtimeLoop loop(steps(), gate(), commands_, kSteps, 5ms, 5s, 100ms);
  ASSERT_TRUE(loop.run(hover()));
  EXPECT_EQ(inputs().size(), static_cast<std::size_t>(kSteps));
  EXPECT_EQ(published().size(), static_cast<std::size_t>(kSteps + 1));
  EXPECT_EQ(writers_.refused(), 1u);
  EXPECT_EQ(loop.late() + loop.failsafes(), static_cast<std::uint64_t>(kSteps - 2));
  EXPECT_GE(loop.late(), 1u);
  EXPECT_GE(loop.failsafes(), 1u);
  EXPECT_TRUE(failsafe_.on());
  EXPECT_EQ(inputs()[0], u);
  EXPECT_EQ(inputs()[2], u) << "step 2 (a stranger's command) holds the last input";
}

TEST_F(PlantLoops, RealtimeWaitsForTheFirstCommandAskingAgain) {
  // No command 0 at first: state 0 is written again every kAskAgain; the flight starts once it comes.
  RealtimeLoop loop(steps(), gate(), commands_, 2, 5ms, 5s, 1s);
  std::thread governor([this] {
    std::this_thread::sleep_for(kAskAgain * 2 + 100ms);
    commands_topic_.deliver(command(0, hover()), "governor-w");
    commands_topic_.deliver(command(1, hover()), "governor-w");
  });
  const bool finite = loop.run(hover());
  governor.join();
  ASSERT_TRUE(finite);
  const auto states = published();
  EXPECT_GE(std::count(states.begin(), states.end(), 0), 3);
  EXPECT_EQ(loop.failsafes(), 0u);
}

TEST(SimulatedPlant, StepsTheScaledVehicleAndPublishesItsState) {
  const auto scenario =
      config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto");
  SimulatedPlant nominal(scenario, {});
  SimulatedPlant heavy(scenario, {2.0, 0.0, 1});
  ASSERT_TRUE(nominal.step(nominal.hover()));
  ASSERT_TRUE(heavy.step(nominal.hover()));
  EXPECT_LT((nominal.x() - scenario.initial_state).norm(), 1e-9) << "the hover input does not hover";
  EXPECT_LT(heavy.x()(1), scenario.initial_state(1))
      << "a vehicle twice as heavy does not sink under the nominal hover";
  const dds::PlantState m = nominal.state_message("uav0", 1);
  EXPECT_EQ(m.seq, 1);
  EXPECT_DOUBLE_EQ(m.sim_time_s, scenario.governor.sample_time);
  EXPECT_EQ(m.u_applied.size(), static_cast<std::size_t>(Model::kInputs));
}

}  // namespace
}  // namespace fg::services
