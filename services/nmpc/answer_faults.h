#pragma once
// Faults the NMPC service injects into its own answers, for the fault suite: only when asked for by
// its --inject-* flags (off by default), never from a DDS topic. Added latency (fixed or uniform in
// [A, B] ms), dropped answers, and corrupted answers: a NaN in ξ, a wrong seq, or a trajectory that
// runs into the nearest obstacle (dynamically consistent, so only the constraint check catches it).
// A window of simulated time (the request's step k times Ts) bounds them: outside it the service
// answers as a sound one, so a fault can clear mid-run like a kill or a freeze does.
#include "common/dds/messages.h"
#include "common/geometry/obstacle_map.h"
#include "services/common/control_stack.h"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>

namespace fg::services {

enum class Corruption { kNan, kSeq, kCollide };

struct AnswerFaultSettings {
  double latency_min_ms = 0.0;
  double latency_max_ms = 0.0;
  double drop_probability = 0.0;
  double corrupt_probability = 0.0;
  Corruption corruption = Corruption::kNan;
  unsigned seed = 1;
  double window_from_s = 0.0;  // the simulated time [from, to) in which the faults act
  double window_to_s = std::numeric_limits<double>::infinity();

  bool any() const { return latency_max_ms > 0.0 || drop_probability > 0.0 || corrupt_probability > 0.0; }
  std::string describe() const;
};

// Parsers of the flag values; throw cli::UsageError naming the flag.
void parse_latency(const std::string& text, AnswerFaultSettings* s);     // "A" or "A-B"
void parse_drop(const std::string& text, AnswerFaultSettings* s);        // "P"
void parse_corruption(const std::string& text, AnswerFaultSettings* s);  // "P:nan|seq|collide"
void parse_window(const std::string& text, AnswerFaultSettings* s);      // "A-B" ([A, B)) or "A" (from A on), seconds

class AnswerFaults {
 public:
  explicit AnswerFaults(const AnswerFaultSettings& settings) : s_(settings), random_(settings.seed) {}
  bool enabled() const { return s_.any(); }
  // Whether the faults act on the answer to a request of simulated time t (its step k times Ts), in
  // [from, to): t within 1e-9 s of an edge counts as on it, so that k Ts rounding never moves a step.
  bool active_at(double t) const {
    constexpr double kEdge = 1e-9;
    return s_.any() && t >= s_.window_from_s - kEdge && t < s_.window_to_s - kEdge;
  }
  std::chrono::microseconds latency();  // to wait before answering
  bool drop();
  // Corrupts `answer` (a solved one) with the configured probability; says how, or empty.
  std::string corrupt(dds::NmpcSolution* answer, const Model& model, const control::TerminalLaw<Model>& law,
                      const geometry::ObstacleMap& map);

 private:
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(random_); }
  AnswerFaultSettings s_;
  std::mt19937_64 random_;
};

// Injected latency that does not hold the service up: each late answer is written, when due, by a
// thread of its own, so that the thread which delivered the request is free for the next one (a
// sleeping delivery thread would leave later requests queued in its socket, each to be answered in
// turn when it wakes, however stale).
class LateAnswers {
 public:
  using Write = std::function<void(const dds::NmpcSolution&)>;
  explicit LateAnswers(Write write);
  ~LateAnswers();  // answers not yet due are dropped
  LateAnswers(const LateAnswers&) = delete;
  LateAnswers& operator=(const LateAnswers&) = delete;
  void post(std::chrono::steady_clock::time_point due, dds::NmpcSolution answer);

 private:
  void run();
  Write write_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::multimap<std::chrono::steady_clock::time_point, dds::NmpcSolution> due_;
  bool stopping_ = false;
  std::thread thread_;  // last: started once the rest exists
};

}  // namespace fg::services
