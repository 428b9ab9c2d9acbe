// Faults from outside, as a user's shell would send them: while a real-time `fgctl run` flies Fig. 3,
// a service is found by its pid and killed (SIGKILL) at a random time, or the nmpc is frozen
// (SIGSTOP) for 2 s. fgctl run's supervision starts a killed service again and the flight completes:
// exit 0, no violation, every target reached, the death and the restart in summary.json; the frozen
// nmpc's steps fall back and the NMPC flies again after it. Inside this test's private network
// namespace; domains 172..178.
#include "common/record/topic_record.h"
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

namespace {

struct Case {
  std::string service, vendor;
  int domain;
};
void PrintTo(const Case& c, std::ostream* out) { *out << c.service << " on " << c.vendor; }

// The pid of the service's process on `domain` (0 if none).
pid_t service_pid(const std::string& service, int domain) {
  const std::string command = "pgrep -f 'fg_" + service + " .*--domain " + std::to_string(domain) + " ' | head -n 1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return 0;
  char line[64] = {};
  const bool read = std::fgets(line, sizeof line, pipe) != nullptr;
  pclose(pipe);
  return read ? static_cast<pid_t>(std::atol(line)) : 0;
}

// fgctl run in the background; its output into `log`.
pid_t start_run(const std::string& args, const std::string& log) {
  return fg::testing::start_fgctl(FG_FGCTL, args, log);
}

using fg::testing::wait_exit;

std::string run_args(const Case& c, const std::string& dir) {
  return "run --quiet --no-figures --mode realtime --dds-vendor " + c.vendor + " --domain " + std::to_string(c.domain) +
         " --scenario " + FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto --out " + dir;
}

void expect_safe_and_complete(const fg::record::RunSummary& s) {
  EXPECT_EQ(s.safety().violations(), 0);
  for (const auto& t : s.targets())
    EXPECT_TRUE(t.reached_at_s().has_number_value()) << "[" << t.r(0) << ", " << t.r(1) << "]";
}

// Line 23 in the path of every NMPC command of the record, the first after a governor's restart
// included: its POSS candidate was evaluated and its DSM is >= 0. Returns the number of k = 0 steps
// (Algorithm 1 started), one more per governor restart.
int expect_every_nmpc_command_passed_line_23(const std::string& dir) {
  fg::record::RecordReader reader(dir + "/record.fgrec");
  fg::record::Sample sample;
  int starts = 0, nmpc_commands = 0;
  while (reader.next(&sample)) {
    if (!sample.has_governor_status()) continue;
    const auto& g = sample.governor_status();
    if (g.decision() == fg::record::DECISION_INIT) ++starts;
    if (g.source() != fg::record::SOURCE_NMPC) continue;
    ++nmpc_commands;
    EXPECT_TRUE(g.candidate_evaluated()) << "seq " << g.seq();
    EXPECT_GE(g.dsm_candidate().value(), 0.0) << "seq " << g.seq();
  }
  EXPECT_GT(nmpc_commands, 0);
  return starts;
}

class KilledFromOutside : public ::testing::TestWithParam<Case> {};

TEST_P(KilledFromOutside, IsStartedAgainAndTheFlightCompletes) {
  const Case& c = GetParam();
  std::random_device device;
  const double at = std::uniform_real_distribution<double>(2.0, 14.0)(device);  // wall-clock s after the start
  RecordProperty("kill_after_s", std::to_string(at));
  const auto dir = std::filesystem::temp_directory_path() /
                   ("supervision_test_" + c.service + "_" + c.vendor + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string log = dir.string() + ".log";
  const pid_t run = start_run(run_args(c, dir.string()), log);
  std::this_thread::sleep_for(std::chrono::duration<double>(at));
  const pid_t victim = service_pid(c.service, c.domain);
  ASSERT_GT(victim, 0) << "no fg_" << c.service << " on domain " << c.domain;
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const int exit_code = wait_exit(run);
  ASSERT_EQ(exit_code, 0) << "killed after " << at << " s\n" << fg::testing::read_file(log);
  const fg::record::RunSummary s = fg::testing::read_summary(dir.string());
  expect_safe_and_complete(s);
  ASSERT_EQ(s.service_events_size(), 1) << fg::testing::read_file(log);
  const auto& e = s.service_events(0);
  EXPECT_EQ(e.service(), c.service);
  EXPECT_EQ(e.exit(), "killed by signal 9 (SIGKILL)");
  ASSERT_TRUE(e.restarted_at_s().has_number_value());
  EXPECT_GE(e.restarted_at_s().number_value(), e.at_s());
  const int starts = expect_every_nmpc_command_passed_line_23(dir.string());
  if (c.service == "governor") {
    EXPECT_EQ(starts, 2) << "the restarted governor starts Algorithm 1 again";
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove(log);
}

INSTANTIATE_TEST_SUITE_P(Services, KilledFromOutside,
                         ::testing::Values(Case{"nmpc", "cyclonedds", 172}, Case{"perception", "cyclonedds", 173},
                                           Case{"governor", "cyclonedds", 174}, Case{"nmpc", "fastdds", 175},
                                           Case{"perception", "fastdds", 176}, Case{"governor", "fastdds", 177}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return param.param.service + "_" + param.param.vendor;
                         });

// SIGSTOP of the nmpc for 2 s, then SIGCONT: the governor's fallback carries the steps it misses and
// the NMPC's commands come back after it; nothing is restarted (the process never exited).
TEST(FrozenFromOutside, NmpcFallsBackThenFliesAgain) {
  const Case c{"nmpc", "cyclonedds", 178};
  const auto dir = std::filesystem::temp_directory_path() / ("supervision_test_frozen_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string log = dir.string() + ".log";
  const pid_t run = start_run(run_args(c, dir.string()), log);
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const pid_t victim = service_pid(c.service, c.domain);
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(kill(victim, SIGCONT), 0);
  ASSERT_EQ(wait_exit(run), 0) << fg::testing::read_file(log);
  const fg::record::RunSummary s = fg::testing::read_summary(dir.string());
  expect_safe_and_complete(s);
  EXPECT_EQ(s.service_events_size(), 0);
  // trajectory.csv's source column: the longest run of steps without an NMPC command (the freeze;
  // a normal run has a few single fallback steps), then NMPC commands again.
  std::ifstream csv(dir.string() + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  int run_length = 0, longest = 0;
  bool nmpc_after_longest = false;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string field, source;
    for (int i = 0; i <= 14 && std::getline(fields, field, ','); ++i) source = field;
    if (source == "nmpc") {
      if (run_length == longest && longest > 0) nmpc_after_longest = true;
      run_length = 0;
      continue;
    }
    if (++run_length > longest) {
      longest = run_length;
      nmpc_after_longest = false;
    }
  }
  EXPECT_GE(longest, 10) << "2 s frozen at 50 ms a step: the steps without the NMPC";
  EXPECT_TRUE(nmpc_after_longest) << "the NMPC's commands did not come back";
  std::filesystem::remove_all(dir);
  std::filesystem::remove(log);
}

}  // namespace
