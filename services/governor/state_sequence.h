#pragma once
// Which plant states the governor steps on. A state carries its step k (seq) and k·Ts (sim time);
// anyone on the domain can publish one, so a state that does not fit the plant's sequence is
// refused rather than trusted: one forged with a far-future seq would otherwise become the last
// step seen and lock the real plant's states out for the rest of the flight, and one beyond the
// controllers' step counter (an int) would overflow it.
#include <cstdint>
#include <optional>
#include <string>

namespace fg::services {

class StateSequence {
 public:
  enum class Verdict {
    kStep,     // a new step
    kRepeat,   // the last step's state again (the plant asks again for its command)
    kOld,      // older than the last step: ignored
    kRefused,  // does not fit the sequence: `why` says why
    kResume,   // the plant's own sequence, behind a last step that was not the plant's: step on it,
               // from line 2 of Algorithm 1 (what the last step left is not to be trusted)
  };

  // `max_gap`: the most steps a state may skip ahead of the last one (states lost on the way).
  // `resume_after`: this many states in a row older than the last step, none older than the one
  // before (the plant stepping, or asking again for a command that does not come), are the plant's
  // own sequence.
  StateSequence(double sample_time, std::int64_t max_gap, int resume_after);

  // Whether a state can be the plant's at all: 0 <= seq <= 2^31 − 1, sim time = seq × Ts.
  bool plausible(std::int64_t seq, double sim_time_s, std::string* why) const;
  // Where a plausible state stands against the last step (none yet: a step). After kResume, call
  // resumed() once the step on it has begun (until then the same stream keeps giving kResume).
  Verdict place(std::int64_t seq, std::optional<std::int64_t> last, std::string* why);
  void resumed();

 private:
  double sample_time_;
  std::int64_t max_gap_;
  int resume_after_;
  std::optional<std::int64_t> behind_;  // the last of a run of states older than the last step
  int behind_run_ = 0;
};

}  // namespace fg::services
