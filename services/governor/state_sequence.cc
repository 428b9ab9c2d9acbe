#include "services/governor/state_sequence.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fg::services {

StateSequence::StateSequence(double sample_time, std::int64_t max_gap, int resume_after)
    : sample_time_(sample_time), max_gap_(max_gap), resume_after_(resume_after) {}

bool StateSequence::plausible(std::int64_t seq, double sim_time_s, std::string* why) const {
  if (seq < 0 || seq > std::numeric_limits<int>::max()) {
    *why = "seq " + std::to_string(seq) + " outside 0..2^31-1 (the controllers' step counter)";
    return false;
  }
  const double expected = static_cast<double>(seq) * sample_time_;  // the plant's sim time is k Ts
  if (!std::isfinite(sim_time_s) || std::abs(sim_time_s - expected) > 1e-9 * std::max(1.0, expected)) {
    *why = "sim time " + std::to_string(sim_time_s) + " s is not seq x Ts = " + std::to_string(expected) + " s";
    return false;
  }
  return true;
}

StateSequence::Verdict StateSequence::place(std::int64_t seq, std::optional<std::int64_t> last, std::string* why) {
  if (!last || seq > *last) {
    if (last && seq - *last > max_gap_) {
      *why = "seq " + std::to_string(seq) + " jumps " + std::to_string(seq - *last) + " steps ahead of the last step " +
             std::to_string(*last) + " (at most " + std::to_string(max_gap_) + ")";
      return Verdict::kRefused;
    }
    behind_.reset();
    behind_run_ = 0;
    return Verdict::kStep;
  }
  if (seq == *last) return Verdict::kRepeat;
  // Older than the last step: a late duplicate, or the plant's own states behind a forged last step.
  behind_run_ = behind_ && seq >= *behind_ ? behind_run_ + 1 : 1;
  behind_ = seq;
  if (behind_run_ < resume_after_) return Verdict::kOld;
  *why = std::to_string(behind_run_) + " states in a row up to seq " + std::to_string(seq) +
         " came behind the last step " + std::to_string(*last) + ", which was not the plant's";
  return Verdict::kResume;
}

void StateSequence::resumed() {
  behind_.reset();
  behind_run_ = 0;
}

}  // namespace fg::services
