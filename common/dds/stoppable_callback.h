#pragma once
// A callback that a vendor's listener calls on its own thread, and that the owner stops before it
// goes: once stop() returned, no call is in progress and none starts (a reader destroyed while
// Cyclone or Fast DDS is delivering to it). For ReaderOptions::on_data_available in both backends.
#include <functional>
#include <mutex>
#include <utility>

namespace fg::dds::detail {

class StoppableCallback {
 public:
  explicit StoppableCallback(std::function<void()> callback)
      : callback_(std::move(callback)), set_(callback_ != nullptr) {}
  StoppableCallback(const StoppableCallback&) = delete;
  StoppableCallback& operator=(const StoppableCallback&) = delete;

  bool was_set() const { return set_; }  // whether the listener needs the event at all
  void operator()() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (callback_) callback_();
  }
  // Waits for a call in progress; none starts afterwards.
  void stop() {
    const std::lock_guard<std::mutex> lock(mutex_);
    callback_ = nullptr;
  }

 private:
  std::mutex mutex_;
  std::function<void()> callback_;  // empty once stopped
  const bool set_;
};

}  // namespace fg::dds::detail
