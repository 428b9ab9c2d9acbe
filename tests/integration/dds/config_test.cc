// Vendor configuration files: the deploy/dds loopback files work; a missing file or one the vendor
// refuses is a DdsError naming the file and the vendor's complaint; neither the built-in default nor
// the deploy/dds loopback file joins a multicast group. Also: a reader bound to one vehicle rejects
// and counts samples of another.
#include "common/dds/config_file.h"
#include "tests/integration/dds/dds_test_support.h"
#include "tests/unit/dds/samples.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace fg::dds::testing {
namespace {

std::string deploy_file(Vendor vendor) {
  return std::string(FG_SOURCE_DIR) + "/deploy/dds/" + vendor_name(vendor) + "-loopback.xml";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string vendor_case_name(const ::testing::TestParamInfo<Vendor>& param) { return vendor_name(param.param); }

class DdsConfig : public ::testing::TestWithParam<Vendor> {};

// Two participants of `config` find each other: a latched sample written by one reaches the other.
void expect_two_participants_exchange_a_sample(const ParticipantConfig& config) {
  auto first = Participant::create(config);
  auto second = Participant::create(config);
  auto reader = second->reader<TargetReference>(topics::kTarget, QosProfile::kLatched);
  auto writer = first->writer<TargetReference>(topics::kTarget, QosProfile::kLatched);
  writer->write(sample<TargetReference>());
  TargetReference got;
  ASSERT_TRUE(reader->take_within(got, kSampleTimeout))
      << "the participants of " << config.config_file << " did not meet";
  EXPECT_EQ(describe(got), describe(sample<TargetReference>()));
}

TEST_P(DdsConfig, LoopbackFileOfDeployWorks) {
  const Vendor vendor = GetParam();
  ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domains::kConfigErrors + static_cast<int>(vendor);
  config.config_file = deploy_file(vendor);
  expect_two_participants_exchange_a_sample(config);
}

// The IPv4 multicast groups joined on each interface of this network namespace (/proc/net/igmp:
// "<index> <device> : ..." lines, each followed by its groups in hexadecimal, host byte order).
std::map<std::string, std::set<std::string>> multicast_groups() {
  std::ifstream igmp("/proc/net/igmp");
  std::map<std::string, std::set<std::string>> groups;
  std::string line, device;
  std::getline(igmp, line);  // header
  while (std::getline(igmp, line)) {
    std::istringstream fields(line);
    std::string first;
    fields >> first;
    if (line.empty() || first.empty()) continue;
    if (line[0] != '\t' && line[0] != ' ') {
      fields >> device;
      groups[device];
    } else {
      groups[device].insert(first);
    }
  }
  return groups;
}

// Network safety: a participant with a reader and a writer, on the built-in default or on the deploy
// file, joins no multicast group (only lo's all-hosts group 224.0.0.1, which the kernel holds, stays).
// Fast DDS without explicit unicast locators joins 239.255.0.1 on lo; this is what catches it.
TEST_P(DdsConfig, JoinsNoMulticastGroup) {
  const Vendor vendor = GetParam();
  const auto before = multicast_groups();
  if (before.size() != 1 || !before.count("lo")) GTEST_SKIP() << "not in a private network namespace (netns_run.sh)";
  for (const bool from_file : {false, true}) {
    ParticipantConfig config;
    config.vendor = vendor;
    config.domain_id = domains::kMulticast + 2 * static_cast<int>(vendor) + (from_file ? 1 : 0);
    if (from_file) config.config_file = deploy_file(vendor);
    auto side = Participant::create(config);
    auto reader = side->reader<TargetReference>(topics::kTarget, QosProfile::kLatched);
    auto writer = side->writer<TargetReference>(topics::kTarget, QosProfile::kLatched);
    ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout));
    writer->write(sample<TargetReference>());
    TargetReference got;
    ASSERT_TRUE(reader->take_within(got, kSampleTimeout));
    const auto groups = multicast_groups();
    for (const auto& [device, joined] : groups)
      for (const auto& group : joined)
        EXPECT_EQ(group, "010000E0") << vendor_name(vendor) << (from_file ? " with " + config.config_file : " built-in")
                                     << ": multicast group " << group << " joined on " << device;
  }
}

TEST_P(DdsConfig, MissingFileIsNamed) {
  ParticipantConfig config;
  config.vendor = GetParam();
  config.domain_id = domains::kConfigErrors + 2 + static_cast<int>(GetParam());
  config.config_file = "/nonexistent/fg-dds-config.xml";
  try {
    Participant::create(config);
    FAIL() << "no error for a missing config file";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(config.config_file), std::string::npos) << e.what();
  }
}

TEST_P(DdsConfig, RefusedFileIsNamedWithTheComplaint) {
  const Vendor vendor = GetParam();
  const std::string text = vendor == Vendor::kCycloneDds
                               ? "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><General>"
                                 "<AllowMulticast>false</AllowMulticast><NoSuchSetting>1</NoSuchSetting></General>"
                                 "<Discovery><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
                                 "</Domain></CycloneDDS>"
                               : "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
                                 "<participant profile_name=\"p\" is_default_profile=\"true\"><rtps>"
                                 "<useBuiltinTransports>false</useBuiltinTransports><builtin><initialPeersList>"
                                 "<locator><udpv4><address>127.0.0.1</address></udpv4></locator></initialPeersList>"
                                 "</builtin><NoSuchSetting>1</NoSuchSetting></rtps></participant></profiles></dds>";
  ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domains::kConfigErrors + 4 + static_cast<int>(vendor);
  config.config_file = write_temp(std::string("refused-") + vendor_name(vendor) + ".xml", text);
  try {
    Participant::create(config);
    FAIL() << "no error for a config file the vendor refuses";
  } catch (const DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(config.config_file), std::string::npos) << what;
    EXPECT_EQ(dynamic_cast<const ConfigFileError*>(&e), nullptr)
        << "the vendor, not check_config_file, refuses: " << what;
    if (vendor == Vendor::kCycloneDds) {
      EXPECT_NE(what.find("NoSuchSetting"), std::string::npos) << what;
    }
  }
}

// Peers given by host name, as the compose files give them: one that resolves is used, one that
// does not (a container not up yet, or gone) is left out and the participant starts; Fast DDS, which
// would refuse the whole file, gets the file with that peer left out, and refuses one whose peers
// all fail to resolve (it would discover by multicast without them).
std::string with_peers(Vendor vendor, const std::vector<std::string>& peers) {
  std::ifstream in(deploy_file(vendor));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  std::string list;
  for (const auto& peer : peers)
    list += vendor == Vendor::kCycloneDds ? "<Peer address=\"" + peer + "\"/>"
                                          : "<locator><udpv4><address>" + peer + "</address></udpv4></locator>";
  const std::string open = vendor == Vendor::kCycloneDds ? "<Peers>" : "<initialPeersList>";
  const std::string close = vendor == Vendor::kCycloneDds ? "</Peers>" : "</initialPeersList>";
  const std::size_t begin = xml.find(open), end = xml.find(close);
  EXPECT_NE(begin, std::string::npos);
  EXPECT_NE(end, std::string::npos);
  return xml.substr(0, begin + open.size()) + list + xml.substr(end);
}

TEST_P(DdsConfig, APeerNameThatDoesNotResolveIsLeftOut) {
  const Vendor vendor = GetParam();
  ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domains::kPeerNames + static_cast<int>(vendor);
  config.config_file = write_temp(std::string("late-peer-") + vendor_name(vendor) + ".xml",
                                  with_peers(vendor, {"fg-peer-not-up.invalid", "localhost"}));
  expect_two_participants_exchange_a_sample(config);
}

TEST(DdsConfigFastDds, NoPeerThatResolvesIsAnError) {
  ParticipantConfig config;
  config.vendor = Vendor::kFastDds;
  config.domain_id = domains::kPeerNames + 2;
  config.config_file = write_temp("no-peer-fastdds.xml", with_peers(Vendor::kFastDds, {"fg-peer-not-up.invalid"}));
  try {
    Participant::create(config);
    FAIL() << "no error for a file whose every peer fails to resolve";
  } catch (const DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(config.config_file), std::string::npos) << what;
    EXPECT_NE(what.find("none of its 1 initial peers resolves"), std::string::npos) << what;
  }
}

TEST_P(DdsConfig, ReaderOfOneVehicleRejectsAnother) {
  const Vendor vendor = GetParam();
  const int domain_id = domains::kReaderFilter + static_cast<int>(vendor);
  auto writer_side = participant(vendor, domain_id, "filter-writer");
  auto reader_side = participant(vendor, domain_id, "filter-reader");
  ReaderOptions only_mine;
  only_mine.vehicle_id = "quad-mine";
  auto reader = reader_side->reader<SafetyStatus>(topics::kSafety, QosProfile::kReliableLog, {}, only_mine);
  auto writer = writer_side->writer<SafetyStatus>(topics::kSafety, QosProfile::kReliableLog);
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout));
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout));
  SafetyStatus other = sample<SafetyStatus>();
  SafetyStatus mine = other;
  mine.vehicle_id = "quad-mine";
  writer->write(other);
  writer->write(mine);
  SafetyStatus got;
  ASSERT_TRUE(reader->take_within(got, kSampleTimeout));
  EXPECT_EQ(got.vehicle_id, "quad-mine");
  const ReaderStatus status = reader->status();
  EXPECT_EQ(status.rejected, 1u);
  EXPECT_NE(status.last_rejection.find("vehicle_id"), std::string::npos) << status.last_rejection;
}

TEST_P(DdsConfig, WriterRefusesAnInvalidSample) {
  const Vendor vendor = GetParam();
  auto side = participant(vendor, domains::kReaderFilter + 2 + static_cast<int>(vendor), "invalid-writer");
  auto writer = side->writer<ControlCommand>(topics::kControlCommand, QosProfile::kCommand);
  ControlCommand bad = sample<ControlCommand>();
  bad.u[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(writer->write(bad), DdsError);
  EXPECT_EQ(writer->status().written, 0u);
}

INSTANTIATE_TEST_SUITE_P(BothVendors, DdsConfig, ::testing::Values(Vendor::kCycloneDds, Vendor::kFastDds),
                         vendor_case_name);

}  // namespace
}  // namespace fg::dds::testing
