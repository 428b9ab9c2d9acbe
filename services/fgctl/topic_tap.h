#pragma once
// A reader on every fg/ topic, each with the QoS its writers use, a deep history and no watch on
// deadlines or liveliness (unwatched), that hands every sample it takes on as a record::Sample (the
// record file's entry): the recorder of `fgctl run` and `fgctl record`.
#include "common/dds/participant.h"
#include "common/record/topic_record.h"

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>

namespace fg::fgctl {

class TopicTap {
 public:
  using Sink = std::function<void(const record::Sample&)>;
  TopicTap(dds::Participant& participant, const std::string& vehicle_id, int history_depth = 1024);
  ~TopicTap();
  TopicTap(const TopicTap&) = delete;
  TopicTap& operator=(const TopicTap&) = delete;

  // Takes everything available now; returns the number of samples handed on.
  int drain(const Sink& sink);
  // Waits for plant states (the system's heartbeat) up to `timeout`, then drains.
  int wait_and_drain(std::chrono::nanoseconds timeout, const Sink& sink);
  // Samples rejected at the boundary, per topic.
  std::map<std::string, std::uint64_t> rejected() const;
  // Samples of another run left out (the participant's run id), every topic together.
  std::uint64_t other_run() const;

 private:
  std::map<std::string, dds::ReaderStatus> statuses() const;
  struct Readers;
  std::unique_ptr<Readers> readers_;
};

// The time on the system clock, in ns since the epoch (the record's receive time).
std::int64_t system_now_ns();

}  // namespace fg::fgctl
