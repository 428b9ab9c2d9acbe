// read_cpu_use: a process's CPU time and context switches, from /proc.
#include "services/fgctl/process.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <chrono>
#include <thread>

namespace fg::fgctl {
namespace {

TEST(ReadCpuUse, CountsTheCpuTimeAndTheContextSwitchesOfThisProcess) {
  const auto before = read_cpu_use(getpid());
  ASSERT_TRUE(before.has_value());
  volatile double sink = 0.0;
  for (int i = 0; i < 20'000'000; ++i) sink = sink + 1e-9 * i;  // on a CPU
  std::this_thread::sleep_for(std::chrono::milliseconds(5));    // a voluntary switch
  const auto after = read_cpu_use(getpid());
  ASSERT_TRUE(after.has_value());
  EXPECT_GT(after->on_cpu_ns, before->on_cpu_ns);
  EXPECT_GT(after->context_switches, before->context_switches);
}

// Another thread's CPU time is in it, while the thread runs and after it ended.
TEST(ReadCpuUse, CountsEveryThreadsCpuTime) {
  const auto before = read_cpu_use(getpid());
  ASSERT_TRUE(before.has_value());
  std::int64_t worker_ns = 0, while_working_ns = 0;
  std::thread worker([&] {
    volatile double sink = 0.0;
    for (int i = 0; i < 20'000'000; ++i) sink = sink + 1e-9 * i;
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    worker_ns = static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
    if (const auto during = read_cpu_use(getpid())) while_working_ns = during->on_cpu_ns;
  });
  worker.join();
  const auto after = read_cpu_use(getpid());
  ASSERT_TRUE(after.has_value());
  ASSERT_GT(worker_ns, 0);
  // The main thread waits in join() meanwhile: what was added is mostly the worker's.
  EXPECT_GE(while_working_ns - before->on_cpu_ns, worker_ns / 2);
  EXPECT_GE(after->on_cpu_ns - before->on_cpu_ns, worker_ns / 2);
}

TEST(ReadCpuUse, IsEmptyForAProcessThatIsGone) {
  EXPECT_FALSE(read_cpu_use(-1).has_value());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_FALSE(read_cpu_use(child).has_value());
}

}  // namespace
}  // namespace fg::fgctl
