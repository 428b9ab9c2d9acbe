// RunAssembler's count of contiguous steps, which `fgctl run` asks after every wake: states that
// come out of order, twice, or with a hole.
#include "services/common/run_assembly.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>

namespace fg::services {
namespace {

record::Sample state_sample(std::int64_t seq) {
  dds::PlantState state;
  state.vehicle_id = "uav0";
  state.seq = seq;
  state.sim_time_s = 0.05 * static_cast<double>(seq);
  return record::make_sample(state, dds::topics::kPlantState, seq, seq, "plant_sim");
}

void add_states(RunAssembler* run, std::initializer_list<std::int64_t> seqs) {
  for (const std::int64_t seq : seqs) run->add(state_sample(seq));
}

TEST(RunAssembler, NoStateMeansNoStep) {
  const RunAssembler run;
  EXPECT_EQ(run.contiguous_steps(), -1);
  EXPECT_EQ(run.last_state(), -1);
}

TEST(RunAssembler, CountsStatesInOrder) {
  RunAssembler run;
  add_states(&run, {0, 1, 2, 3});
  EXPECT_EQ(run.contiguous_steps(), 3);
  EXPECT_EQ(run.last_state(), 3);
}

TEST(RunAssembler, WaitsForTheFirstStateAndClosesAHoleWhenItsStateComes) {
  RunAssembler run;
  add_states(&run, {1, 2});
  EXPECT_EQ(run.contiguous_steps(), -1);
  add_states(&run, {0});
  EXPECT_EQ(run.contiguous_steps(), 2);
  add_states(&run, {4, 5, 6});
  EXPECT_EQ(run.contiguous_steps(), 2);
  EXPECT_EQ(run.last_state(), 6);
  add_states(&run, {3});
  EXPECT_EQ(run.contiguous_steps(), 6);
}

TEST(RunAssembler, AStateWrittenAgainCountsOnce) {
  RunAssembler run;
  add_states(&run, {0, 1, 1, 2, 0});
  EXPECT_EQ(run.contiguous_steps(), 2);
  EXPECT_EQ(run.samples(), 5U);
}

TEST(RunAssembler, OtherTopicsDoNotAdvanceTheSteps) {
  RunAssembler run;
  dds::ControlCommand command;
  command.vehicle_id = "uav0";
  command.seq = 0;
  run.add(record::make_sample(command, dds::topics::kControlCommand, 0, 0, "governor"));
  EXPECT_EQ(run.contiguous_steps(), -1);
  EXPECT_TRUE(run.has_command(0));
}

}  // namespace
}  // namespace fg::services
