// The values of the nmpc service's --inject-* flags: ranges, probabilities and the corruption kind,
// each bad one a usage error naming its flag.
#include "services/nmpc/answer_faults.h"

#include "common/cli/args.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace fg::services {
namespace {

// The usage error that parsing `text` with `parse` throws, or "" when it parses.
template <class Parse>
std::string usage_error(Parse parse, const std::string& text) {
  AnswerFaultSettings s;
  try {
    parse(text, &s);
  } catch (const cli::UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(AnswerFaultFlags, LatencyIsOneValueOrARange) {
  AnswerFaultSettings s;
  parse_latency("7", &s);
  EXPECT_EQ(s.latency_min_ms, 7.0);
  EXPECT_EQ(s.latency_max_ms, 7.0);
  parse_latency("2.5-20", &s);
  EXPECT_EQ(s.latency_min_ms, 2.5);
  EXPECT_EQ(s.latency_max_ms, 20.0);
  EXPECT_NE(usage_error(parse_latency, "20-2").find("--inject-latency-ms"), std::string::npos);
  EXPECT_NE(usage_error(parse_latency, "5-x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(usage_error(parse_latency, "").find("--inject-latency-ms"), std::string::npos);
}

TEST(AnswerFaultFlags, WindowIsARangeOrOpenEnded) {
  AnswerFaultSettings s;
  parse_window("2-3.5", &s);
  EXPECT_EQ(s.window_from_s, 2.0);
  EXPECT_EQ(s.window_to_s, 3.5);
  parse_window("4", &s);
  EXPECT_EQ(s.window_from_s, 4.0);
  EXPECT_EQ(s.window_to_s, std::numeric_limits<double>::infinity());
  EXPECT_NE(usage_error(parse_window, "3-3").find("--inject-window"), std::string::npos);  // empty: [A, A)
  EXPECT_NE(usage_error(parse_window, "3-1").find("--inject-window"), std::string::npos);
  EXPECT_NE(usage_error(parse_window, "2-3s").find("'3s' is not a number"), std::string::npos);
}

TEST(AnswerFaultFlags, ProbabilitiesAndCorruptionKinds) {
  AnswerFaultSettings s;
  parse_drop("0.25", &s);
  EXPECT_EQ(s.drop_probability, 0.25);
  parse_corruption("0.1:collide", &s);
  EXPECT_EQ(s.corrupt_probability, 0.1);
  EXPECT_EQ(s.corruption, Corruption::kCollide);
  EXPECT_NE(usage_error(parse_drop, "1.5").find("[0, 1]"), std::string::npos);
  EXPECT_NE(usage_error(parse_corruption, "0.1").find("P:nan|seq|collide"), std::string::npos);
  EXPECT_NE(usage_error(parse_corruption, "0.1:zero").find("unknown corruption 'zero'"), std::string::npos);
}

}  // namespace
}  // namespace fg::services
