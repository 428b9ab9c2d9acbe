#pragma once
// What the request -> reply tools of bench/dds share: their command line, the arrival of an
// awaited answer stamped on the thread that delivers it, the warm-up until the far end answers, the
// pace, and ping's measuring loop (COUNT round trips, their p50 and p90 printed). Header only: each
// tool is one source file.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace fg::bench_dds {

using Clock = std::chrono::steady_clock;

// waitset: each side blocks until its sample is there; listener: each side takes on the thread that
// delivers the sample, and the answer is written from there, as the services do.
enum class Delivery { kWaitset, kListener };

inline bool parse_delivery(const std::string& name, Delivery* delivery) {
  if (name == "waitset") *delivery = Delivery::kWaitset;
  else if (name == "listener") *delivery = Delivery::kListener;
  else return false;
  return true;
}

// A whole number in [low, high], the whole text.
inline bool parse_whole(const char* text, long low, long high, long* value) {
  char* end = nullptr;
  *value = std::strtol(text, &end, 10);
  return *text != '\0' && *end == '\0' && *value >= low && *value <= high;
}

// A tool's command line: "pong DOMAIN [MAX_SECONDS [DELIVERY]]" or "ping DOMAIN RATE_HZ COUNT
// [DELIVERY]" (RATE_HZ 0: back to back; DELIVERY waitset, the default, or listener).
struct Command {
  bool ping = false;
  long domain = 0;
  long max_seconds = 300;       // pong
  long rate_hz = 0, count = 0;  // ping
  Delivery delivery = Delivery::kWaitset;
};

// The command, or none with *exit_code set: 0 after --help (`about` and the usage on stdout), 2 for
// a bad command line (what is wrong and the usage on stderr).
inline std::optional<Command> parse_command(const char* tool, const char* about, int argc, char** argv,
                                            int* exit_code) {
  const std::string usage = std::string("usage: ") + tool + " pong DOMAIN [MAX_SECONDS [waitset|listener]]\n       " +
                            tool + " ping DOMAIN RATE_HZ COUNT [waitset|listener]\n";
  const auto refuse = [&](const char* why) -> std::optional<Command> {
    std::fprintf(stderr, "%s: %s\n%s", tool, why, usage.c_str());
    *exit_code = 2;
    return std::nullopt;
  };
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::printf("%s%s", usage.c_str(), about);
    *exit_code = 0;
    return std::nullopt;
  }
  if (argc < 3) return refuse("too few arguments");
  Command command;
  const std::string role = argv[1];
  if (role != "ping" && role != "pong") return refuse("the role must be ping or pong");
  command.ping = role == "ping";
  if (!parse_whole(argv[2], 0, 232, &command.domain)) return refuse("DOMAIN must be 0..232");
  int delivery_at = 0;
  if (command.ping) {
    if (argc < 5 || argc > 6 || !parse_whole(argv[3], 0, 100000, &command.rate_hz) ||
        !parse_whole(argv[4], 1, 1000000, &command.count))
      return refuse("ping needs RATE_HZ (0..100000) and COUNT (1..1000000)");
    delivery_at = 5;
  } else {
    if (argc > 5 || (argc >= 4 && !parse_whole(argv[3], 1, 3600, &command.max_seconds)))
      return refuse("MAX_SECONDS must be 1..3600");
    delivery_at = 4;
  }
  if (argc > delivery_at && !parse_delivery(argv[delivery_at], &command.delivery))
    return refuse("DELIVERY must be waitset or listener");
  return command;
}

// The time the answer awaited was taken, stamped by the delivering thread (taken()) and waited for
// by the thread that wrote the request (wait()).
class AnswerClock {
 public:
  void expect(std::int64_t seq) {
    const std::lock_guard<std::mutex> lock(mutex_);
    awaited_ = seq;
    arrived_.reset();
  }
  void taken(std::int64_t seq) {
    const auto now = Clock::now();
    const std::lock_guard<std::mutex> lock(mutex_);
    if (seq != awaited_) return;
    arrived_ = now;
    changed_.notify_one();
  }
  std::optional<Clock::time_point> wait(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, timeout, [this] { return arrived_.has_value(); });
    return arrived_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t awaited_ = -1;
  std::optional<Clock::time_point> arrived_;
};

using SendRequest = std::function<Clock::time_point()>;  // writes the next request; when it was sent
// Waits at most its argument for the last request's answer; when it came.
using AwaitAnswer = std::function<std::optional<Clock::time_point>(std::chrono::nanoseconds)>;

// The request written again until a first answer (a volatile sample written before the far end
// matched is lost to it), for at most 15 s. False when none came.
inline bool warm_up(const SendRequest& send, const AwaitAnswer& answered) {
  for (int attempt = 0; attempt < 150; ++attempt) {
    send();
    if (answered(std::chrono::milliseconds(100))) return true;
  }
  return false;
}

// The turns of a paced loop: wait() returns at the next multiple of the period from the start, at
// once for rate 0 (back to back).
class Pacer {
 public:
  explicit Pacer(long rate_hz)
      : period_(rate_hz > 0 ? std::chrono::nanoseconds(1000000000L / rate_hz) : std::chrono::nanoseconds(0)),
        next_(Clock::now()) {}
  void wait() {
    if (period_.count() == 0) return;
    next_ += period_;
    std::this_thread::sleep_until(next_);
  }

 private:
  std::chrono::nanoseconds period_;
  Clock::time_point next_;
};

// ping's part: after the warm-up, `count` round trips at `rate_hz`. Prints "p50_us=... p90_us=...
// n=..." and returns 0, or names what failed on stderr and returns 1.
inline int measure_round_trips(const char* tool, long rate_hz, long count, const SendRequest& send,
                               const AwaitAnswer& answered) {
  if (!warm_up(send, answered)) {
    std::fprintf(stderr, "%s: no answer within 15 s\n", tool);
    return 1;
  }
  std::vector<double> round_trips_us;
  Pacer pacer(rate_hz);
  for (long i = 0; i < count; ++i) {
    pacer.wait();
    const auto sent = send();
    const auto arrived = answered(std::chrono::seconds(2));
    if (!arrived) {
      std::fprintf(stderr, "%s: no answer to round trip %ld within 2 s\n", tool, i + 1);
      return 1;
    }
    round_trips_us.push_back(std::chrono::duration<double, std::micro>(*arrived - sent).count());
  }
  std::sort(round_trips_us.begin(), round_trips_us.end());
  std::printf("p50_us=%.3f p90_us=%.3f n=%zu\n", round_trips_us[round_trips_us.size() / 2],
              round_trips_us[round_trips_us.size() * 9 / 10], round_trips_us.size());
  return 0;
}

// A tool's main: its command line, then ping or pong; an exception is exit code 1, named.
inline int run_tool(const char* tool, const char* about, int argc, char** argv, int (*ping)(const Command&),
                    int (*pong)(const Command&)) {
  int exit_code = 0;
  const std::optional<Command> command = parse_command(tool, about, argc, argv, &exit_code);
  if (!command) return exit_code;
  try {
    return command->ping ? ping(*command) : pong(*command);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: %s\n", tool, error.what());
    return 1;
  }
}

}  // namespace fg::bench_dds
