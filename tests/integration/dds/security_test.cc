// DDS Security with the vendors' builtin plugins and a keystore of keystore.h, one participant per
// process as the services run (a vendor keeps one security configuration per domain and process,
// and Fast DDS's intra-process delivery bypasses it). The plant's identity here; in other processes
// (dds_probe) the governor's, a stranger without credentials writing commands, one reading them,
// and the inspector, which may read everything and write nothing. Per vendor, the stranger of
// either vendor: the governor's commands reach the plant, the stranger's never, the stranger reads
// none, the inspector cannot create a writer. Secure interop across the two vendors fails in
// Debian's versions (docs/SECURITY.md) and is not claimed.
#include "common/dds/config_file.h"
#include "common/dds/keystore.h"
#include "tests/integration/dds/dds_test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>

namespace fg::dds::testing {
namespace {

const std::string& keystore() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "security_test_keystore_" + std::to_string(::getpid());
    create_keystore(d);
    for (const auto& name : {"governor", "plant_sim", "inspector"}) create_identity(d, name, system_grants(name));
    return d;
  }();
  return dir;
}

// dds_probe ARGS in the background, its output into a file; output() waits for it to end.
class Probe {
 public:
  explicit Probe(const std::string& args)
      : log_(::testing::TempDir() + "security_probe_" + std::to_string(++count_) + "_" + std::to_string(::getpid())) {
    const std::string command = std::string(FG_DDS_PROBE) + " " + args + " > " + log_ + " 2>&1";
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Probe() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    std::filesystem::remove(log_);
  }
  Probe(const Probe&) = delete;
  Probe& operator=(const Probe&) = delete;
  // Waits for the probe to end (it stops by itself after --seconds); its exit code and output.
  std::pair<int, std::string> finish() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    std::FILE* f = std::fopen(log_.c_str(), "r");
    std::string text;
    char buffer[4096];
    while (f && std::fgets(buffer, sizeof buffer, f)) text += buffer;
    if (f) std::fclose(f);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
  }

 private:
  static inline int count_ = 0;
  std::string log_;
  pid_t pid_ = -1;
};

using Case = std::tuple<Vendor, Vendor>;  // the system's vendor, the stranger's
std::string case_name(const ::testing::TestParamInfo<Case>& p) {
  return std::string(vendor_name(std::get<0>(p.param))) + "_stranger_" + vendor_name(std::get<1>(p.param));
}

class DdsSecurity : public ::testing::TestWithParam<Case> {};

TEST_P(DdsSecurity, OnlyTheGovernorsIdentityCommandsThePlant) {
  const auto [vendor, stranger_vendor] = GetParam();
  const int domain = domains::kSecurity;
  ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domain;
  config.name = "plant_sim";
  config.security = identity_files(keystore(), "plant_sim");
  auto plant = Participant::create(config);
  auto commands = plant->reader<ControlCommand>(topics::kControlCommand, QosProfile::kCommand);

  // The probes offer the command profile's deadline (75 ms) and an infinite-enough lease.
  const std::string common =
      " --domain " + std::to_string(domain) + " --seconds 6 --period-ms 50 --deadline-ms 75 --lease-ms 100000";
  const std::string secure = " --keystore " + keystore();
  Probe governor("--vendor " + std::string(vendor_name(vendor)) + common + secure +
                 " --identity governor --command-vehicle governor");
  Probe stranger("--vendor " + std::string(vendor_name(stranger_vendor)) + common + " --command-vehicle stranger");
  Probe eavesdropper("--vendor " + std::string(vendor_name(stranger_vendor)) + common +
                     " --topics command-reader --vehicle governor");
  Probe inspector("--vendor " + std::string(vendor_name(vendor)) + common + secure + " --identity inspector");

  int from_governor = 0, from_stranger = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(7);
  ControlCommand got;
  while (std::chrono::steady_clock::now() < until)
    if (commands->take_within(got, std::chrono::milliseconds(100)))
      ++(got.vehicle_id == "governor" ? from_governor : from_stranger);
  EXPECT_GT(from_governor, 20) << "the governor's secure commands did not reach the plant";
  EXPECT_EQ(from_stranger, 0) << "commands without credentials reached the plant";
  EXPECT_EQ(governor.finish().first, 0);
  EXPECT_EQ(stranger.finish().first, 0);
  const auto [read_code, read] = eavesdropper.finish();
  EXPECT_EQ(read_code, 0) << read;
  EXPECT_NE(read.find("dds_probe: read 0 commands"), std::string::npos) << read;
  const auto [inspector_code, inspector_output] = inspector.finish();
  EXPECT_EQ(inspector_code, 1) << "the inspector's permissions grant no publication\n" << inspector_output;
  EXPECT_NE(inspector_output.find("fg/control/command"), std::string::npos) << inspector_output;
}

TEST(DdsSecurityFiles, AMissingIdentityIsNamed) {
  try {
    identity_files(keystore(), "nobody");
    FAIL() << "no error";
  } catch (const ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find("identity 'nobody' lacks"), std::string::npos) << e.what();
  }
}

// A keystore whose permissions were made under other grants (an older fgnmpc's) gets today's,
// signed again, keeping the identity's key and certificate; one already current is left as it is.
TEST(DdsSecurityFiles, AnIdentityMadeUnderOtherGrantsIsSignedAgain) {
  namespace fs = std::filesystem;
  const std::string d = ::testing::TempDir() + "security_test_regrant_" + std::to_string(::getpid());
  create_keystore(d);
  create_identity(d, "governor", system_grants("governor"));
  const fs::path id = fs::path(d) / "identities" / "governor";
  const auto read = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const std::string permissions = read(id / "permissions.xml"), signed_now = read(id / "permissions.p7s");
  const std::string certificate = read(id / "cert.pem");
  create_identity(d, "governor", system_grants("governor"));
  EXPECT_EQ(read(id / "permissions.p7s"), signed_now) << "a current identity is not signed again";
  std::ofstream(id / "permissions.xml") << "<permissions of other grants/>";
  create_identity(d, "governor", system_grants("governor"));
  EXPECT_EQ(read(id / "permissions.xml"), permissions);
  EXPECT_NE(read(id / "permissions.p7s"), signed_now) << "signed again";
  EXPECT_NE(read(id / "permissions.p7s").find("fg/control/command"), std::string::npos);
  EXPECT_EQ(read(id / "cert.pem"), certificate) << "the identity's certificate stays";
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(BothVendors, DdsSecurity,
                         ::testing::Values(Case{Vendor::kCycloneDds, Vendor::kCycloneDds},
                                           Case{Vendor::kCycloneDds, Vendor::kFastDds},
                                           Case{Vendor::kFastDds, Vendor::kFastDds},
                                           Case{Vendor::kFastDds, Vendor::kCycloneDds}),
                         case_name);

}  // namespace
}  // namespace fg::dds::testing
