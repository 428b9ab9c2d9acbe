#pragma once
// The rate of a topic over its last N arrivals, as `ros2 topic hz` reports it: the mean rate
// (1 / mean interval) and the min, max and standard deviation of the intervals.
#include <cstdint>
#include <deque>

namespace fg::fgctl {

struct RateReport {
  int intervals = 0;      // in the window
  double rate_hz = 0.0;   // 0 when fewer than one interval
  double min_s = 0.0;
  double max_s = 0.0;
  double std_dev_s = 0.0;
};

class RateWindow {
 public:
  explicit RateWindow(int window);  // window >= 1 intervals
  void add(std::int64_t arrival_ns);
  RateReport report() const;

 private:
  int window_;
  std::int64_t last_ns_ = 0;
  bool started_ = false;
  std::deque<double> intervals_s_;
};

}  // namespace fg::fgctl
