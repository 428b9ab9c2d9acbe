// The mission as fg/mission/target samples: one per target of the scenario, in order, each written
// once when its time comes.
#include "services/common/mission.h"

#include "tests/support/in_memory_topics.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace fg::services {
namespace {

TEST(Mission, TargetsAreTheScenariosInOrderWrittenOnceWhenTheirTimeComes) {
  const auto scenario =
      config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto");
  ASSERT_GE(scenario.targets.size(), 3u);
  const auto targets = mission_targets(scenario, "uav7");
  ASSERT_EQ(targets.size(), scenario.targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(targets[i].vehicle_id, "uav7");
    EXPECT_EQ(targets[i].seq, static_cast<std::int64_t>(i));
    EXPECT_EQ(targets[i].r[0], scenario.targets[i].r(0));
    EXPECT_EQ(targets[i].r[1], scenario.targets[i].r(1));
    EXPECT_EQ(targets[i].r[2], 0.0);
    EXPECT_EQ(targets[i].requested_at_s, scenario.targets[i].time);
  }
  test_support::Topic<dds::TargetReference> topic;
  auto writer = test_support::writer_of(topic);
  MissionPublisher mission(targets, writer);
  mission.publish_until(scenario.targets[1].time - 0.01);
  EXPECT_EQ(topic.written_so_far().size(), 1u);
  mission.publish_until(scenario.targets[1].time);
  mission.publish_until(scenario.targets[1].time);  // again: nothing new
  EXPECT_EQ(topic.written_so_far().size(), 2u);
  mission.publish_until(std::numeric_limits<double>::infinity());
  const auto written = topic.written_so_far();
  ASSERT_EQ(written.size(), targets.size());
  EXPECT_EQ(mission.published(), targets.size());
  for (std::size_t i = 0; i < written.size(); ++i) EXPECT_EQ(written[i].seq, static_cast<std::int64_t>(i));
}

}  // namespace
}  // namespace fg::services
