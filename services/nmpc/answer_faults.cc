#include "services/nmpc/answer_faults.h"

#include "common/cli/args.h"
#include "common/control/fg_nmpc.h"
#include "services/common/convert.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

namespace fg::services {
namespace {

double parse_number(const std::string& text, const std::string& flag) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value))
    throw cli::UsageError("--" + flag + ": '" + text + "' is not a number");
  return value;
}

// "A" or "A-B", the value of --flag: {A, B}, or {A, end_of(A)} for "A" alone.
template <class EndOf>
std::pair<double, double> parse_range(const std::string& text, const std::string& flag, EndOf end_of) {
  const auto dash = text.find('-');
  const double from = parse_number(text.substr(0, dash), flag);
  return {from, dash == std::string::npos ? end_of(from) : parse_number(text.substr(dash + 1), flag)};
}

double parse_probability(const std::string& text, const std::string& flag) {
  const double p = parse_number(text, flag);
  if (p < 0.0 || p > 1.0) throw cli::UsageError("--" + flag + ": the probability must be in [0, 1]");
  return p;
}

}  // namespace

void parse_latency(const std::string& text, AnswerFaultSettings* s) {
  std::tie(s->latency_min_ms, s->latency_max_ms) = parse_range(text, "inject-latency-ms", [](double a) { return a; });
  if (s->latency_min_ms < 0.0 || s->latency_max_ms < s->latency_min_ms)
    throw cli::UsageError("--inject-latency-ms: want A or A-B with 0 <= A <= B");
}

void parse_drop(const std::string& text, AnswerFaultSettings* s) {
  s->drop_probability = parse_probability(text, "inject-drop");
}

void parse_corruption(const std::string& text, AnswerFaultSettings* s) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw cli::UsageError("--inject-corrupt: want P:nan|seq|collide");
  s->corrupt_probability = parse_probability(text.substr(0, colon), "inject-corrupt");
  const std::string kind = text.substr(colon + 1);
  if (kind == "nan") s->corruption = Corruption::kNan;
  else if (kind == "seq") s->corruption = Corruption::kSeq;
  else if (kind == "collide") s->corruption = Corruption::kCollide;
  else throw cli::UsageError("--inject-corrupt: unknown corruption '" + kind + "' (known: nan, seq, collide)");
}

void parse_window(const std::string& text, AnswerFaultSettings* s) {
  std::tie(s->window_from_s, s->window_to_s) =
      parse_range(text, "inject-window", [](double) { return std::numeric_limits<double>::infinity(); });  // from A on
  if (s->window_from_s < 0.0 || s->window_to_s <= s->window_from_s)
    throw cli::UsageError("--inject-window: want A-B or A (seconds of simulated time) with 0 <= A < B");
}

std::string AnswerFaultSettings::describe() const {
  static const char* const kNames[] = {"nan", "seq", "collide"};
  std::ostringstream out;
  out << "latency " << latency_min_ms << "-" << latency_max_ms << " ms, drop " << drop_probability << ", corrupt "
      << corrupt_probability << ":" << kNames[static_cast<int>(corruption)] << ", seed " << seed
      << ", from t = " << window_from_s << " s";
  if (std::isfinite(window_to_s)) out << " to " << window_to_s << " s";
  return out.str();
}

std::chrono::microseconds AnswerFaults::latency() {
  if (s_.latency_max_ms <= 0.0) return std::chrono::microseconds(0);
  const double ms = s_.latency_min_ms + (s_.latency_max_ms - s_.latency_min_ms) * uniform();
  return std::chrono::microseconds(static_cast<long long>(ms * 1e3));
}

bool AnswerFaults::drop() { return s_.drop_probability > 0.0 && uniform() < s_.drop_probability; }

std::string AnswerFaults::corrupt(dds::NmpcSolution* answer, const Model& model, const control::TerminalLaw<Model>& law,
                                  const geometry::ObstacleMap& map) {
  if (s_.corrupt_probability <= 0.0 || !answer->solved || !(uniform() < s_.corrupt_probability)) return {};
  switch (s_.corruption) {
    case Corruption::kNan:
      answer->states.back() = std::numeric_limits<double>::quiet_NaN();
      return "NaN in xi(N)";
    case Corruption::kSeq:
      answer->seq += 1;
      return "seq + 1";
    case Corruption::kCollide: {
      if (map.size() == 0) return {};
      const Trajectory t = unflatten(answer->states, answer->inputs, answer->horizon);
      const auto& plant = model.continuous();
      const int nearest = map.nearest(plant.position(t.states.front())).obstacle;
      // The PSC (29) towards the obstacle's centre from ξ(0), with ξ(i) then moved onto that centre:
      // ξ(0) and μ stay plausible, the states run through the obstacle.
      const Eigen::Vector3d centre = map.spec(nearest).center;
      Trajectory bad =
          control::psc_rollout(law, t.states.front(), plant.reference_from_position(centre), answer->horizon);
      for (std::size_t i = 1; i < bad.states.size(); ++i) {
        bad.states[i](0) = centre(0);
        bad.states[i](1) = centre(1);
      }
      flatten(bad, &answer->states, &answer->inputs);
      return "trajectory through obstacle " + std::to_string(nearest);
    }
  }
  return {};
}

LateAnswers::LateAnswers(Write write) : write_(std::move(write)), thread_([this] { run(); }) {}

LateAnswers::~LateAnswers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_one();
  thread_.join();
}

void LateAnswers::post(std::chrono::steady_clock::time_point due, dds::NmpcSolution answer) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    due_.emplace(due, std::move(answer));
  }
  changed_.notify_one();
}

void LateAnswers::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (due_.empty()) {
      changed_.wait(lock);
      continue;
    }
    if (changed_.wait_until(lock, due_.begin()->first) == std::cv_status::no_timeout) continue;  // posted or stopping
    auto first = due_.begin();
    const dds::NmpcSolution answer = std::move(first->second);
    due_.erase(first);
    lock.unlock();  // the write may take the service's own lock: never while holding this one
    write_(answer);
    lock.lock();
  }
}

}  // namespace fg::services
