#include "services/fgctl/rate_window.h"

#include <algorithm>
#include <cmath>

namespace fg::fgctl {

RateWindow::RateWindow(int window) : window_(std::max(1, window)) {}

void RateWindow::add(std::int64_t arrival_ns, std::int64_t written_ns) {
  if (started_ && !caught_up_) {
    caught_up_ = written_ns <= 0 || last_written_ns_ <= 0 ||
                 2 * (arrival_ns - last_arrival_ns_) >= written_ns - last_written_ns_;
  }
  if (caught_up_) {
    intervals_s_.push_back(static_cast<double>(arrival_ns - last_arrival_ns_) * 1e-9);
    if (static_cast<int>(intervals_s_.size()) > window_) intervals_s_.pop_front();
  }
  started_ = true;
  last_arrival_ns_ = arrival_ns;
  last_written_ns_ = written_ns;
}

RateReport RateWindow::report() const {
  RateReport out;
  out.intervals = static_cast<int>(intervals_s_.size());
  if (intervals_s_.empty()) return out;
  double sum = 0.0;
  out.min_s = intervals_s_.front();
  out.max_s = intervals_s_.front();
  for (const double dt : intervals_s_) {
    sum += dt;
    out.min_s = std::min(out.min_s, dt);
    out.max_s = std::max(out.max_s, dt);
  }
  const double mean = sum / out.intervals;
  double squares = 0.0;
  for (const double dt : intervals_s_) squares += (dt - mean) * (dt - mean);
  out.std_dev_s = std::sqrt(squares / out.intervals);
  out.rate_hz = mean > 0.0 ? 1.0 / mean : 0.0;
  return out;
}

}  // namespace fg::fgctl
