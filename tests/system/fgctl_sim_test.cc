// End-to-end: the real fgctl binary on the shipped scenarios; reads back its run outputs.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using fg::testing::ProcessResult;
using fg::testing::read_file;
using fg::testing::read_summary;

fg::testing::ProcessResult run(const std::string& args) { return fg::testing::run_fgctl(FG_FGCTL, args); }

std::string out_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("fgctl_sim_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

std::string scenario(const std::string& name) {
  return std::string(FG_SOURCE_DIR) + "/deploy/scenarios/" + name + ".textproto";
}

// The analytic r* of the last target of Fig. 3: on the bisector through [1, 1], at clearance δ_o
// from the obstacle of radius 0.5 centred there.
const double kReach = (0.5 + 0.375 + 0.07) / std::sqrt(2.0);
const double kRStarY = 1.0 - kReach, kRStarZ = 1.0 + kReach;

void expect_safe_and_complete(const fg::record::RunSummary& s, bool every_target_reached) {
  EXPECT_EQ(s.safety().violations(), 0);
  EXPECT_GT(s.safety().samples_checked(), 20 * (s.steps() - 1));  // finely sampled: every substep
  EXPECT_GE(s.safety().min_clearance_m(), 0.0);
  EXPECT_LE(s.safety().max_abs_ydot(), 3.0);
  EXPECT_GE(s.safety().t_min(), 0.0);
  EXPECT_LE(s.safety().t_max(), 40.0);
  EXPECT_GE(s.safety().tau_min(), -5.0);
  EXPECT_LE(s.safety().tau_max(), 5.0);
  ASSERT_EQ(s.targets_size(), 4);
  const auto& last = s.targets(3);
  EXPECT_FALSE(last.admissible());
  EXPECT_NEAR(last.r_star(0), kRStarY, 1e-6);
  EXPECT_NEAR(last.r_star(1), kRStarZ, 1e-6);
  if (!every_target_reached) return;
  for (int i = 0; i < 4; ++i) {
    const auto& t = s.targets(i);
    EXPECT_TRUE(t.reached_at_s().has_number_value()) << "target " << i << " never reached";
    EXPECT_LE(t.final_error_m(), 0.05) << "target " << i;
  }
}

TEST(FgctlSim, ErgPscFliesFig3LongSafelyToEveryTargetAndToRStar) {
  const std::string dir = out_dir("long");
  const ProcessResult r =
      run("sim --quiet --controller erg-psc --scenario " + scenario("paper_fig3_long") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_summary(dir);
  EXPECT_EQ(s.controller(), "erg-psc");
  EXPECT_EQ(s.mode(), "in-process");
  EXPECT_TRUE(s.vendor().has_null_value());
  EXPECT_EQ(s.world().obstacles_size(), 15);
  expect_safe_and_complete(s, true);
  EXPECT_GT(s.timing_ms().governor().p50(), 0.0);
  EXPECT_GT(s.cost().j_cum_cl(), 0.0);
  // trajectory.csv: the contract's header, one row per control step.
  std::ifstream csv(dir + "/trajectory.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("k,t,y,z,phi,ydot,zdot,phidot,T,tau,v_y,v_z,r_y,r_z,source", 0), 0u) << header;
  long rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, s.steps());
  std::filesystem::remove_all(dir);
}

TEST(FgctlSim, ErgPscFliesFig3Safely) {
  const std::string dir = out_dir("fig3");
  const ProcessResult r =
      run("sim --quiet --controller erg-psc --scenario " + scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_safe_and_complete(read_summary(dir), false);
  std::filesystem::remove_all(dir);
}

// Algorithm 1 on Fig. 3, for every horizon of Table I: safe, every admissible target reached within
// the Fig. 3 schedule, and r* for the last.
class FgNmpcHorizon : public ::testing::TestWithParam<int> {};

TEST_P(FgNmpcHorizon, FliesFig3SafelyToEveryTargetAndToRStar) {
  const int horizon = GetParam();
  const std::string dir = out_dir("fg" + std::to_string(horizon));
  const ProcessResult r = run("sim --quiet --controller fg-nmpc --horizon " + std::to_string(horizon) + " --scenario " +
                              scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_summary(dir);
  EXPECT_EQ(s.controller(), "fg-nmpc");
  EXPECT_EQ(s.horizon(), horizon);
  expect_safe_and_complete(s, true);
  EXPECT_GT(s.decisions().at("applied"), s.steps() / 2);  // the NMPC flies, the fallback only helps
  std::filesystem::remove_all(dir);
}
INSTANTIATE_TEST_SUITE_P(TableOne, FgNmpcHorizon, ::testing::Values(5, 10, 15, 40, 60));

// The NMPC alone (v = r) is run and reported as it is; here only that it runs to the end and says
// what happened (the paper: it fails on the far targets).
TEST(FgctlSim, UngovernedNmpcRunsAndReportsItsOutcome) {
  const std::string dir = out_dir("nmpc");
  const ProcessResult r =
      run("sim --quiet --controller nmpc --horizon 5 --scenario " + scenario("paper_fig3") + " --out " + dir);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 4) << r.output;
  const auto s = read_summary(dir);
  EXPECT_EQ(s.controller(), "nmpc");
  EXPECT_EQ(s.decisions().at("ungoverned"), s.steps());
  EXPECT_EQ(r.exit_code == 4, s.safety().violations() > 0);
  std::filesystem::remove_all(dir);
}

TEST(FgctlSim, BadInputGetsAClearErrorAndMeaningfulExitCode) {
  const std::string bad = out_dir("bad") + ".textproto";
  std::ofstream(bad) << "world { obstacles { circle { center: [3, 0] radius: 0 } } }\nmission { targets { time: 0 r: "
                        "[1, 0] } duration: 1 }\n";
  ProcessResult r = run("sim --scenario " + bad);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(bad + ":1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("radius: must be > 0"), std::string::npos) << r.output;
  std::filesystem::remove(bad);
  r = run("sim --scenario " + scenario("paper_fig3") + " --controller warp-drive");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown controller 'warp-drive'"), std::string::npos) << r.output;
  r = run("sim --scenario");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run("sim --bogus 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run("sim --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("--scenario FILE"), std::string::npos) << r.output;
  r = run("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
