// Vendor choice (flag, FG_DDS_VENDOR, default), names, QoS table and participant errors.
#include "common/dds/participant.h"
#include "common/dds/qos.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace fg::dds {
namespace {

TEST(DdsNames, VendorRoundTrip) {
  for (const Vendor v : {Vendor::kCycloneDds, Vendor::kFastDds}) EXPECT_EQ(parse_vendor(vendor_name(v)), v);
  EXPECT_FALSE(parse_vendor("opendds").has_value());
}

TEST(DdsNames, ResolveVendorFlagThenEnvironmentThenDefault) {
  unsetenv("FG_DDS_VENDOR");
  EXPECT_EQ(resolve_vendor(""), Vendor::kCycloneDds);
  setenv("FG_DDS_VENDOR", "fastdds", 1);
  EXPECT_EQ(resolve_vendor(""), Vendor::kFastDds);
  EXPECT_EQ(resolve_vendor("cyclonedds"), Vendor::kCycloneDds);
  setenv("FG_DDS_VENDOR", "rti", 1);
  try {
    resolve_vendor("");
    FAIL() << "no error for FG_DDS_VENDOR=rti";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("'rti' (from FG_DDS_VENDOR)"), std::string::npos) << e.what();
  }
  unsetenv("FG_DDS_VENDOR");
  EXPECT_THROW(resolve_vendor("connext"), DdsError);
}

TEST(DdsNames, TypeNamesAreTheIdlOnes) {
  EXPECT_STREQ(type_name(TypeId::kPlantState), "fg::msg::PlantState");
  EXPECT_STREQ(type_name(TypeId::kSafetyStatus), "fg::msg::SafetyStatus");
  EXPECT_STREQ(qos_profile_name(QosProfile::kLatched), "latched");
}

TEST(DdsQos, ProfilesAndOverrides) {
  const QosPolicy latched = resolve_qos(QosProfile::kLatched, {});
  EXPECT_EQ(latched.reliability, Reliability::kReliable);
  EXPECT_EQ(latched.durability, Durability::kTransientLocal);
  EXPECT_EQ(latched.history_depth, 1);
  EXPECT_FALSE(latched.deadline.has_value());
  EXPECT_EQ(resolve_qos(QosProfile::kStatus, {}).reliability, Reliability::kBestEffort);
  EXPECT_EQ(resolve_qos(QosProfile::kCommand, {}).deadline, std::chrono::milliseconds(75));
  EXPECT_EQ(resolve_qos(QosProfile::kRequestReply, {}).liveliness_lease, std::chrono::milliseconds(500));
  const QosPolicy log = resolve_qos(QosProfile::kReliableLog, {});
  EXPECT_EQ(log.history_depth, 64);
  EXPECT_EQ(log.max_samples_per_instance, 64);
  QosOptions options;
  options.deadline = std::chrono::milliseconds(20);
  options.history_depth = 5;
  const QosPolicy state = resolve_qos(QosProfile::kState, options);
  EXPECT_EQ(state.deadline, std::chrono::milliseconds(20));
  EXPECT_EQ(state.history_depth, 5);
  options.history_depth = 0;
  EXPECT_THROW(resolve_qos(QosProfile::kState, options), DdsError);
  options.history_depth.reset();
  options.liveliness_lease = std::chrono::nanoseconds(0);
  EXPECT_THROW(resolve_qos(QosProfile::kState, options), DdsError);
}

TEST(DdsQos, AnUnwatchedReaderRequestsNeitherDeadlineNorLease) {
  QosOptions unwatched;
  unwatched.unwatched = true;
  const QosPolicy command = resolve_qos(QosProfile::kCommand, unwatched);
  EXPECT_FALSE(command.deadline.has_value());
  EXPECT_EQ(command.reliability, Reliability::kReliable);
  EXPECT_FALSE(resolve_qos(QosProfile::kRequestReply, unwatched).liveliness_lease.has_value());
  unwatched.deadline = std::chrono::milliseconds(20);
  EXPECT_THROW(resolve_qos(QosProfile::kCommand, unwatched), DdsError);
}

TEST(DdsParticipant, DomainOutOfRange) {
  ParticipantConfig config;
  config.domain_id = 233;
  EXPECT_THROW(Participant::create(config), DdsError);
}

}  // namespace
}  // namespace fg::dds
