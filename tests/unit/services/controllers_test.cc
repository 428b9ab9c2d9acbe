// The controllers named once: each name round-trips through its kind, any other is refused with
// the known ones listed, and the factory builds each kind.
#include "services/common/controllers.h"

#include "common/cli/args.h"
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "common/control/nmpc/nmpc_client.h"

#include <gtest/gtest.h>

#include <string>

namespace fg::services {
namespace {

TEST(Controllers, EachNameRoundTripsAndAnyOtherIsRefused) {
  for (const ControllerKind kind : {ControllerKind::kFgNmpc, ControllerKind::kNmpc, ControllerKind::kErgPsc}) {
    const std::string name = controller_name(kind);
    EXPECT_EQ(controller_kind(name), kind) << name;
    EXPECT_NE(std::string(known_controllers()).find(name), std::string::npos) << name;
  }
  EXPECT_TRUE(uses_nmpc(ControllerKind::kFgNmpc));
  EXPECT_TRUE(uses_nmpc(ControllerKind::kNmpc));
  EXPECT_FALSE(uses_nmpc(ControllerKind::kErgPsc));
  EXPECT_FALSE(controller_kind("FG-NMPC"));
  try {
    controller_option("warp-drive", "fgctl sim");
    FAIL() << "an unknown controller was taken";
  } catch (const cli::UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "fgctl sim: unknown controller 'warp-drive' (known: fg-nmpc, nmpc, erg-psc)");
  }
}

TEST(Controllers, TheFactoryBuildsEachKind) {
  const auto scenario =
      config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto");
  const ControlStack stack(scenario, 5);
  const geometry::ObstacleMap map = scenario.make_map();
  control::nmpc::InProcessNmpcClient<Model> client(stack.ocp, stack.sqp, map);
  const auto fg_nmpc = make_controller(ControllerKind::kFgNmpc, stack, map, scenario.governor, client, 5);
  const auto nmpc = make_controller(ControllerKind::kNmpc, stack, map, scenario.governor, client, 5);
  const auto erg_psc = make_controller(ControllerKind::kErgPsc, stack, map, scenario.governor, client, 0);
  EXPECT_NE(dynamic_cast<control::FgNmpc<Model>*>(fg_nmpc.get()), nullptr);
  EXPECT_NE(dynamic_cast<control::UngovernedNmpc<Model>*>(nmpc.get()), nullptr);
  EXPECT_NE(dynamic_cast<control::ErgPsc<Model>*>(erg_psc.get()), nullptr);
}

}  // namespace
}  // namespace fg::services
