// Two systems on one machine, as two users would start them: two `fgctl run`s in one network
// namespace (this test's own, where nothing else runs), neither told a domain. Each must take a
// domain of its own, say which, and fly its own vehicle: its summary its own, its trajectory equal
// to the same run made alone. And two runs told to share a domain and a vehicle id (--join) are
// kept apart by their run ids alone. All in lockstep, so that "the same run" is exact.
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace {

using fg::testing::read_file;
using fg::testing::read_summary;
using fg::testing::start_fgctl;
using fg::testing::trajectory_difference;
using fg::testing::wait_exit;

std::string scenario(const std::string& name) {
  return std::string(FG_SOURCE_DIR) + "/deploy/scenarios/" + name + ".textproto";
}

struct RunSpec {
  std::string name, scenario, controller, extra;
};

// Two runs that differ (scenario and controller), so that one flying the other's vehicle shows.
const RunSpec kFig3{"fig3", "paper_fig3", "fg-nmpc", ""};
const RunSpec kWalls{"walls", "arrival_walls", "erg-psc", ""};

class TwoRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = (std::filesystem::temp_directory_path() /
             ("two_runs_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
              std::to_string(::getpid())))
                .string();
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(root_);
  }

  std::string args(const RunSpec& r, const std::string& dir, const std::string& more = "") const {
    return "run --no-figures --mode lockstep --scenario " + scenario(r.scenario) + " --controller " + r.controller +
           " --out " + dir + " " + r.extra + " " + more;
  }
  // The run alone, on a domain nothing else uses.
  std::string solo(const RunSpec& r, int domain) {
    const std::string dir = root_ + "/" + r.name + "-alone";
    const pid_t pid = start_fgctl(FG_FGCTL, args(r, dir, "--domain " + std::to_string(domain)), dir + ".log");
    EXPECT_EQ(wait_exit(pid), 0) << read_file(dir + ".log");
    return dir;
  }
  // A run's outputs: its own, equal to the run alone.
  void expect_its_own(const RunSpec& r, const std::string& dir, const std::string& alone) {
    const fg::record::RunSummary s = read_summary(dir), a = read_summary(alone);
    EXPECT_EQ(s.scenario(), a.scenario());
    EXPECT_EQ(s.controller(), r.controller);
    EXPECT_EQ(s.steps(), a.steps());
    EXPECT_EQ(s.foreign_states(), 0);
    EXPECT_EQ(s.run_id().size(), 16u);
    const auto d = trajectory_difference(dir + "/trajectory.csv", alone + "/trajectory.csv");
    EXPECT_LE(d.largest, 1e-9) << r.name << ": largest difference from the run alone at step " << d.at_step;
  }

  std::string root_;
};

// Both at once, and the second 3 s after the first (the first, of Fig. 3 in real time, still flying).
TEST_F(TwoRuns, StartedTogetherEachTakesADomainOfItsOwn) {
  const std::string a = root_ + "/fig3", b = root_ + "/walls";
  const pid_t pa = start_fgctl(FG_FGCTL, args(kFig3, a), a + ".log");
  const pid_t pb = start_fgctl(FG_FGCTL, args(kWalls, b), b + ".log");
  ASSERT_EQ(wait_exit(pa), 0) << read_file(a + ".log");
  ASSERT_EQ(wait_exit(pb), 0) << read_file(b + ".log");
  const fg::record::RunSummary sa = read_summary(a), sb = read_summary(b);
  EXPECT_NE(sa.domain_id(), sb.domain_id());
  EXPECT_NE(sa.run_id(), sb.run_id());
  EXPECT_NE(read_file(a + ".log").find("run: domain " + std::to_string(sa.domain_id()) + ","), std::string::npos);
  EXPECT_NE(read_file(b + ".log").find("run: domain " + std::to_string(sb.domain_id()) + ","), std::string::npos);
  expect_its_own(kFig3, a, solo(kFig3, 200));
  expect_its_own(kWalls, b, solo(kWalls, 201));
}

TEST_F(TwoRuns, StartedThreeSecondsApartTheSecondPassesTheFirstsDomainBy) {
  const std::string a = root_ + "/fig3-realtime", b = root_ + "/walls";
  const pid_t pa = start_fgctl(FG_FGCTL, args(kFig3, a, "--mode realtime --duration 8"), a + ".log");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const pid_t pb = start_fgctl(FG_FGCTL, args(kWalls, b), b + ".log");
  ASSERT_EQ(wait_exit(pb), 0) << read_file(b + ".log");
  ASSERT_EQ(wait_exit(pa), 0) << read_file(a + ".log");
  const fg::record::RunSummary sa = read_summary(a), sb = read_summary(b);
  EXPECT_NE(sa.domain_id(), sb.domain_id());
  EXPECT_NE(read_file(b + ".log").find("run: passed over domain " + std::to_string(sa.domain_id()) + ": "),
            std::string::npos)
      << read_file(b + ".log");
  EXPECT_EQ(sa.safety().violations(), 0);
  EXPECT_EQ(sa.other_run_samples(), 0);
  expect_its_own(kWalls, b, solo(kWalls, 202));
}

// A domain in use, asked for by name: refused (exit 5) unless --join; with --join, the two runs
// share the domain and the vehicle id, and the run ids alone keep them apart.
TEST_F(TwoRuns, AskedForADomainInUseRefusedUnlessJoinedThenKeptApartByRunId) {
  const std::string a = root_ + "/fig3", b = root_ + "/walls", refused = root_ + "/refused";
  const pid_t pa = start_fgctl(FG_FGCTL, args(kFig3, a, "--mode realtime --duration 10 --domain 210"), a + ".log");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const pid_t pr = start_fgctl(FG_FGCTL, args(kWalls, refused, "--domain 210"), refused + ".log");
  EXPECT_EQ(wait_exit(pr), 5) << read_file(refused + ".log");
  EXPECT_NE(read_file(refused + ".log").find("domain 210 is in use by"), std::string::npos)
      << read_file(refused + ".log");
  const pid_t pb = start_fgctl(FG_FGCTL, args(kWalls, b, "--domain 210 --join"), b + ".log");
  ASSERT_EQ(wait_exit(pb), 0) << read_file(b + ".log");
  ASSERT_EQ(wait_exit(pa), 0) << read_file(a + ".log");
  const fg::record::RunSummary sa = read_summary(a), sb = read_summary(b);
  EXPECT_EQ(sa.domain_id(), 210);
  EXPECT_EQ(sb.domain_id(), 210);
  EXPECT_EQ(sa.vehicle_id(), sb.vehicle_id());
  EXPECT_GT(sa.other_run_samples(), 0) << "the first run's recorder saw none of the second's samples";
  EXPECT_GT(sb.other_run_samples(), 0) << "the second run's recorder saw none of the first's samples";
  EXPECT_EQ(sa.safety().violations(), 0);
  EXPECT_EQ(sa.foreign_states(), 0);
  expect_its_own(kWalls, b, solo(kWalls, 211));
  // The services of each run ignored the other's samples and said so.
  EXPECT_NE(read_file(b + "/logs/governor.log").find("of another run"), std::string::npos);
}

}  // namespace
