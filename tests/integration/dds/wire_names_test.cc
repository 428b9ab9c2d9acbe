// On the wire (tshark -Y rtps on lo), every fg/ topic is announced with its fg::msg type name, for
// each vendor: dds_probe writes every topic in another process while this one reads them all.
// Skipped, saying why, when tshark is missing or may not capture here.
#include "tests/integration/dds/dds_test_support.h"
#include "tests/unit/dds/samples.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

namespace fg::dds::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr int kCaptureSeconds = 8;
constexpr int kPublishSeconds = 3;

// A child process from argv, SIGKILLed when still running at destruction.
class Child {
 public:
  Child(std::vector<std::string> argv, const std::string& stderr_path) {
    pid_ = fork();
    if (pid_ == 0) {
      if (!stderr_path.empty()) std::freopen(stderr_path.c_str(), "w", stderr);
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  int join() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::istringstream in(list);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

bool tshark_available() { return std::system("command -v tshark >/dev/null 2>&1") == 0; }

long file_size(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 ? static_cast<long>(info.st_size) : -1;
}

template <class T>
std::unique_ptr<Reader<T>> read_topic(Participant& p) {
  return p.reader<T>(topic_of<T>(), QosProfile::kState);
}

class DdsWireNames : public ::testing::TestWithParam<Vendor> {};

TEST_P(DdsWireNames, EveryTopicAppearsWithItsTypeName) {
  if (!tshark_available()) GTEST_SKIP() << "tshark is not installed";
  const Vendor vendor = GetParam();
  const int domain_id = domains::kWireNames + static_cast<int>(vendor);
  const std::string dir = ::testing::TempDir();
  const std::string pcap = dir + "fg-wire-" + vendor_name(vendor) + ".pcapng";
  const std::string capture_log = pcap + ".log";
  std::remove(pcap.c_str());

  Child capture({"tshark", "-q", "-i", "lo", "-a", "duration:" + std::to_string(kCaptureSeconds), "-w", pcap},
                capture_log);
  for (int waited = 0; file_size(pcap) <= 0 && waited < 50; ++waited) std::this_thread::sleep_for(milliseconds(100));
  if (file_size(pcap) <= 0) {
    capture.join();
    GTEST_SKIP() << "tshark cannot capture on lo here: " << read_all(capture_log);
  }

  auto side = participant(vendor, domain_id, "wire-names-reader");
  auto plant = read_topic<PlantState>(*side);
  auto command = read_topic<ControlCommand>(*side);
  auto target = read_topic<TargetReference>(*side);
  auto map = read_topic<ObstacleMap>(*side);
  auto request = read_topic<NmpcRequest>(*side);
  auto solution = read_topic<NmpcSolution>(*side);
  auto governor = read_topic<GovernorStatus>(*side);
  auto safety = read_topic<SafetyStatus>(*side);
  Child probe({FG_DDS_PROBE, "--vendor", vendor_name(vendor), "--domain", std::to_string(domain_id), "--topics", "all",
               "--period-ms", "50", "--seconds", std::to_string(kPublishSeconds)},
              "");
  SafetyStatus last_safety;
  EXPECT_TRUE(safety->take_within(last_safety, kMatchTimeout)) << "the probe's samples never arrived";
  EXPECT_EQ(probe.join(), 0);
  EXPECT_EQ(capture.join(), 0) << read_all(capture_log);

  const std::string fields = pcap + ".fields";
  const std::string dissect_log = pcap + ".dissect.log";
  const std::string command_line = "tshark -r " + pcap +
                                   " -Y rtps -T fields -e rtps.param.topicName -e rtps.param.typeName > " + fields +
                                   " 2>" + dissect_log;
  ASSERT_EQ(std::system(command_line.c_str()), 0) << read_all(dissect_log);
  std::set<std::pair<std::string, std::string>> announced;
  std::istringstream lines(read_all(fields));
  for (std::string line; std::getline(lines, line);) {
    // One packet per line: its topic names, a tab, its type names; several per packet comma-joined.
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    const auto topic_names = split(line.substr(0, tab));
    const auto type_names = split(line.substr(tab + 1));
    for (std::size_t i = 0; i < topic_names.size() && i < type_names.size(); ++i) {
      announced.emplace(topic_names[i], type_names[i]);
    }
  }
  const std::pair<std::string, std::string> expected[] = {
      {topics::kPlantState, "fg::msg::PlantState"},         {topics::kControlCommand, "fg::msg::ControlCommand"},
      {topics::kTarget, "fg::msg::TargetReference"},        {topics::kObstacles, "fg::msg::ObstacleMap"},
      {topics::kNmpcRequest, "fg::msg::NmpcRequest"},       {topics::kNmpcSolution, "fg::msg::NmpcSolution"},
      {topics::kGovernorStatus, "fg::msg::GovernorStatus"}, {topics::kSafety, "fg::msg::SafetyStatus"}};
  for (const auto& topic_and_type : expected) {
    EXPECT_EQ(announced.count(topic_and_type), 1u)
        << topic_and_type.first << " with type " << topic_and_type.second << " not seen on the wire";
  }
}

std::string vendor_case_name(const ::testing::TestParamInfo<Vendor>& param) { return vendor_name(param.param); }

INSTANTIATE_TEST_SUITE_P(BothVendors, DdsWireNames, ::testing::Values(Vendor::kCycloneDds, Vendor::kFastDds),
                         vendor_case_name);

}  // namespace
}  // namespace fg::dds::testing
