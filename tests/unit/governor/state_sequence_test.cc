// StateSequence: which plant states the governor steps on, against forged ones.
#include "services/governor/state_sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace fg::services {
namespace {

using Verdict = StateSequence::Verdict;

TEST(StateSequence, RefusesWhatCannotBeThePlantsState) {
  const StateSequence sequence(0.05, 400, 5);
  std::string why;
  EXPECT_TRUE(sequence.plausible(0, 0.0, &why));
  EXPECT_TRUE(sequence.plausible(501, 25.05, &why));
  EXPECT_FALSE(sequence.plausible(std::int64_t{1} << 40, 0.05 * static_cast<double>(std::int64_t{1} << 40), &why));
  EXPECT_NE(why.find("2^31"), std::string::npos) << why;
  EXPECT_FALSE(sequence.plausible(-1, -0.05, &why));
  EXPECT_FALSE(sequence.plausible(12, 999.0, &why));  // the plant's sim time is seq × Ts
  EXPECT_FALSE(sequence.plausible(12, std::nan(""), &why));
}

TEST(StateSequence, AFarJumpIsRefusedAndTheRealSequenceGoesOn) {
  StateSequence sequence(0.05, 400, 5);
  std::string why;
  EXPECT_EQ(sequence.place(0, std::nullopt, &why), Verdict::kStep);
  EXPECT_EQ(sequence.place(1, 0, &why), Verdict::kStep);
  EXPECT_EQ(sequence.place(1, 1, &why), Verdict::kRepeat);
  EXPECT_EQ(sequence.place(1000000, 1, &why), Verdict::kRefused);  // seq 10^6: would lock the plant out
  EXPECT_NE(why.find("jumps"), std::string::npos) << why;
  EXPECT_EQ(sequence.place(2, 1, &why), Verdict::kStep);
  EXPECT_EQ(sequence.place(402, 2, &why), Verdict::kStep);  // states lost on the way, within the gap
  EXPECT_EQ(sequence.place(300, 402, &why), Verdict::kOld);
}

// A forged state that became the last step (the governor's first, before any real one) is left
// behind once the plant's own stream has come kResumeAfter times in a row, stepping or asking again.
TEST(StateSequence, ResumesBehindAForgedLastStep) {
  StateSequence sequence(0.05, 400, 5);
  std::string why;
  for (std::int64_t seq : {10, 11, 11, 12}) EXPECT_EQ(sequence.place(seq, 1000, &why), Verdict::kOld);
  EXPECT_EQ(sequence.place(13, 1000, &why), Verdict::kResume);
  EXPECT_NE(why.find("not the plant's"), std::string::npos) << why;
  EXPECT_EQ(sequence.place(13, 1000, &why), Verdict::kResume);  // until the step on it has begun
  sequence.resumed();
  EXPECT_EQ(sequence.place(14, 13, &why), Verdict::kStep);
  // A run that goes backwards is not the plant's stream: it starts again.
  for (std::int64_t seq : {5, 6, 7, 3, 4, 5, 6}) EXPECT_EQ(sequence.place(seq, 14, &why), Verdict::kOld) << seq;
  EXPECT_EQ(sequence.place(7, 14, &why), Verdict::kResume);
}

}  // namespace
}  // namespace fg::services
