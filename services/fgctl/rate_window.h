#pragma once
// The rate of a topic over its last N arrivals, as `ros2 topic hz` reports it: the mean rate
// (1 / mean interval) and the min, max and standard deviation of the intervals.
//
// What a reader is handed as it joins is not an arrival rate: a reliable writer resends at once
// what it wrote while the match completed (a Fast DDS reader of a Cyclone writer can be handed 20
// samples of a 20 Hz topic within 3 ms, the oldest written 1 s before). Until a sample arrives at
// least half its writer's interval after the one before it (each interval on its own clock, so
// the writer's and the reader's clocks need not agree), the reader is catching up and nothing is
// measured.
#include <cstdint>
#include <deque>

namespace fg::fgctl {

struct RateReport {
  int intervals = 0;     // in the window
  double rate_hz = 0.0;  // 0 when fewer than one interval
  double min_s = 0.0;
  double max_s = 0.0;
  double std_dev_s = 0.0;
};

class RateWindow {
 public:
  explicit RateWindow(int window);  // window >= 1 intervals
  // One sample: when it arrived here and when its writer wrote it (<= 0: unknown, measured at once).
  void add(std::int64_t arrival_ns, std::int64_t written_ns);
  RateReport report() const;
  bool caught_up() const { return caught_up_; }

 private:
  int window_;
  std::int64_t last_arrival_ns_ = 0;
  std::int64_t last_written_ns_ = 0;
  bool started_ = false;
  bool caught_up_ = false;
  std::deque<double> intervals_s_;
};

}  // namespace fg::fgctl
