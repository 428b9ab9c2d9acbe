// The parse of Cyclone DDS's "deserialization ... failed" warning, from which the Cyclone backend
// counts the samples Cyclone drops before any reader sees them.
#include "common/dds/cyclonedds/cyclone_log.h"

#include <gtest/gtest.h>

namespace fg::dds::cyclone {
namespace {

TEST(CycloneLog, ParsesTheDeserialisationWarningAsCycloneWritesIt) {
  // As printed by Cyclone DDS 0.10 in dds_malformed_test (header stripped).
  const std::string line =
      "data(application, vendor 1.16): 110816a:e3ec3307:70a19dd9:102 #1: deserialization "
      "fg/control/command/fg::msg::ControlCommand failed (for reasons unknown)";
  std::string topic, reason;
  ASSERT_TRUE(parse_deserialisation_failure(line, &topic, &reason));
  EXPECT_EQ(topic, "fg/control/command");
  EXPECT_EQ(reason, "for reasons unknown");
}

TEST(CycloneLog, OtherMessagesAreNotDrops) {
  std::string topic, reason;
  EXPECT_FALSE(parse_deserialisation_failure("config: //CycloneDDS/Domain/General: unknown element", &topic, &reason));
  EXPECT_FALSE(parse_deserialisation_failure("local: deserialization fg/x/fg::msg::X failed in topic type conversion",
                                             &topic, &reason));
  EXPECT_FALSE(parse_deserialisation_failure("data(application, vendor 1.16): deserialization nameonly failed (x)",
                                             &topic, &reason));
}

}  // namespace
}  // namespace fg::dds::cyclone
