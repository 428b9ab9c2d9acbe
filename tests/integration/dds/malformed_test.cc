// Malformed samples sent over the wire (by dds_raw_writer, another process, through an unchecked
// twin type) never reach the application: the reader drops and counts them, and the valid sample
// written after each one still arrives; each is counted in ReaderStatus::rejected with its reason.
// Cyclone DDS itself refuses an out-of-range enum or an oversize bounded sequence while
// deserialising, before any reader sees it; the backend counts those from Cyclone's log
// (cyclone_log.h), with Cyclone's reason rather than the field's name.
#include "tests/integration/dds/dds_test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <string>
#include <thread>
#include <tuple>

namespace fg::dds::testing {
namespace {

const char* const kMalformations[] = {"nan", "enum", "oversize"};

// The raw writer process; joined (it exits by itself) or killed when the test ends.
class RawWriter {
 public:
  RawWriter(int domain_id, const char* malformation) {
    const std::string domain = std::to_string(domain_id);
    pid_ = fork();
    if (pid_ == 0) {
      execl(FG_DDS_RAW_WRITER, FG_DDS_RAW_WRITER, domain.c_str(), malformation, static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~RawWriter() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  bool started() const { return pid_ > 0; }
  int join() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

class DdsMalformed : public ::testing::TestWithParam<std::tuple<Vendor, int>> {};

TEST_P(DdsMalformed, RejectedCountedAndTheNextValidSampleArrives) {
  const auto [vendor, kind_index] = GetParam();
  const std::string kind = kMalformations[kind_index];
  const int domain_id = domains::kMalformed + static_cast<int>(vendor) * 3 + kind_index;
  auto side = participant(vendor, domain_id, "malformed-reader");
  auto reader = side->reader<ControlCommand>(topics::kControlCommand, QosProfile::kReliableLog);

  RawWriter raw(domain_id, kind.c_str());
  ASSERT_TRUE(raw.started());
  ControlCommand got;
  ASSERT_TRUE(reader->take_within(got, kMatchTimeout + kSampleTimeout)) << "the valid sample never arrived";
  EXPECT_EQ(got.seq, 2) << "the malformed sample (seq 1) was handed out";
  EXPECT_FALSE(reader->take(got)) << "an extra sample was handed out";
  EXPECT_EQ(raw.join(), 0);

  const ReaderStatus status = reader->status();
  EXPECT_EQ(status.received, 1u);
  EXPECT_EQ(status.rejected, 1u);
  const bool vendor_refuses_on_deserialise = vendor == Vendor::kCycloneDds && kind != "nan";
  const std::string named = vendor_refuses_on_deserialise ? "dropped by Cyclone DDS while deserialising"
                            : kind == "nan"               ? "v[1]"
                            : kind == "enum"              ? "source"
                                                          : "u";
  EXPECT_NE(status.last_rejection.find(named), std::string::npos) << status.last_rejection;
  EXPECT_NE(status.last_rejection.find(topics::kControlCommand), std::string::npos) << status.last_rejection;
}

std::string case_name(const ::testing::TestParamInfo<std::tuple<Vendor, int>>& info) {
  return std::string(vendor_name(std::get<0>(info.param))) + "_reader_" + kMalformations[std::get<1>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(BothReaders, DdsMalformed,
                         ::testing::Combine(::testing::Values(Vendor::kCycloneDds, Vendor::kFastDds),
                                            ::testing::Range(0, 3)),
                         case_name);

}  // namespace
}  // namespace fg::dds::testing
