// Every topic type crosses intact, every field compared, for each vendor and across vendors
// (Cyclone -> Fast DDS and Fast DDS -> Cyclone, two participants of different vendors in one process).
#include "tests/integration/dds/dds_test_support.h"
#include "tests/unit/dds/samples.h"

#include <gtest/gtest.h>

#include <tuple>

namespace fg::dds::testing {
namespace {

template <class T>
void expect_round_trip(const VendorPair& pair, int domain_id) {
  auto writer_side = participant(pair.writer, domain_id, "round-trip-writer");
  auto reader_side = participant(pair.reader, domain_id, "round-trip-reader");
  auto reader = reader_side->reader<T>(topic_of<T>(), QosProfile::kState);
  auto writer = writer_side->writer<T>(topic_of<T>(), QosProfile::kState);
  ASSERT_TRUE(writer->wait_for_readers(1, kMatchTimeout));
  ASSERT_TRUE(reader->wait_for_writers(1, kMatchTimeout));

  const T sent = sample<T>();
  writer->write(sent);
  T received;
  SampleInfo info;
  ASSERT_TRUE(reader->take_within(received, kSampleTimeout, &info));
  EXPECT_EQ(describe(received), describe(sent));
  EXPECT_FALSE(info.writer.empty());
  EXPECT_GT(info.source_timestamp_ns, 0);
  EXPECT_EQ(writer->status().written, 1u);
  EXPECT_EQ(reader->status().received, 1u);
  EXPECT_EQ(reader->status().rejected, 0u);
}

void round_trip(TypeId type, const VendorPair& pair, int domain_id) {
  switch (type) {
    case TypeId::kPlantState:
      return expect_round_trip<PlantState>(pair, domain_id);
    case TypeId::kControlCommand:
      return expect_round_trip<ControlCommand>(pair, domain_id);
    case TypeId::kTargetReference:
      return expect_round_trip<TargetReference>(pair, domain_id);
    case TypeId::kObstacleMap:
      return expect_round_trip<ObstacleMap>(pair, domain_id);
    case TypeId::kNmpcRequest:
      return expect_round_trip<NmpcRequest>(pair, domain_id);
    case TypeId::kNmpcSolution:
      return expect_round_trip<NmpcSolution>(pair, domain_id);
    case TypeId::kGovernorStatus:
      return expect_round_trip<GovernorStatus>(pair, domain_id);
    case TypeId::kSafetyStatus:
      return expect_round_trip<SafetyStatus>(pair, domain_id);
  }
}

constexpr int kTypeCount = 8;

class DdsRoundTrip : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(DdsRoundTrip, EveryFieldArrives) {
  const auto [pair_index, type_index] = GetParam();
  const VendorPair pair = all_vendor_pairs()[static_cast<std::size_t>(pair_index)];
  round_trip(static_cast<TypeId>(type_index), pair, domains::kRoundTrip + pair_index * kTypeCount + type_index);
}

std::string case_name(const ::testing::TestParamInfo<std::tuple<int, int>>& info) {
  const auto [pair_index, type_index] = info.param;
  std::string type = type_name(static_cast<TypeId>(type_index));
  type = type.substr(type.rfind(':') + 1);
  return pair_name(all_vendor_pairs()[static_cast<std::size_t>(pair_index)]) + "_" + type;
}

INSTANTIATE_TEST_SUITE_P(AllPairsAllTypes, DdsRoundTrip,
                         ::testing::Combine(::testing::Range(0, 4), ::testing::Range(0, kTypeCount)), case_name);

}  // namespace
}  // namespace fg::dds::testing
