// Arrival over DDS: lockstep `fgctl run` (four service processes, inside this test's private network
// namespace) on the shipped arrival scenarios, FG-NMPC (N = 5) and ERG+PSC: every target reached, no
// violation, and the trajectory equal to `fgctl sim`'s. Domains 162..169 are this file's.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace {

struct Case {
  std::string scenario, controller;
  int domain;
};

std::string temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("arrival_run_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

void PrintTo(const Case& c, std::ostream* out) { *out << c.scenario << ", " << c.controller; }

class ArrivalRun : public ::testing::TestWithParam<Case> {};

TEST_P(ArrivalRun, LockstepReachesEveryTargetSafelyAsTheSimDoes) {
  const Case& c = GetParam();
  const std::string name = c.scenario + "_" + c.controller;
  const std::string file = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/" + c.scenario + ".textproto";
  const std::string sim = temp_dir(name + "_sim"), run = temp_dir(name + "_run");
  const std::string common = " --quiet --controller " + c.controller + " --horizon 5 --scenario " + file;
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim" + common + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto r = fg::testing::run_fgctl(
      FG_FGCTL, "run --no-figures --mode lockstep --domain " + std::to_string(c.domain) + common + " --out " + run);
  ASSERT_EQ(r.exit_code, 0) << r.output << fg::testing::read_file(run + "/logs/governor.log");
  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_EQ(summary.safety().violations(), 0);
  for (const auto& t : summary.targets())
    EXPECT_TRUE(t.reached_at_s().has_number_value())
        << name << ": target [" << t.r(0) << ", " << t.r(1) << "] never reached";
  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << name << ": the lockstep run left the in-process trajectory at step " << d.at_step;
  std::filesystem::remove_all(sim);
  std::filesystem::remove_all(run);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.scenario + "_" + info.param.controller;
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, ArrivalRun,
    ::testing::Values(Case{"arrival_box_field", "fg-nmpc", 162}, Case{"arrival_box_field", "erg-psc", 163},
                      Case{"arrival_polygons", "fg-nmpc", 164}, Case{"arrival_polygons", "erg-psc", 165},
                      Case{"arrival_walls", "fg-nmpc", 166}, Case{"arrival_walls", "erg-psc", 167},
                      Case{"arrival_tight_corner", "fg-nmpc", 168}, Case{"arrival_tight_corner", "erg-psc", 169}),
    case_name);

}  // namespace
