// In-memory stand-ins for DDS topics, for unit tests of the services' loops: a Topic holds what its
// writers wrote and what its readers will take, each sample naming the writer it came from, so a
// test plays discovery, the network and the other services by hand.
#pragma once

#include "common/dds/participant.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fg::test_support {

template <class T>
struct Topic {
  std::mutex mutex;
  std::deque<std::pair<T, std::string>> to_take;  // what a reader will take, with its writer
  std::vector<T> written;                         // what the writer side wrote

  void deliver(const T& sample, const std::string& writer) {
    std::lock_guard<std::mutex> lock(mutex);
    to_take.emplace_back(sample, writer);
  }
  std::vector<T> written_so_far() {
    std::lock_guard<std::mutex> lock(mutex);
    return written;
  }
};

template <class T>
class TopicReader final : public dds::detail::ReaderBackend {
 public:
  explicit TopicReader(Topic<T>& topic) : topic_(&topic) {}
  bool take(void* message, dds::SampleInfo* info) override {
    std::lock_guard<std::mutex> lock(topic_->mutex);
    if (topic_->to_take.empty()) return false;
    *static_cast<T*>(message) = topic_->to_take.front().first;
    if (info != nullptr) info->writer = topic_->to_take.front().second;
    topic_->to_take.pop_front();
    return true;
  }
  bool wait(std::chrono::nanoseconds timeout) override {  // polls: a test's topics have no wake-up
    std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(timeout, std::chrono::milliseconds(1)));
    return true;
  }
  dds::ReaderStatus status() const override { return {}; }
  bool wait_for_writers(int, std::chrono::nanoseconds) override { return true; }

 private:
  Topic<T>* topic_;
};

template <class T>
class TopicWriter final : public dds::detail::WriterBackend {
 public:
  explicit TopicWriter(Topic<T>& topic) : topic_(&topic) {}
  void write(const void* message) override {
    std::lock_guard<std::mutex> lock(topic_->mutex);
    topic_->written.push_back(*static_cast<const T*>(message));
  }
  dds::WriterStatus status() const override { return {}; }
  bool wait_for_readers(int, std::chrono::nanoseconds) override { return true; }
  bool wait_for_acknowledgments(std::chrono::nanoseconds) override { return true; }

 private:
  Topic<T>* topic_;
};

template <class T>
dds::Reader<T> reader_of(Topic<T>& topic) {
  return dds::Reader<T>(std::make_unique<TopicReader<T>>(topic));
}
template <class T>
dds::Writer<T> writer_of(Topic<T>& topic) {
  return dds::Writer<T>(std::make_unique<TopicWriter<T>>(topic));
}

// Discovery as a table, writer -> the name of its participant ("" when not of this run); a writer
// not in the table is one discovery has not named yet (WriterFilter::WriterService).
inline std::function<std::optional<std::string>(const std::string&)> discovery_of(
    std::map<std::string, std::string> table) {
  return [table = std::move(table)](const std::string& writer) -> std::optional<std::string> {
    const auto it = table.find(writer);
    if (it == table.end()) return std::nullopt;
    return it->second;
  };
}

}  // namespace fg::test_support
