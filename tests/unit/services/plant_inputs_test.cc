// The plant's inputs: commands saturated and counted; at steps without a command, the governor's last
// backup (lines 31-34 with v held), then the PSC (29) toward its v. Checked against FgNmpc itself:
// a plant flying the backup after the governor stops applies exactly what the governor's own
// fallback would have, and stays clear of every obstacle.
#include "services/common/plant_inputs.h"
#include "common/control/fg_nmpc.h"
#include "tests/unit/control/fig3_world.h"

#include <gtest/gtest.h>

namespace fg::services {
namespace {

class PlantInputs : public ::testing::Test, protected control::testing::Fig3World {
 protected:
  dds::ControlCommand command_of(std::int64_t seq, const Model::Input& u, const control::StepRecord& record,
                                 const control::Controller<Model>& controller) const {
    dds::ControlCommand c;
    c.seq = seq;
    c.u = to_vector(u);
    c.v = {record.v(0), record.v(1), record.v(2)};
    if (const Trajectory* backup = controller.backup()) flatten(*backup, &c.backup_states, &c.backup_inputs);
    return c;
  }
};

TEST_F(PlantInputs, ACommandOutsideTheActuatorLimitsIsSaturatedAndCounted) {
  ActuatorLimits limits(plant_);
  const Model::Input inside(15.0, 0.5);
  EXPECT_EQ(limits.apply(1, inside), inside);
  EXPECT_EQ(limits.outside(), 0u);
  const Model::Input forged(1e4, -50.0);
  const Model::Input applied = limits.apply(2, forged);
  EXPECT_EQ(applied, Model::Input(plant_.input_upper()(0), plant_.input_lower()(1)));
  EXPECT_EQ(limits.outside(), 1u);
}

// The governor (FG-NMPC, N = 5) flies Fig. 3 and stops answering at step kLost, in flight. The plant's
// failsafe then gives, step for step, the input the governor's own fallback would (lines 31-34 with
// the NMPC never answering and v held), and flies on clear of every obstacle.
TEST_F(PlantInputs, TheBackupIsWhatTheGovernorsOwnFallbackWouldApply) {
  control::nmpc::InProcessNmpcClient<Model> nmpc(ocp_, sqp_, map_);
  control::FgNmpc<Model> governor(law_, map_, scenario_.governor, nmpc, 5);
  Model::State x = scenario_.initial_state;
  governor.reset(x);
  constexpr int kLost = 90, kAfter = 100;
  dds::ControlCommand last;
  for (int k = 0; k < kLost; ++k) {
    control::StepRecord record;
    const Model::Input u = governor.step(k, x, target(k), record);
    last = command_of(k, u, record, governor);
    x = model_.step(x, u);
  }
  ASSERT_GT(x.segment<2>(model::PlanarQuadrotor::kYDot).norm(), 0.3) << "meant to be lost in flight";
  ASSERT_FALSE(last.backup_inputs.empty());

  Model::State x_plant = x;
  PlantFailsafe failsafe(Failsafe::kBackup, plant_, law_, x_plant);
  failsafe.commanded(last);
  // The governor's fallback with no NMPC answer from kLost on (lines 31-34, v held): its input from
  // the backup, which it then shifts by POSS (16)-(17).
  Trajectory backup =
      unflatten(last.backup_states, last.backup_inputs, static_cast<int>(last.backup_inputs.size() / 2));
  const Model::Reference v = plant_.reference_from_position(Eigen::Vector3d(last.v[0], last.v[1], last.v[2]));
  double min_clearance = 1e9;
  for (int k = kLost; k < kLost + kAfter; ++k) {
    const Model::Input fallback = (backup.inputs.front() + law_.gain() * (backup.states.front() - x_plant))
                                      .cwiseMax(plant_.input_lower())
                                      .cwiseMin(plant_.input_upper());
    const Model::Input u =
        k == kLost ? failsafe.late(k, Model::Input::Zero()) : failsafe.input(k, Model::Input::Zero());
    ASSERT_LT((u - fallback).norm(), 1e-9) << "step " << k;
    backup = control::poss(backup, law_, v);
    x_plant = model_.step(x_plant, u);
    min_clearance = std::min(min_clearance, map_.min_distance(plant_.position(x_plant)));
  }
  EXPECT_TRUE(failsafe.on());
  EXPECT_GE(min_clearance, 0.0);
  EXPECT_LT(x_plant.segment<2>(model::PlanarQuadrotor::kYDot).norm(), 0.2) << "the PSC brings it to rest at v";
}

TEST_F(PlantInputs, WithoutABackupThePscTowardTheLastVFlies) {
  Model::State x = scenario_.initial_state;
  x(model::PlanarQuadrotor::kY) = 1.0;
  PlantFailsafe failsafe(Failsafe::kBackup, plant_, law_, x);
  dds::ControlCommand c;
  c.seq = 7;
  c.u = {19.62, 0.0};
  c.v = {2.0, 0.5, 0.0};
  failsafe.commanded(c);  // ERG+PSC: no backup
  EXPECT_EQ(failsafe.input(8, Model::Input::Zero()), law_(x, Model::Reference(2.0, 0.5)));
  // A backup whose sizes do not fit the model is dropped and counted; the PSC flies.
  c.backup_inputs = {1.0, 2.0, 3.0, 4.0};
  c.backup_states = {1.0, 2.0, 3.0};
  failsafe.commanded(c);
  EXPECT_EQ(failsafe.unusable_backups(), 1u);
  EXPECT_EQ(failsafe.input(8, Model::Input::Zero()), law_(x, Model::Reference(2.0, 0.5)));
  // Before any command: the hover where the failsafe began.
  PlantFailsafe fresh(Failsafe::kBackup, plant_, law_, x);
  EXPECT_EQ(fresh.input(0, Model::Input::Zero()), law_(x, plant_.reference_of_state(x)));
  // hold: the last command.
  PlantFailsafe hold(Failsafe::kHold, plant_, law_, x);
  hold.commanded(c);
  EXPECT_EQ(hold.late(8, Model::Input(3.0, 4.0)), Model::Input(3.0, 4.0));
  EXPECT_EQ(hold.input(9, Model::Input(3.0, 4.0)), Model::Input(3.0, 4.0));
}

}  // namespace
}  // namespace fg::services
