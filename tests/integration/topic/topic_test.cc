// `fgctl topic` and `fgctl node` against a live system over real DDS, inside this test's private
// network namespace, with fgctl on the same vendor as the services and on the other one. Domains
// 160..179 are this file's.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
using google::protobuf::Struct;
using google::protobuf::Value;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("fgctl_topic_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

struct Result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs fgctl with the arguments (a shell word list) and waits for it.
Result fgctl(const std::string& args) {
  static int calls = 0;
  const std::string err_file = std::filesystem::temp_directory_path() /
                               ("fgctl_topic_test_err_" + std::to_string(::getpid()) + "_" + std::to_string(++calls));
  const std::string command = std::string(FG_BIN_DIR) + "/fgctl " + args + " 2>" + err_file;
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_file(err_file);
  std::filesystem::remove(err_file);
  return r;
}

// A background process in its own process group, its output in a log file; stopped (SIGINT, then
// SIGKILL after 10 s) with everything it started when the object goes.
class Background {
 public:
  Background(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      std::FILE* out = std::freopen(log.c_str(), "w", stdout);
      if (out == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(127);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);
  }
  ~Background() { stop(); }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  void stop() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGINT);
    const auto until = std::chrono::steady_clock::now() + 10s;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > until) {
        ::kill(-pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(50ms);
    }
    ::kill(-pid_, SIGKILL);  // anything of the group still there
    pid_ = -1;
  }
  std::string log() const { return read_file(log_); }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

Struct parse_json(const std::string& text) {
  Struct s;
  const auto status = google::protobuf::util::JsonStringToMessage(text, &s);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << text;
  return s;
}

// The member names of every struct of idl/fg_msgs.idl, by struct name.
std::map<std::string, std::set<std::string>> idl_members() {
  const std::string idl =
      std::regex_replace(read_file(std::string(FG_SOURCE_DIR) + "/idl/fg_msgs.idl"), std::regex("//[^\n]*"), "");
  std::map<std::string, std::set<std::string>> out;
  const std::regex structure("struct\\s+(\\w+)\\s*\\{([^}]*)\\}");
  const std::regex member("(\\w+)\\s*(\\[[^\\]]*\\])?\\s*;");
  for (std::sregex_iterator s(idl.begin(), idl.end(), structure), end; s != end; ++s) {
    const std::string body = (*s)[2];
    for (std::sregex_iterator m(body.begin(), body.end(), member); m != end; ++m) out[(*s)[1]].insert((*m)[1]);
  }
  return out;
}

struct TopicCase {
  const char* topic;
  const char* type;           // IDL struct
  const char* payload_field;  // record::Sample's oneof field
};
const std::vector<TopicCase> kTopics = {
    {"fg/plant/state", "PlantState", "plant_state"},
    {"fg/control/command", "ControlCommand", "control_command"},
    {"fg/mission/target", "TargetReference", "target_reference"},
    {"fg/perception/obstacles", "ObstacleMap", "obstacle_map"},
    {"fg/nmpc/request", "NmpcRequest", "nmpc_request"},
    {"fg/nmpc/solution", "NmpcSolution", "nmpc_solution"},
    {"fg/governor/status", "GovernorStatus", "governor_status"},
    {"fg/safety/clearance", "SafetyStatus", "safety_status"},
};

struct Vendors {
  std::string services;
  std::string fgctl;
  int index;
};

void PrintTo(const Vendors& v, std::ostream* out) { *out << "services " << v.services << ", fgctl " << v.fgctl; }

std::string vendors_name(const testing::TestParamInfo<Vendors>& info) {
  return "services_" + info.param.services + "_fgctl_" + info.param.fgctl;
}

class TopicTest : public testing::TestWithParam<Vendors> {
 protected:
  // fgctl's options for this case: its vendor, the domain, and the keystore of a secure system.
  std::string on(int domain) const {
    return " --domain " + std::to_string(domain) + " --dds-vendor " + GetParam().fgctl +
           (keys_.empty() ? "" : " --keystore " + keys_);
  }
  // DDS Security where the vendors allow it: the system and fgctl on one vendor (docs/SECURITY.md).
  bool secure() const { return GetParam().services == GetParam().fgctl; }
  std::string keys_;  // the secure system's keystore; empty: none
  // Waits until plant states flow (the services take a few seconds to start and find each other).
  bool states_flow(int domain, std::chrono::seconds within) const {
    const auto until = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < until) {
      if (fgctl("topic echo fg/plant/state --once --timeout 5" + on(domain)).exit_code == 0) return true;
    }
    return false;
  }
};

// A system flown by `fgctl run` in real time: list, node list, echo of every topic, hz.
TEST_P(TopicTest, InspectsARunningSystem) {
  const int domain = 160 + GetParam().index;
  const std::string dir = temp_dir("system_" + std::to_string(domain));
  if (secure()) keys_ = dir + "/keys";
  std::vector<std::string> run_argv = {std::string(FG_BIN_DIR) + "/fgctl",
                                       "run",
                                       "--scenario",
                                       std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3_long.textproto",
                                       "--mode",
                                       "realtime",
                                       "--duration",
                                       "60",
                                       "--domain",
                                       std::to_string(domain),
                                       "--dds-vendor",
                                       GetParam().services,
                                       "--quiet",
                                       "--no-figures",
                                       "--out",
                                       dir + "/run"};
  if (secure()) run_argv.insert(run_argv.end(), {"--keystore", keys_});
  else run_argv.push_back("--insecure");
  Background run(run_argv, dir + "/run.log");
  ASSERT_TRUE(states_flow(domain, 60s)) << run.log();

  // A secure system is read with the inspector's identity only: without it, fgctl sees nothing and
  // says why; the inspector may not write.
  if (secure()) {
    const std::string bare = " --domain " + std::to_string(domain) + " --dds-vendor " + GetParam().fgctl;
    const Result blind = fgctl("topic list --settle 2" + bare);
    EXPECT_EQ(blind.exit_code, 0) << blind.err;
    EXPECT_EQ(blind.out.find("fg/plant/state"), std::string::npos) << blind.out;
    EXPECT_NE(blind.err.find("seen only with --keystore DIR"), std::string::npos) << blind.err;
    const Result unread = fgctl("topic echo fg/plant/state --once --timeout 3" + bare);
    EXPECT_NE(unread.exit_code, 0) << unread.out;
    EXPECT_NE(unread.err.find("--keystore DIR"), std::string::npos) << unread.err;
    const Result refused = fgctl("topic pub fg/mission/target --r 1,1" + on(domain));
    EXPECT_NE(refused.exit_code, 0) << "the inspector wrote a target: " << refused.out << refused.err;
  }

  // topic list: the eight topics, their IDL type names, writers of the services' vendor.
  const Result list = fgctl("topic list --json --settle 3" + on(domain));
  ASSERT_EQ(list.exit_code, 0) << list.err;
  std::map<std::string, const Value*> listed;
  const Struct listing = parse_json(list.out);
  for (const Value& topic : listing.fields().at("topics").list_value().values())
    listed[topic.struct_value().fields().at("name").string_value()] = &topic;
  for (const auto& c : kTopics) {
    ASSERT_TRUE(listed.count(c.topic)) << c.topic << " not listed:\n" << list.out;
    const auto& fields = listed[c.topic]->struct_value().fields();
    const auto& types = fields.at("types").list_value().values();
    ASSERT_EQ(types.size(), 1) << c.topic;
    EXPECT_EQ(types[0].string_value(), std::string("fg::msg::") + c.type) << c.topic;
    const auto& writers = fields.at("writers").list_value().values();
    EXPECT_GE(writers.size(), 1) << c.topic;
    EXPECT_GE(fields.at("readers").list_value().values().size(), 1) << c.topic;
    for (const Value& w : writers)
      EXPECT_EQ(w.struct_value().fields().at("vendor").string_value(), GetParam().services) << c.topic;
  }
  const auto& state_writers = listed["fg/plant/state"]->struct_value().fields().at("writers").list_value().values();
  ASSERT_EQ(state_writers.size(), 1);
  EXPECT_EQ(state_writers[0].struct_value().fields().at("participant").string_value(), "plant_sim");

  // node list: the four services by name, vendor, host and process.
  const Result nodes = fgctl("node list --json --settle 2" + on(domain));
  ASSERT_EQ(nodes.exit_code, 0) << nodes.err;
  std::set<std::string> names;
  const Struct node_listing = parse_json(nodes.out);
  for (const Value& node : node_listing.fields().at("nodes").list_value().values()) {
    const auto& f = node.struct_value().fields();
    names.insert(f.at("name").string_value());
    if (f.at("name").string_value() == "fgctl") continue;
    EXPECT_EQ(f.at("vendor").string_value(), GetParam().services) << nodes.out;
    EXPECT_FALSE(f.at("host").string_value().empty()) << nodes.out;
    EXPECT_GT(f.at("pid").number_value(), 0) << nodes.out;
    EXPECT_TRUE(f.at("alive").bool_value());
  }
  for (const char* service : {"plant_sim", "perception", "governor", "nmpc"})
    EXPECT_TRUE(names.count(service)) << nodes.out;

  // echo --json --once of every topic: one JSON object with every field of the IDL struct.
  const auto members = idl_members();
  for (const auto& c : kTopics) {
    const Result echo = fgctl(std::string("topic echo ") + c.topic + " --json --once --timeout 20" + on(domain));
    ASSERT_EQ(echo.exit_code, 0) << c.topic << ": " << echo.err;
    const Struct sample = parse_json(echo.out);
    EXPECT_EQ(sample.fields().at("topic").string_value(), c.topic);
    EXPECT_EQ(sample.fields().at("type_name").string_value(), std::string("fg::msg::") + c.type);
    ASSERT_TRUE(sample.fields().count(c.payload_field)) << echo.out;
    std::set<std::string> fields;
    for (const auto& [name, value] : sample.fields().at(c.payload_field).struct_value().fields()) fields.insert(name);
    ASSERT_FALSE(members.at(c.type).empty());
    EXPECT_EQ(fields, members.at(c.type)) << c.topic;
  }

  // hz of the plant state: 20 Hz in real time (Ts = 50 ms).
  const Result hz = fgctl("topic hz fg/plant/state --duration 5 --json" + on(domain));
  ASSERT_EQ(hz.exit_code, 0) << hz.err;
  const Struct rate = parse_json(hz.out);
  EXPECT_NEAR(rate.fields().at("rate_hz").number_value(), 20.0, 2.0) << hz.out;
  EXPECT_GT(rate.fields().at("window").number_value(), 50) << hz.out;

  // Unknown topics are usage errors that name the known ones.
  const Result unknown = fgctl("topic echo fg/no/such --once --timeout 1" + on(domain));
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("fg/plant/state"), std::string::npos) << unknown.err;
  std::filesystem::remove_all(dir);
}

// The four services started by hand (nobody publishes the mission): a target published with
// `fgctl topic pub` takes the vehicle there.
TEST_P(TopicTest, PublishedTargetMovesTheVehicle) {
  const int domain = 170 + GetParam().index;
  const std::string dir = temp_dir("pub_" + std::to_string(domain));
  const std::string scenario = std::string(FG_SOURCE_DIR) + "/tests/integration/topic/open_field.textproto";
  const std::vector<std::string> common = {"--scenario",           scenario,       "--domain",
                                           std::to_string(domain), "--dds-vendor", GetParam().services,
                                           "--log-level",          "warn"};
  std::vector<std::unique_ptr<Background>> services;
  const auto start = [&](const std::string& binary, std::vector<std::string> extra) {
    std::vector<std::string> argv = {std::string(FG_BIN_DIR) + "/" + binary};
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), extra.begin(), extra.end());
    services.push_back(std::make_unique<Background>(argv, dir + "/" + binary + ".log"));
  };
  start("fg_nmpc", {});
  start("fg_perception", {});
  start("fg_governor", {"--nmpc-deadline-ms", "15"});
  start("fg_plant_sim", {"--mode", "realtime", "--wait-for-readers", "2"});
  const auto logs = [&] {
    std::string text;
    for (const auto& s : services) text += s->log();
    return text;
  };
  ASSERT_TRUE(states_flow(domain, 60s)) << logs();
  const Result before = fgctl("topic echo fg/plant/state --json --once --timeout 5" + on(domain));
  ASSERT_EQ(before.exit_code, 0) << before.err;
  const Struct first = parse_json(before.out);
  const auto& x0 = first.fields().at("plant_state").struct_value().fields().at("x").list_value().values();
  ASSERT_GE(x0.size(), 2);
  EXPECT_LT(std::hypot(x0[0].number_value(), x0[1].number_value()), 0.05) << "not holding the origin before the target";

  const Result pub = fgctl("topic pub fg/mission/target '{r: [2, 0]}' --wait 20" + on(domain));
  ASSERT_EQ(pub.exit_code, 0) << pub.err << logs();
  EXPECT_NE(pub.out.find("published target [2, 0, 0] for uav0, seq 0"), std::string::npos) << pub.out;

  std::vector<double> distances;  // to [2, 0], one per state seen
  const auto until = std::chrono::steady_clock::now() + 40s;
  while (std::chrono::steady_clock::now() < until && (distances.empty() || distances.back() > 0.1)) {
    const Result echo = fgctl("topic echo fg/plant/state --json --once --timeout 5" + on(domain));
    if (echo.exit_code != 0) continue;
    const Struct state = parse_json(echo.out);
    const auto& x = state.fields().at("plant_state").struct_value().fields().at("x").list_value().values();
    ASSERT_GE(x.size(), 2);
    distances.push_back(std::hypot(x[0].number_value() - 2.0, x[1].number_value()));
  }
  ASSERT_FALSE(distances.empty()) << logs();
  EXPECT_LT(distances.back(), 0.1) << logs();
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Vendors, TopicTest,
                         testing::Values(Vendors{"cyclonedds", "cyclonedds", 0}, Vendors{"cyclonedds", "fastdds", 1},
                                         Vendors{"fastdds", "cyclonedds", 2}),
                         vendors_name);

}  // namespace
