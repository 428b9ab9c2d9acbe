// A stranger on the domain forges fg/plant/state for the flying vehicle (seq 2^40, seq 10^6, a sim
// time that is not seq × Ts) while a lockstep `fgctl run` flies Fig. 3: the governor refuses them,
// counts and logs them, and the flight is the one it would have been without them (the in-process
// trajectory, to 1e-9). The stranger copies the run's id off the wire, so that its states pass the
// run filter and meet the governor's own checks. Runs inside this test's private network namespace;
// domain 171, joined (the stranger is on it first). Also forged commands: saturated by the plant
// and failing the run without DDS Security; with it (fgctl run --keystore), changing nothing.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

// The stranger: dds_probe ARGS (it stops by itself after 60 s), stopped when it goes out of scope.
class Stranger {
 public:
  explicit Stranger(const std::string& args) {
    const std::string command = std::string("exec ") + FG_DDS_PROBE + " --domain 171 --seconds 60 " + args;
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Stranger() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  Stranger(const Stranger&) = delete;
  Stranger& operator=(const Stranger&) = delete;

 private:
  pid_t pid_ = -1;
};

TEST(ForgedStates, AreRefusedCountedAndChangeNothing) {
  const auto base = std::filesystem::temp_directory_path() / ("forged_states_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;

  std::optional<Stranger> stranger(std::in_place, "--topics forged-states --period-ms 5");
  const auto r = fg::testing::run_fgctl(FG_FGCTL, "run --quiet --no-figures --mode lockstep --horizon 5 --domain 171 --join --scenario " +
                                                      scenario + " --out " + run);
  stranger.reset();
  ASSERT_EQ(r.exit_code, 0) << r.output << fg::testing::read_file(run + "/logs/governor.log");

  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_EQ(summary.safety().violations(), 0);
  for (const auto& t : summary.targets()) EXPECT_TRUE(t.reached_at_s().has_number_value());
  const std::string log = fg::testing::read_file(run + "/logs/governor.log");
  EXPECT_NE(log.find("outside 0..2^31-1"), std::string::npos) << log;
  // seq 10^6 is refused as a jump ahead of the last step, or, where it came before the first step and
  // became it, the plant's own states resume the sequence behind it.
  EXPECT_TRUE(log.find("jumps") != std::string::npos || log.find("Algorithm 1 starts again") != std::string::npos) << log;
  EXPECT_NE(log.find("is not seq x Ts"), std::string::npos) << log;
  const auto counted = log.find(" refused out of sequence");
  ASSERT_NE(counted, std::string::npos) << log;
  EXPECT_NE(log.substr(log.rfind(", ", counted) + 2, counted - log.rfind(", ", counted) - 2), "0") << log;

  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << "largest difference at step " << d.at_step;
  std::filesystem::remove_all(base);
}

// Without DDS Security a stranger's commands reach the plant: it answers every state with thrust and
// torque far outside the actuator limits, for 4 s of real time (the stranger needs a moment to find
// the run; a lockstep flight can be over by then). The plant saturates each one it takes and says so, the
// summary counts the recorded commands outside the limits, and fgctl run exits 4.
TEST(ForgedCommands, AreSaturatedByThePlantCountedAndFailTheRun) {
  const auto run = std::filesystem::temp_directory_path() / ("forged_commands_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(run);
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  std::optional<Stranger> stranger(std::in_place, "--topics forged-commands");
  const auto r = fg::testing::run_fgctl(FG_FGCTL, "run --quiet --no-figures --mode realtime --horizon 5 --domain 171 --join "
                                                  "--duration 4 --scenario " + scenario + " --out " + run.string());
  stranger.reset();
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("outside the actuator limits"), std::string::npos) << r.output;
  const fg::record::RunSummary summary = fg::testing::read_summary(run.string());
  EXPECT_GT(summary.safety().commands_outside_limits(), 0);
  EXPECT_LE(summary.safety().t_max(), 40.0 + 1e-9) << "the plant applied an input beyond its limits";
  EXPECT_EQ(summary.safety().input_violations(), 0);
  const std::string plant_log = fg::testing::read_file(run.string() + "/logs/plant_sim.log");
  EXPECT_NE(plant_log.find("outside the actuator limits: [10000, 50] saturated to"), std::string::npos) << plant_log;
  std::filesystem::remove_all(run);
}

// With DDS Security (fgctl run --keystore), the same stranger, without credentials, sees nothing
// and forges commands blind: none reaches the plant, and the flight is the in-process one to 1e-9.
// Per vendor (secure interop across vendors is not claimed: docs/SECURITY.md).
class SecureRun : public ::testing::TestWithParam<std::string> {};

TEST_P(SecureRun, AStrangerWithoutCredentialsChangesNothing) {
  const std::string vendor = GetParam();
  const auto base = std::filesystem::temp_directory_path() / ("secure_run_test_" + vendor + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string(), keys = (base / "keys").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  std::optional<Stranger> stranger(std::in_place, "--vendor " + vendor + " --topics forged-commands");
  const auto r = fg::testing::run_fgctl(FG_FGCTL, "run --quiet --no-figures --mode lockstep --horizon 5 --domain 171 --join "
                                                  "--dds-vendor " + vendor + " --keystore " + keys +
                                                  " --scenario " + scenario + " --out " + run);
  stranger.reset();
  ASSERT_EQ(r.exit_code, 0) << r.output << fg::testing::read_file(run + "/logs/plant_sim.log");
  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_EQ(summary.safety().commands_outside_limits(), 0);
  EXPECT_EQ(summary.safety().violations(), 0);
  EXPECT_NE(fg::testing::read_file(run + "/logs/governor.log").find("DDS Security as " + keys), std::string::npos);
  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << "largest difference at step " << d.at_step;
  std::filesystem::remove_all(base);
}

INSTANTIATE_TEST_SUITE_P(BothVendors, SecureRun, ::testing::Values("cyclonedds", "fastdds"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
