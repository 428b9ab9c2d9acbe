#include "common/record/run_outputs.h"

#include <gtest/gtest.h>

namespace fg::record {
namespace {

TEST(FallbackReasonKey, CountsReasonsUnderTheirTextWithTheNumbersTakenOut) {
  EXPECT_EQ(fallback_reason_key("candidate DSM -0.012345 < 0"), "candidate DSM # < 0");
  EXPECT_EQ(fallback_reason_key("candidate DSM 1.5e-05 < 0"), "candidate DSM # < 0");
  EXPECT_EQ(fallback_reason_key("no NMPC solution within 15 ms"), "no NMPC solution within # ms");
  EXPECT_EQ(fallback_reason_key("solution rejected: it answers request 1203, not yet made"),
            "solution rejected: it answers request #, not yet made");
  EXPECT_EQ(fallback_reason_key("the NMPC service went away (liveliness lost)"),
            "the NMPC service went away (liveliness lost)");
  EXPECT_EQ(fallback_reason_key("candidate DSM -0.3 < 0"), fallback_reason_key("candidate DSM 0.7 < 0"));
}

}  // namespace
}  // namespace fg::record
