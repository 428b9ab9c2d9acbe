// A stranger on the domain forges fg/plant/state for the flying vehicle (seq 2^40, seq 10^6, a sim
// time that is not seq × Ts) while a lockstep `fgctl run` flies Fig. 3: the governor refuses them,
// counts and logs them, and the flight is the one it would have been without them (the in-process
// trajectory, to 1e-9). The stranger copies the run's id off the wire, so that its states pass the
// run filter and meet the governor's own checks. Runs inside this test's private network namespace;
// domain 171, joined (the stranger is on it first). Also forged commands: saturated by the plant
// and failing the run without DDS Security (--insecure); with it, commands, maps and targets forged
// change nothing.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <string>

namespace {

// The stranger: dds_probe ARGS (it stops by itself after 60 s), stopped when it goes out of scope;
// its output goes to `output` when given.
class Stranger {
 public:
  explicit Stranger(const std::string& args, const std::string& output = "") {
    const std::string command = std::string("exec ") + FG_DDS_PROBE + " --domain 171 --seconds 60 " + args +
                                (output.empty() ? "" : " > " + output + " 2>&1");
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

// Whether summary.foreign_writers names `topic` written by a participant described with `who`.
bool wrote(const fg::record::RunSummary& summary, const std::string& topic, const std::string& who) {
  return std::any_of(summary.foreign_writers().begin(), summary.foreign_writers().end(), [&](const auto& f) {
    return f.topic() == topic && f.writer().find(who) != std::string::npos && f.samples() > 0;
  });
}

TEST(ForgedStates, AreRefusedCountedAndChangeNothing) {
  const auto base = std::filesystem::temp_directory_path() / ("forged_states_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;

  std::optional<Stranger> stranger(std::in_place, "--topics forged-states --period-ms 5");
  const auto r = fg::testing::run_fgctl(
      FG_FGCTL, "run --quiet --no-figures --insecure --mode lockstep --horizon 5 --domain 171 --join --scenario " +
                    scenario + " --out " + run);
  stranger.reset();
  // The flight is safe and the same; the forged states were recorded, so a foreign writer reached
  // the loop's readers: the run says who, and fails (exit 6).
  ASSERT_EQ(r.exit_code, 6) << r.output << fg::testing::read_file(run + "/logs/governor.log");

  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_TRUE(wrote(summary, "fg/plant/state", "'dds-probe'")) << r.output;
  EXPECT_FALSE(wrote(summary, "fg/control/command", "")) << "only the stranger's writers are foreign";
  EXPECT_EQ(summary.safety().violations(), 0);
  for (const auto& t : summary.targets()) EXPECT_TRUE(t.reached_at_s().has_number_value());
  const std::string log = fg::testing::read_file(run + "/logs/governor.log");
  EXPECT_NE(log.find("outside 0..2^31-1"), std::string::npos) << log;
  // seq 10^6 is refused as a jump ahead of the last step, or, where it came before the first step and
  // became it, the plant's own states resume the sequence behind it.
  EXPECT_TRUE(log.find("jumps") != std::string::npos || log.find("Algorithm 1 starts again") != std::string::npos)
      << log;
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
// the run; a lockstep flight can be over by then). The plant refuses those of a writer its discovery
// names and not the governor, and saturates any it takes (before its discovery has named the
// stranger), saying so; no input beyond the limits is applied, the summary counts the recorded
// commands outside the limits and names the foreign writer, and fgctl run exits 4.
TEST(ForgedCommands, AreRefusedOrSaturatedByThePlantCountedAndFailTheRun) {
  const auto run = std::filesystem::temp_directory_path() / ("forged_commands_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(run);
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  std::optional<Stranger> stranger(std::in_place, "--topics forged-commands");
  const auto r =
      fg::testing::run_fgctl(FG_FGCTL,
                             "run --quiet --no-figures --insecure --mode realtime --horizon 5 --domain 171 --join "
                             "--duration 4 --scenario " +
                                 scenario + " --out " + run.string());
  stranger.reset();
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("outside the actuator limits"), std::string::npos) << r.output;
  const fg::record::RunSummary summary = fg::testing::read_summary(run.string());
  EXPECT_GT(summary.safety().commands_outside_limits(), 0);
  EXPECT_TRUE(wrote(summary, "fg/control/command", "'dds-probe'")) << r.output;
  EXPECT_LE(summary.safety().t_max(), 40.0 + 1e-9) << "the plant applied an input beyond its limits";
  EXPECT_EQ(summary.safety().input_violations(), 0);
  const std::string plant_log = fg::testing::read_file(run.string() + "/logs/plant_sim.log");
  EXPECT_TRUE(plant_log.find("refused: command") != std::string::npos ||
              plant_log.find("outside the actuator limits: [10000, 50] saturated to") != std::string::npos)
      << plant_log;
  const auto counted = plant_log.find(" refused (not the governor's)");
  ASSERT_NE(counted, std::string::npos) << plant_log;
  EXPECT_NE(plant_log.substr(plant_log.rfind(", ", counted) + 2, counted - plant_log.rfind(", ", counted) - 2), "0")
      << plant_log;
  std::filesystem::remove_all(run);
}

// Without DDS Security a stranger forges perception's map: for each real map it reads, an empty one
// of the next version and one of version 2^64-1, carrying the run's id. The governor and the nmpc
// take maps only from the run's perception with versions that go forward (MapOwner): the forged
// ones are refused and counted, and the flight is the in-process one to 1e-9 (an empty map taken
// would change it at once). The run names the foreign writer and fails (exit 6).
TEST(ForgedMaps, AreRefusedCountedAndChangeNothing) {
  const auto base = std::filesystem::temp_directory_path() / ("forged_maps_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string(),
                    said = (base / "stranger.out").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  std::optional<Stranger> stranger(std::in_place, "--topics forged-maps --period-ms 5", said);
  const auto r =
      fg::testing::run_fgctl(FG_FGCTL,
                             "run --quiet --no-figures --insecure --mode lockstep --horizon 5 --domain 171 --join "
                             "--scenario " +
                                 scenario + " --out " + run);
  stranger.reset();
  const std::string governor_log = fg::testing::read_file(run + "/logs/governor.log");
  ASSERT_EQ(r.exit_code, 6) << r.output << governor_log;
  EXPECT_NE(fg::testing::read_file(said).find("forging over v"), std::string::npos) << fg::testing::read_file(said);
  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_TRUE(wrote(summary, "fg/perception/obstacles", "'dds-probe'")) << r.output;
  EXPECT_EQ(summary.safety().violations(), 0);
  EXPECT_NE(governor_log.find("obstacle map refused (not perception's"), std::string::npos) << governor_log;
  EXPECT_NE(governor_log.find("absurd version"), std::string::npos) << governor_log;
  const std::string nmpc_log = fg::testing::read_file(run + "/logs/nmpc.log");
  EXPECT_NE(nmpc_log.find("obstacle map refused"), std::string::npos) << nmpc_log;
  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << "largest difference at step " << d.at_step;
  std::filesystem::remove_all(base);
}

// Without DDS Security a stranger forges all three inputs of the loop with the run's id: commands
// outside the limits answering each state, empty maps of version 2^64-1 and targets 100 m away. Each
// service takes its input from the topic's writer only (the plant: the governor; the governor:
// fgctl's mission; maps: MapOwner), so the flight is the in-process one to 1e-9; the recorded
// forged commands are outside the limits (exit 4) and the run names the writer on all three topics.
TEST(ForgedInputs, EachServiceTakesItsInputFromTheTopicsWriterOnly) {
  const auto base = std::filesystem::temp_directory_path() / ("forged_inputs_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  std::optional<Stranger> stranger(std::in_place, "--topics forged-all", (base / "stranger.out").string());
  const auto r =
      fg::testing::run_fgctl(FG_FGCTL,
                             "run --quiet --no-figures --insecure --mode lockstep --horizon 5 --domain 171 --join "
                             "--scenario " +
                                 scenario + " --out " + run);
  stranger.reset();
  ASSERT_EQ(r.exit_code, 4) << r.output;
  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  for (const char* topic : {"fg/control/command", "fg/perception/obstacles", "fg/mission/target"})
    EXPECT_TRUE(wrote(summary, topic, "'dds-probe'")) << topic << ": " << r.output;
  EXPECT_EQ(summary.safety().violations(), 0);
  EXPECT_EQ(summary.targets_size(), 4) << "the summary lists the scenario's targets";
  const std::string governor_log = fg::testing::read_file(run + "/logs/governor.log");
  EXPECT_NE(governor_log.find("fg/mission/target refused"), std::string::npos) << governor_log;
  EXPECT_NE(governor_log.find("obstacle map refused (absurd version"), std::string::npos) << governor_log;
  const std::string plant_log = fg::testing::read_file(run + "/logs/plant_sim.log");
  EXPECT_NE(plant_log.find("fg/control/command refused"), std::string::npos) << plant_log;
  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << "largest difference at step " << d.at_step;
  std::filesystem::remove_all(base);
}

// With DDS Security (fgctl run's default), two strangers forge commands, maps (empty, version
// 2^64-1) and targets: one without credentials, blind (it can read nothing, not even the run's id),
// and one with the inspector's identity, which reads everything and may write nothing. None of
// their writers ever matches a reader of the system, and the flight is the in-process one to 1e-9.
// Per vendor (secure interop across vendors is not claimed: docs/SECURITY.md).
class SecureRun : public ::testing::TestWithParam<std::string> {};

TEST_P(SecureRun, StrangersWithoutTheSystemsCredentialsChangeNothing) {
  const std::string vendor = GetParam();
  const auto base =
      std::filesystem::temp_directory_path() / ("secure_run_test_" + vendor + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const std::string sim = (base / "sim").string(), run = (base / "run").string(), keys = (base / "keys").string();
  const std::string blind_out = (base / "blind.out").string(), inspector_out = (base / "inspector.out").string();
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto";
  const auto s = fg::testing::run_fgctl(FG_FGCTL, "sim --quiet --horizon 5 --scenario " + scenario + " --out " + sim);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto k = fg::testing::run_fgctl(FG_FGCTL, "security create-keystore " + keys);
  ASSERT_EQ(k.exit_code, 0) << k.output;
  std::optional<Stranger> blind(std::in_place, "--vendor " + vendor + " --topics forged-all", blind_out);
  std::optional<Stranger> inspector(
      std::in_place, "--vendor " + vendor + " --topics forged-all --keystore " + keys + " --identity inspector",
      inspector_out);
  const auto r =
      fg::testing::run_fgctl(FG_FGCTL,
                             "run --quiet --no-figures --mode lockstep --horizon 5 --domain 171 --join "
                             "--dds-vendor " +
                                 vendor + " --keystore " + keys + " --scenario " + scenario + " --out " + run);
  blind.reset();
  inspector.reset();
  ASSERT_EQ(r.exit_code, 0) << r.output << fg::testing::read_file(run + "/logs/plant_sim.log");
  const fg::record::RunSummary summary = fg::testing::read_summary(run);
  EXPECT_EQ(summary.dds_security(), "on");
  EXPECT_EQ(summary.safety().commands_outside_limits(), 0);
  EXPECT_EQ(summary.safety().violations(), 0);
  EXPECT_EQ(summary.other_run_samples(), 0);
  EXPECT_NE(fg::testing::read_file(run + "/logs/governor.log").find("DDS Security as " + keys), std::string::npos);
  const auto d = fg::testing::trajectory_difference(run + "/trajectory.csv", sim + "/trajectory.csv");
  EXPECT_LT(d.largest, 1e-9) << "largest difference at step " << d.at_step;
  // What the platform reports of the attempts: on the stranger's side, writers that never matched.
  const std::string blind_said = fg::testing::read_file(blind_out),
                    inspector_said = fg::testing::read_file(inspector_out);
  EXPECT_NE(blind_said.find("forging commands, maps and targets"), std::string::npos) << blind_said;
  EXPECT_NE(blind_said.find("matched: command 0 map 0 target 0"), std::string::npos) << blind_said;
  EXPECT_NE(inspector_said.find("no writer of fg/control/command"), std::string::npos) << inspector_said;
  EXPECT_NE(inspector_said.find("matched: command 0 map 0 target 0"), std::string::npos) << inspector_said;
  std::filesystem::remove_all(base);
}

INSTANTIATE_TEST_SUITE_P(BothVendors, SecureRun, ::testing::Values("cyclonedds", "fastdds"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
