#pragma once
// Shared pieces of the DDS integration tests: vendor pairs, participants, the domain id of every
// test (all distinct, so tests never meet even outside a private network namespace), and bounds.
#include "common/dds/participant.h"

#include <chrono>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace fg::dds {
// gtest prints vendors by name.
inline void PrintTo(Vendor vendor, std::ostream* out) { *out << vendor_name(vendor); }
}  // namespace fg::dds

namespace fg::dds::testing {

// Upper bounds for discovery and delivery; tests stop at them, they never measure against them.
inline constexpr std::chrono::seconds kMatchTimeout(15);
inline constexpr std::chrono::seconds kSampleTimeout(10);

// The first domain id of each test family; a family uses kFamily + its case index.
namespace domains {
inline constexpr int kRoundTrip = 10;      // 4 pairs x 8 types: 10..41
inline constexpr int kDataAvailable = 42;  // 4 pairs: 42..45
inline constexpr int kUnwatched = 46;      // 4 pairs: 46..49
inline constexpr int kLateJoiner = 50;     // 4 pairs
inline constexpr int kAcknowledged = 54;   // 4 pairs
inline constexpr int kFrozenReader = 64;   // 4 pairs
inline constexpr int kLargeMap = 60;       // 4 pairs
inline constexpr int kKilledWriter = 70;   // 4 pairs
inline constexpr int kMalformed = 80;      // 2 reader vendors x kinds of malformation: 80..99
inline constexpr int kWireNames = 100;     // 2 vendors
inline constexpr int kReaderFilter = 110;  // 2 vendors
inline constexpr int kConfigErrors = 120;  // 2 vendors x 3 cases: 120..125
inline constexpr int kMulticast = 126;     // 2 vendors x 2 configurations: 126..129
inline constexpr int kDiscovery = 175;     // 4 pairs: 175..178
inline constexpr int kSecurity = 130;      // 4 pairs: 130..133
inline constexpr int kPeerNames = 134;     // 2 vendors + 1: 134..136
}  // namespace domains

struct VendorPair {
  Vendor writer;
  Vendor reader;
};

inline std::vector<VendorPair> all_vendor_pairs() {
  return {{Vendor::kCycloneDds, Vendor::kCycloneDds},
          {Vendor::kFastDds, Vendor::kFastDds},
          {Vendor::kCycloneDds, Vendor::kFastDds},
          {Vendor::kFastDds, Vendor::kCycloneDds}};
}

inline std::string pair_name(const VendorPair& pair) {
  return std::string(vendor_name(pair.writer)) + "_to_" + vendor_name(pair.reader);
}

inline std::unique_ptr<Participant> participant(Vendor vendor, int domain_id, const std::string& name,
                                                std::uint64_t run_id = 0, std::int64_t domain_claim_ns = 0) {
  ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domain_id;
  config.name = name;
  config.run_id = run_id;
  config.domain_claim_ns = domain_claim_ns;
  return Participant::create(config);
}

}  // namespace fg::dds::testing
