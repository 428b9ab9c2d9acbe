// `fgctl run` end to end: four service processes over real DDS (inside this test's private network
// namespace), against `fgctl sim` of the same scenario. Domains 140..159 are this file's.
#include "common/record/topic_record.h"
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <sched.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using fg::testing::ProcessResult;
using fg::testing::read_file;
using fg::testing::read_summary;

fg::testing::ProcessResult run_fgctl(const std::string& args) { return fg::testing::run_fgctl(FG_FGCTL, args); }

// stdout of a shell command (the pattern trick 14[5] keeps pgrep from matching this shell).
std::string shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "popen failed";
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  pclose(pipe);
  return out;
}

std::string temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("fgctl_run_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

std::string scenario(const std::string& name) {
  return std::string(FG_SOURCE_DIR) + "/deploy/scenarios/" + name + ".textproto";
}

void expect_safe_and_complete(const fg::record::RunSummary& s) {
  EXPECT_EQ(s.safety().violations(), 0);
  for (const auto& t : s.targets()) {
    EXPECT_FALSE(t.reached_at_s().has_null_value()) << "target [" << t.r(0) << ", " << t.r(1) << "] never reached";
    EXPECT_LE(t.final_error_m(), 0.05);
  }
}

struct VendorCase {
  std::string name;
  std::string flags;
  int domain;
};

void PrintTo(const VendorCase& c, std::ostream* out) { *out << c.name; }

class LockstepRun : public ::testing::TestWithParam<VendorCase> {
 protected:
  static void SetUpTestSuite() {
    reference_dir_ = temp_dir("sim");
    const auto r =
        run_fgctl("sim --quiet --horizon 5 --scenario " + scenario("paper_fig3") + " --out " + reference_dir_);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(reference_dir_); }
  static std::string reference_dir_;
};
std::string LockstepRun::reference_dir_;

// The distributed trajectory equals the in-process one to 1e-9 at every step, and the run is a
// complete Fig. 3 flight; its record alone gives the same summary back.
TEST_P(LockstepRun, EqualsInProcessTrajectoryAndReportReproducesSummary) {
  const VendorCase& c = GetParam();
  const std::string dir = temp_dir(c.name);
  const auto r = run_fgctl("run --quiet --no-figures --mode lockstep --horizon 5 --domain " + std::to_string(c.domain) +
                           " " + c.flags + " --scenario " + scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output << read_file(dir + "/logs/governor.log") << read_file(dir + "/logs/nmpc.log");
  const auto summary = read_summary(dir);
  EXPECT_EQ(summary.mode(), "lockstep");
  // The cycle (state k -> state k+1) holds command k's delivery and the plant's step on top of the
  // state -> command latency, so it is the longer of the two.
  ASSERT_TRUE(summary.timing_ms().has_cycle());
  ASSERT_TRUE(summary.timing_ms().has_command_latency());
  EXPECT_GT(summary.timing_ms().cycle().p50(), summary.timing_ms().command_latency().p50());
  // Each service's peak RSS, from the kernel at its exit.
  const std::string resources = read_file(dir + "/resources.json");
  for (const char* service : {"plant_sim", "perception", "governor", "nmpc"})
    EXPECT_NE(resources.find(std::string("\"") + service + "\": {\"peak_rss_mb\": "), std::string::npos) << resources;
  // And, of the completed run, every process's CPU during the flight (fgctl's own too).
  google::protobuf::Struct usage;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(resources, &usage).ok()) << resources;
  for (const char* process : {"plant_sim", "perception", "governor", "nmpc", "fgctl"}) {
    const auto entry = usage.fields().find(process);
    ASSERT_NE(entry, usage.fields().end()) << process << " missing from " << resources;
    const auto& fields = entry->second.struct_value().fields();
    ASSERT_TRUE(fields.count("flight_cpu_ms_per_step") && fields.count("flight_context_switches_per_step"))
        << resources;
    EXPECT_GT(fields.at("flight_cpu_ms_per_step").number_value(), 0.0) << process;
    EXPECT_GT(fields.at("flight_context_switches_per_step").number_value(), 0.0) << process;
    EXPECT_GT(fields.at("flight_steps").number_value(), 0.0) << process;
  }
  expect_safe_and_complete(summary);

  const auto flown = fg::testing::trajectory_difference(dir + "/trajectory.csv", reference_dir_ + "/trajectory.csv");
  EXPECT_LE(flown.largest, 1e-9) << "largest difference at step " << flown.at_step;

  const std::string report_dir = dir + "/from_record";
  const auto rep = run_fgctl("report " + dir + "/record.fgrec --no-figures --quiet --out " + report_dir);
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  // Equal as messages (the JSON text orders map entries as protobuf's hash maps iterate).
  const auto rebuilt = read_summary(report_dir);
  std::string difference;
  google::protobuf::util::MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&difference);
  EXPECT_TRUE(differencer.Compare(rebuilt, summary)) << difference;
  EXPECT_EQ(read_file(report_dir + "/trajectory.csv"), read_file(dir + "/trajectory.csv"));
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Vendors, LockstepRun,
    ::testing::Values(VendorCase{"cyclonedds", "--dds-vendor cyclonedds", 140},
                      VendorCase{"fastdds", "--dds-vendor fastdds", 141},
                      VendorCase{"mixed",
                                 "--dds-vendor cyclonedds --governor-vendor cyclonedds --nmpc-vendor fastdds "
                                 "--plant-vendor fastdds --insecure",
                                 142}),
    [](const ::testing::TestParamInfo<VendorCase>& param_info) { return param_info.param.name; });

// Lockstep, the governor away for 1 s (stopped at t = 1 s, started again 1 s later): the plant
// steps on under its failsafe, one step per --command-timeout-ms, and on the governor's commands
// again once it is back: every step of the run, each with a command or the failsafe, for each
// vendor's delivery thread (where the plant applies a command and publishes the next state).
// The failsafe is the PSC hover where it began, closed loop: with a timeout of 2 Ts and the restarted
// governor found up to seconds later (3.1 s with Fast DDS), the plant flies tens of steps
// under it without a constraint violation (the open-loop hover it replaced drifted 31 steps into 95).
class LockstepGovernorAway : public ::testing::TestWithParam<VendorCase> {};

TEST_P(LockstepGovernorAway, PlantStepsOnUnderTheFailsafeAndTakesCommandsAgain) {
  const VendorCase& c = GetParam();
  const std::string dir = temp_dir("away_" + c.name);
  const auto r = run_fgctl("run --quiet --no-figures --mode lockstep --domain " + std::to_string(c.domain) + " " +
                           c.flags + " --duration 6 --command-timeout-ms 100 --fault restart:governor@1+1 --scenario " +
                           scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output << read_file(dir + "/logs/plant_sim.log");
  // trajectory.csv: k is column 0, the command's source column 14.
  std::ifstream csv(dir + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> sources;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string field;
    for (int column = 0; column <= 14 && std::getline(fields, field, ','); ++column) {
    }
    sources.push_back(field);
  }
  ASSERT_EQ(sources.size(), 121u);  // k = 0..120: 6 s of 50 ms steps
  const auto first_failsafe = std::find(sources.begin(), sources.end(), "failsafe");
  ASSERT_NE(first_failsafe, sources.end()) << "no step under the failsafe";
  EXPECT_GE(first_failsafe - sources.begin(), 19);  // not before the governor went, at t = 1 s
  const auto last_failsafe = std::find(sources.rbegin(), sources.rend(), "failsafe").base();
  // The governor is away 1 s of wall-clock time and then starts, at 100 ms a failsafe step: about
  // 10 steps, 9 when the restarted governor answers within the step its absence ends in (4 of 8
  // runs of 4abb6e0; a CI failed on it). At least half of them: the failsafe carried the plant
  // through the absence, not through one late command.
  EXPECT_GE(last_failsafe - first_failsafe, 5);
  EXPECT_LT(last_failsafe - sources.begin(), 110) << "the governor's commands never came back";
  EXPECT_EQ(std::count(last_failsafe, sources.end(), "failsafe"), 0);
  EXPECT_EQ(read_summary(dir).safety().violations(), 0);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Vendors, LockstepGovernorAway,
                         ::testing::Values(VendorCase{"cyclonedds", "--dds-vendor cyclonedds", 149},
                                           VendorCase{"fastdds", "--dds-vendor fastdds", 150}),
                         [](const ::testing::TestParamInfo<VendorCase>& param_info) { return param_info.param.name; });

// The "a priori unknown environment": with a 2.5 m sensing radius obstacles enter the map as the
// vehicle approaches, and the flight stays collision-free and reaches its targets (at 3 m/s the
// vehicle outruns such a sensor: without the known region of the maps, the DSM's, it flew into
// obstacles found too late).
TEST(FgctlRun, SensingRadiusRevealsObstaclesOnTheWay) {
  const std::string dir = temp_dir("sensing");
  const auto r = run_fgctl("run --quiet --no-figures --domain 143 --sensing-radius 2.5 --scenario " +
                           scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_safe_and_complete(read_summary(dir));
  fg::record::RecordReader reader(dir + "/record.fgrec");
  fg::record::Sample sample;
  std::vector<int> sizes;
  std::set<unsigned long> versions;
  while (reader.next(&sample))
    if (sample.has_obstacle_map() && versions.insert(sample.obstacle_map().version()).second)
      sizes.push_back(sample.obstacle_map().obstacles_size());
  ASSERT_GE(sizes.size(), 3u) << "the map should grow in several versions";
  EXPECT_LT(sizes.front(), sizes.back());
  EXPECT_TRUE(std::is_sorted(sizes.begin(), sizes.end()));
  std::filesystem::remove_all(dir);
}

// Fail closed: a --dds-config that is a directory, empty or not XML stops every command at start-up
// with exit 3 (a bad input file) and the file named, before any participant exists; so does a
// scenario whose name would leave the output folder.
TEST(FgctlRun, UnusableConfigFilesAndUnsafeNamesAreStartUpErrors) {
  const std::string dir = temp_dir("bad_config");
  std::filesystem::create_directories(dir);
  const std::string empty = dir + "/empty.xml", not_xml = dir + "/not.xml";
  std::ofstream(empty).close();
  std::ofstream(not_xml) << "<CycloneDDS>";
  const struct {
    std::string file, reason;
  } cases[] = {{dir, "is a directory"}, {empty, "is empty"}, {not_xml, "is not well-formed XML"}};
  for (const auto& c : cases) {
    for (const std::string& command :
         {"run --quiet --no-figures --domain 147 --scenario " + scenario("paper_fig3") + " --out " + dir + "/run",
          std::string("topic list --domain 147")}) {
      const auto r = run_fgctl(command + " --dds-config " + c.file);
      EXPECT_EQ(r.exit_code, 3) << command << " --dds-config " << c.file << "\n" << r.output;
      EXPECT_NE(r.output.find("'" + c.file + "' " + c.reason), std::string::npos) << r.output;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/summary.json"));
  const std::string escaping = dir + "/escaping.textproto";
  std::ifstream in(scenario("paper_fig3"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("name: \"paper_fig3\""), std::string("name: \"paper_fig3\"").size(), "name: \"../../escape\"");
  std::ofstream(escaping) << text;
  const auto r = run_fgctl("run --quiet --no-figures --domain 147 --scenario " + escaping);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("name: '../../escape' cannot name an output folder"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

// Real time: the plant steps on the wall clock; the run completes and reports its command latency.
TEST(FgctlRun, RealTimeModeCompletesAndReportsLatency) {
  const std::string dir = temp_dir("realtime");
  const auto r = run_fgctl("run --quiet --no-figures --mode realtime --duration 3 --domain 144 --scenario " +
                           scenario("paper_fig3") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_summary(dir);
  EXPECT_EQ(s.mode(), "realtime");
  EXPECT_EQ(s.steps(), 61);
  EXPECT_EQ(s.safety().violations(), 0);
  ASSERT_TRUE(s.timing_ms().has_command_latency());
  EXPECT_GT(s.timing_ms().command_latency().p50(), 0.0);
  EXPECT_FALSE(s.timing_ms().has_cycle()) << "in real time the plant's timer sets the cycle";
  std::filesystem::remove_all(dir);
}

// bench services: the in-process run and one lockstep run over DDS, reported on the results page
// with each service's peak RSS (the numbers are the runs', not asserted beyond being measured).
TEST(FgctlRun, BenchServicesReportsCycleAndMemoryOfEveryService) {
  const std::string dir = temp_dir("bench_services");
  const std::string page = dir + "/RESULTS.md";
  const auto r = run_fgctl(
      "bench services --quiet --vendors cyclonedds --realtime-vendor none --repeats 2 --domain 146 "
      "--scenario " +
      scenario("paper_fig3") + " --out " + dir + "/runs --results " + page);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string text = fg::testing::read_file(page);
  EXPECT_NE(text.find("<!-- bench:services -->"), std::string::npos) << text;
  // Two alternated rounds, each with its figures; one row per vendor.
  const auto rounds_at = text.find("- the 2 alternated rounds");
  ASSERT_NE(rounds_at, std::string::npos) << text;
  const std::string rounds = text.substr(rounds_at, text.find('\n', rounds_at) - rounds_at);
  std::istringstream cycles(rounds.substr(rounds.find("cyclonedds cycle p50") + 20));
  double first = 0.0, second = 0.0;
  EXPECT_TRUE(cycles >> first >> second) << rounds;
  EXPECT_GT(first, 0.0);
  EXPECT_GT(second, 0.0);
  const auto row_at = text.find("| lockstep, cyclonedds | 501 | 0 |");
  EXPECT_NE(row_at, std::string::npos) << text;
  EXPECT_EQ(text.find("| lockstep, cyclonedds | ", row_at + 1), std::string::npos) << text;
  EXPECT_NE(text.find("| lockstep, cyclonedds, recorder in the normal class | 501 | 0 |"), std::string::npos) << text;
  EXPECT_NE(text.find("| lockstep, cyclonedds, loop in SCHED_FIFO | 501 | 0 |"), std::string::npos) << text;
  EXPECT_NE(text.find("DDS adds to the state → command → state cycle, lockstep p50"), std::string::npos) << text;
  // The vendor's own four hops, measured in the same rounds (build/bench/cyclone_pingpong), beside it.
  const auto beyond_at = text.find("DDS adds beyond them");
  ASSERT_NE(beyond_at, std::string::npos) << text;
  const auto floor_at = text.find("| cyclonedds | ", beyond_at);
  ASSERT_NE(floor_at, std::string::npos) << text;
  const std::string floor_row = text.substr(floor_at, text.find('\n', floor_at) - floor_at);
  EXPECT_EQ(floor_row.find("–"), std::string::npos) << "not measured: " << floor_row;
  EXPECT_NE(floor_row.find(" / "), std::string::npos) << floor_row;
  // DDS Security's cost: the vendor's runs with it (as shipped) and with --insecure, alternated.
  EXPECT_NE(text.find("| lockstep, cyclonedds, --insecure | 501 | 0 |"), std::string::npos) << text;
  const auto security_at = text.find("| security adds [ms] |");
  ASSERT_NE(security_at, std::string::npos) << text;
  const auto security_row_at = text.find("| cyclonedds | ", security_at);
  ASSERT_NE(security_row_at, std::string::npos) << text;
  const std::string security_row = text.substr(security_row_at, text.find('\n', security_row_at) - security_row_at);
  EXPECT_EQ(std::count(security_row.begin(), security_row.end(), '|'), 7) << security_row;
  EXPECT_EQ(security_row.find("nan"), std::string::npos) << security_row;
  EXPECT_NE(text.find("<!-- bench:dds -->"), std::string::npos) << "the DDS section's place is kept";
  for (const char* service : {"plant_sim", "perception", "governor", "nmpc"})
    EXPECT_NE(text.find(std::string("| ") + service + " (lockstep, cyclonedds) | "), std::string::npos) << service;
  const auto rss_at = text.find("| in process: `fgctl sim`");
  ASSERT_NE(rss_at, std::string::npos) << text;
  const auto value_at = text.find("| ", rss_at + 2) + 2;  // the cell after the name
  EXPECT_GT(std::stod(text.substr(value_at)), 1.0) << text.substr(rss_at, 120);
  std::filesystem::remove_all(dir);
}

// Until the run in `dir` is flying (states recorded), at most 30 s.
void wait_until_flying(const std::string& dir) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until && fg::testing::record_bytes(dir) < 20000)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

// The scheduling class and real-time priority (fields 41 and 40 of /proc/PID/task/TID/stat) of
// every thread of a process, by the thread's name.
using Classes = std::set<std::pair<int, int>>;
std::map<std::string, Classes> thread_classes(pid_t pid) {
  std::map<std::string, Classes> classes;
  std::error_code error;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", error)) {
    std::ifstream stat(task.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const auto name_begins = text.find('('), after_name = text.rfind(')');  // the name may hold spaces
    if (name_begins == std::string::npos || after_name == std::string::npos) continue;
    const std::string name = text.substr(name_begins + 1, after_name - name_begins - 1);
    std::istringstream fields(text.substr(after_name + 2));  // field 3 (state) onwards
    std::string field;
    int priority = -1;
    for (int f = 3; f <= 41 && fields >> field; ++f) {
      if (f == 40) priority = std::stoi(field);
      if (f == 41) classes[name].insert({std::stoi(field), priority});
    }
  }
  return classes;
}

// Every class any thread of the process is in.
Classes all_classes(const std::map<std::string, Classes>& by_name) {
  Classes all;
  for (const auto& [name, classes] : by_name) all.insert(classes.begin(), classes.end());
  return all;
}

// The scheduling classes of fgctl run's processes, looked at while `args` fly: fgctl's own, and
// each service's by its name (/proc/PID/comm).
struct RunClasses {
  std::map<std::string, Classes> fgctl;
  std::map<std::string, std::map<std::string, Classes>> services;
  int exit_code = -1;
};

RunClasses classes_while_flying(const std::string& dir, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  RunClasses r;
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    execv(FG_FGCTL, argv.data());
    _exit(127);
  }
  wait_until_flying(dir);  // then look at fgctl and its children
  r.fgctl = thread_classes(pid);
  std::istringstream children(shell("pgrep -P " + std::to_string(pid)));
  for (pid_t child; children >> child;) {
    std::string name = shell("cat /proc/" + std::to_string(child) + "/comm");
    name.erase(name.find_last_not_of('\n') + 1);
    r.services[name] = thread_classes(child);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) == pid && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

// The recorder (fgctl run's own threads, DDS ones included) in SCHED_BATCH; in real time the
// control loop in SCHED_FIFO, the plant and the governor at one priority, every thread of both that carries
// samples (a DDS receive thread left in the normal class would queue them behind the CPU's other
// work), the DDS vendor's housekeeping threads (Cyclone DDS, the default, names them) in the normal
// class; nmpc and perception in the class fgctl had (SCHED_OTHER here): a service that inherited
// the recorder's class would lose its wake-ups.
TEST(FgctlRun, RecorderInBatchClassControlLoopInFifoTheOthersInTheNormalOne) {
  const std::string dir = temp_dir("sched");
  const RunClasses r =
      classes_while_flying(dir, {FG_FGCTL, "run", "--quiet", "--no-figures", "--mode", "realtime", "--domain", "147",
                                 "--duration", "4", "--scenario", scenario("paper_fig3"), "--out", dir});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(all_classes(r.fgctl), (Classes{{SCHED_BATCH, 0}}));
  ASSERT_EQ(r.services.size(), 4u);
  const std::set<std::string> housekeeping{"gc", "dq.builtins", "tev", "fsm"};  // fsm: DDS Security's handshakes
  for (const auto& [service, priority] : {std::pair<std::string, int>{"fg_plant_sim", 20}, {"fg_governor", 20}}) {
    const auto& threads = r.services.at(service);
    for (const std::string& name : std::vector<std::string>{"recv", "recvUC", service.substr(0, 15)}) {
      ASSERT_TRUE(threads.count(name)) << service << " has no thread " << name;
      EXPECT_EQ(threads.at(name), (Classes{{SCHED_FIFO, priority}})) << service << ", " << name;
    }
    for (const auto& name : housekeeping) {
      ASSERT_TRUE(threads.count(name)) << service << " has no thread " << name;
      EXPECT_EQ(threads.at(name), (Classes{{SCHED_OTHER, 0}})) << service << ", " << name;
    }
    for (const auto& [name, classes] : threads) {
      if (housekeeping.count(name)) continue;
      EXPECT_EQ(classes, (Classes{{SCHED_FIFO, priority}})) << service << ", " << name;
    }
  }
  EXPECT_EQ(all_classes(r.services.at("fg_nmpc")), (Classes{{SCHED_OTHER, 0}}));
  EXPECT_EQ(all_classes(r.services.at("fg_perception")), (Classes{{SCHED_OTHER, 0}}));
  std::filesystem::remove_all(dir);
}

// --loop-priority 0: every service in fgctl's class, the loop too.
TEST(FgctlRun, LoopPriorityZeroLeavesEveryServiceInTheNormalClass) {
  const std::string dir = temp_dir("sched0");
  const RunClasses r = classes_while_flying(
      dir, {FG_FGCTL, "run", "--quiet", "--no-figures", "--mode", "realtime", "--loop-priority", "0", "--domain", "148",
            "--duration", "4", "--scenario", scenario("paper_fig3"), "--out", dir});
  EXPECT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.services.size(), 4u);
  for (const auto& [name, threads] : r.services) EXPECT_EQ(all_classes(threads), (Classes{{SCHED_OTHER, 0}})) << name;
  std::filesystem::remove_all(dir);
}

// Ctrl-C: fgctl stops every service, keeps what it recorded and says the run is incomplete.
TEST(FgctlRun, InterruptStopsEveryServiceAndKeepsTheRecord) {
  const std::string dir = temp_dir("interrupt");
  const std::string sc = scenario("paper_fig3_long");  // before fork: the child only calls execl
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(FG_FGCTL, FG_FGCTL, "run", "--quiet", "--no-figures", "--mode", "realtime", "--domain", "145", "--scenario",
          sc.c_str(), "--out", dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  wait_until_flying(dir);  // then interrupt it
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // No service of this run is left (each had --domain 145 on its command line).
  EXPECT_EQ(shell("pgrep -f -- 'fg_[a-z_]* .*--domain 14[5]'"), "");
  fg::record::RecordReader reader(dir + "/record.fgrec");
  fg::record::Sample sample;
  int states = 0;
  while (reader.next(&sample)) states += sample.has_plant_state();
  EXPECT_GT(states, 10);
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  std::filesystem::remove_all(dir);
}

}  // namespace
