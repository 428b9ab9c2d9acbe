// Discovery through the vendor-neutral API (Participant::discovered_participants/_endpoints): the
// observer sees the other participant's name, vendor, host, process and endpoints, across vendors,
// and never its own; a participant that leaves takes its endpoints from the list.
#include "dds_test_support.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <ostream>
#include <thread>

namespace fg::dds::testing {
namespace {

using namespace std::chrono_literals;

struct DiscoveryCase {
  Vendor observed;  // the participant with endpoints
  Vendor observer;  // the one asking discovery
  int index;
};

void PrintTo(const DiscoveryCase& c, std::ostream* out) {
  *out << vendor_name(c.observed) << " seen by " << vendor_name(c.observer);
}

class DiscoveryTest : public ::testing::TestWithParam<DiscoveryCase> {};

const DiscoveredEndpoint* find_endpoint(const std::vector<DiscoveredEndpoint>& endpoints, const std::string& topic,
                                        bool is_writer) {
  const auto it = std::find_if(endpoints.begin(), endpoints.end(),
                               [&](const auto& e) { return e.topic == topic && e.is_writer == is_writer; });
  return it == endpoints.end() ? nullptr : &*it;
}

TEST_P(DiscoveryTest, SeesTheOtherParticipantAndItsEndpoints) {
  const DiscoveryCase c = GetParam();
  const int domain = domains::kDiscovery + c.index;
  auto observed = participant(c.observed, domain, "observed", 0x5eed, 1234567890123LL);
  auto observer = participant(c.observer, domain, "observer");
  auto own_reader = observer->reader<PlantState>(topics::kPlantState, QosProfile::kState);
  auto state_writer = observed->writer<PlantState>(topics::kPlantState, QosProfile::kState);
  auto target_reader = observed->reader<TargetReference>(topics::kTarget, QosProfile::kLatched);
  ASSERT_TRUE(own_reader->wait_for_writers(1, kMatchTimeout));

  // Discovery of the endpoints may lag the match a little; poll up to the bound.
  std::vector<DiscoveredEndpoint> endpoints;
  const auto until = std::chrono::steady_clock::now() + kMatchTimeout;
  while (std::chrono::steady_clock::now() < until) {
    endpoints = observer->discovered_endpoints(0s);
    if (find_endpoint(endpoints, topics::kPlantState, true) && find_endpoint(endpoints, topics::kTarget, false)) break;
    std::this_thread::sleep_for(50ms);
  }
  const DiscoveredEndpoint* writer = find_endpoint(endpoints, topics::kPlantState, true);
  const DiscoveredEndpoint* reader = find_endpoint(endpoints, topics::kTarget, false);
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(reader, nullptr);
  EXPECT_EQ(writer->type_name, "fg::msg::PlantState");
  EXPECT_EQ(reader->type_name, "fg::msg::TargetReference");
  EXPECT_EQ(writer->vendor, vendor_name(c.observed));
  EXPECT_EQ(writer->participant_name, "observed");
  EXPECT_EQ(writer->guid.size(), 32u);
  EXPECT_EQ(writer->guid.substr(0, 24), writer->participant_guid_prefix);
  EXPECT_EQ(find_endpoint(endpoints, topics::kPlantState, false), nullptr) << "the observer's own reader is listed";

  const auto participants = observer->discovered_participants(0s);
  ASSERT_EQ(participants.size(), 1u) << "only the other participant, never the observer itself";
  EXPECT_EQ(participants[0].name, "observed");
  EXPECT_EQ(participants[0].vendor, vendor_name(c.observed));
  EXPECT_EQ(participants[0].guid_prefix, writer->participant_guid_prefix);
  ASSERT_TRUE(participants[0].identity.has_value());
  EXPECT_EQ(participants[0].identity->process_id, static_cast<int>(::getpid()));
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  EXPECT_EQ(participants[0].identity->host, host);
  EXPECT_EQ(participants[0].identity->run_id, 0x5eedu);
  EXPECT_EQ(participants[0].identity->domain_claim_ns, 1234567890123LL);

  // A participant that leaves takes its endpoints from the list.
  state_writer.reset();
  target_reader.reset();
  observed.reset();
  bool gone = false;
  const auto removal_until = std::chrono::steady_clock::now() + kMatchTimeout;
  while (!gone && std::chrono::steady_clock::now() < removal_until) {
    gone = observer->discovered_participants(0s).empty() && observer->discovered_endpoints(0s).empty();
    if (!gone) std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(gone) << "a participant that left stays listed";
}

TEST(DiscoveryIdentity, ParsesWhatItWrites) {
  ParticipantConfig config;
  config.run_id = 0xfedcba9876543210ULL;
  config.domain_claim_ns = 42;
  const auto parsed = parse_identity(encode_identity(own_identity(config)));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->process_id, static_cast<int>(::getpid()));
  EXPECT_EQ(parsed->run_id, 0xfedcba9876543210ULL);
  EXPECT_EQ(parsed->domain_claim_ns, 42);
  EXPECT_FALSE(parse_identity("something else"));
  EXPECT_FALSE(parse_identity("fgnmpc host=a pid=x run=0 claim=0"));
  EXPECT_FALSE(parse_identity("fgnmpc host=a pid=1 run=xyz claim=0"));
  EXPECT_FALSE(parse_identity("fgnmpc host=a pid=1 run=00000000000000001 claim=0")) << "17 hex digits";
  EXPECT_FALSE(parse_identity("fgnmpc host=a pid=1"));
  EXPECT_EQ(parse_run_id("00ff").value_or(0), 0xffu);
  EXPECT_FALSE(parse_run_id(""));
  EXPECT_FALSE(parse_run_id("-1"));
  EXPECT_EQ(run_id_text(0xab), "00000000000000ab");
  EXPECT_EQ(rtps_vendor_name(0x01, 0x10), "cyclonedds");
  EXPECT_EQ(rtps_vendor_name(0x01, 0x0f), "fastdds");
  EXPECT_EQ(rtps_vendor_name(0x01, 0x01), "vendor 0x0101");
}

std::string case_name(const ::testing::TestParamInfo<DiscoveryCase>& info) {
  return std::string(vendor_name(info.param.observed)) + "_seen_by_" + vendor_name(info.param.observer);
}

INSTANTIATE_TEST_SUITE_P(Pairs, DiscoveryTest,
                         ::testing::Values(DiscoveryCase{Vendor::kCycloneDds, Vendor::kCycloneDds, 0},
                                           DiscoveryCase{Vendor::kFastDds, Vendor::kFastDds, 1},
                                           DiscoveryCase{Vendor::kCycloneDds, Vendor::kFastDds, 2},
                                           DiscoveryCase{Vendor::kFastDds, Vendor::kCycloneDds, 3}),
                         case_name);

}  // namespace
}  // namespace fg::dds::testing
