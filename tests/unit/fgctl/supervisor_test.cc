// fgctl run's supervision books: which exits restart, after which backoff, up to which limit, and
// the events summary.json lists.
#include "services/fgctl/supervisor.h"

#include <gtest/gtest.h>

namespace fg::fgctl {
namespace {

using namespace std::chrono_literals;
using Clock = Supervisor::Clock;

TEST(Supervisor, DescribesSignalsAndExitCodes) {
  EXPECT_EQ(Supervisor::describe_exit(128 + 9), "killed by signal 9 (SIGKILL)");
  EXPECT_EQ(Supervisor::describe_exit(128 + 11), "killed by signal 11 (SIGSEGV)");
  EXPECT_EQ(Supervisor::describe_exit(1), "exited with code 1");
}

TEST(Supervisor, RestartsAfterABackoffThatDoublesUpToItsCap) {
  Supervisor s(RestartPolicy{});
  const Clock::time_point t0 = Clock::now();
  Clock::time_point now = t0;
  const std::chrono::milliseconds expected[] = {200ms, 400ms, 800ms, 1600ms, 3200ms};
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(s.exited("nmpc", 137, 1.0 + i, now)) << "restart " << i + 1;
    EXPECT_TRUE(s.waiting("nmpc"));
    EXPECT_TRUE(s.due(now + expected[i] - 1ms).empty()) << "restart " << i + 1 << " due before its backoff";
    ASSERT_EQ(s.due(now + expected[i]), std::vector<std::string>{"nmpc"});
    now += expected[i];
    s.restarted("nmpc", 1.5 + i);
    EXPECT_FALSE(s.waiting("nmpc"));
  }
  EXPECT_FALSE(s.exited("nmpc", 137, 9.0, now)) << "a sixth restart past the limit of 5";
  ASSERT_EQ(s.events().size(), 6u);
  EXPECT_EQ(s.events()[0].restarted_at_s.value_or(-1.0), 1.5);
  EXPECT_FALSE(s.events()[5].restarted_at_s.has_value());
}

TEST(Supervisor, KeepsEachServicesCountAndEventsApart) {
  Supervisor s(RestartPolicy{});
  const Clock::time_point now = Clock::now();
  ASSERT_TRUE(s.exited("governor", 139, 2.0, now));
  ASSERT_TRUE(s.exited("perception", 1, 2.5, now));
  const auto due = s.due(now + 200ms);
  EXPECT_EQ(due.size(), 2u);
  s.restarted("perception", 2.7);
  ASSERT_EQ(s.events().size(), 2u);
  EXPECT_EQ(s.events()[0].service, "governor");
  EXPECT_EQ(s.events()[0].exit, "killed by signal 11 (SIGSEGV)");
  EXPECT_FALSE(s.events()[0].restarted_at_s.has_value()) << "the governor was not started again yet";
  EXPECT_EQ(s.events()[1].restarted_at_s.value_or(-1.0), 2.7);
}

TEST(Supervisor, RestartNoRecordsTheExitAndRestartsNothing) {
  RestartPolicy no;
  no.on_failure = false;
  Supervisor s(no);
  EXPECT_FALSE(s.exited("nmpc", 137, 3.0, Clock::now()));
  EXPECT_FALSE(s.waiting("nmpc"));
  ASSERT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.events()[0].at_s, 3.0);
}

}  // namespace
}  // namespace fg::fgctl
