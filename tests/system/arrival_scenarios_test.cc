// Arrival on the shipped arrival scenarios (worlds of `fgctl bench arrival`, and a tight corner):
// `fgctl sim` with FG-NMPC (N = 5) and ERG+PSC reaches every target with no violation.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <ostream>
#include <string>

namespace {

struct Case {
  std::string scenario, controller;
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.scenario << ", " << c.controller; }

class ArrivalScenario : public ::testing::TestWithParam<Case> {};

TEST_P(ArrivalScenario, SimReachesEveryTargetSafely) {
  const Case& c = GetParam();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("arrival_scenarios_test_" + c.scenario + "_" + c.controller + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto r = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --controller " + c.controller +
                                                      " --horizon 5 --scenario " + FG_SOURCE_DIR "/deploy/scenarios/" +
                                                      c.scenario + ".textproto --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fg::record::RunSummary s = fg::testing::read_summary(dir.string());
  EXPECT_EQ(s.safety().violations(), 0);
  EXPECT_GE(s.safety().min_clearance_m(), 0.0);
  ASSERT_GE(s.targets_size(), 4);
  for (const auto& t : s.targets())
    EXPECT_TRUE(t.reached_at_s().has_number_value())
        << c.scenario << ", " << c.controller << ": target [" << t.r(0) << ", " << t.r(1) << "] never reached";
  std::filesystem::remove_all(dir);
}

std::string name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.scenario + "_" + info.param.controller;
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Shipped, ArrivalScenario,
                         ::testing::Values(Case{"arrival_box_field", "fg-nmpc"}, Case{"arrival_box_field", "erg-psc"},
                                           Case{"arrival_polygons", "fg-nmpc"}, Case{"arrival_polygons", "erg-psc"},
                                           Case{"arrival_walls", "fg-nmpc"}, Case{"arrival_walls", "erg-psc"},
                                           Case{"arrival_tight_corner", "fg-nmpc"},
                                           Case{"arrival_tight_corner", "erg-psc"}),
                         name);

}  // namespace
