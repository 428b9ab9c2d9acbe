#include "common/dds/cyclonedds/cyclone_log.h"

#include <dds/ddsrt/log.h>

#include <cstdio>
#include <map>
#include <mutex>

namespace fg::dds::cyclone {
namespace {

struct LogState {
  std::mutex mutex;
  bool capturing = false;
  std::string captured;
  std::map<std::string, DeserialisationDrops> drops;  // per topic
};

LogState& state() {
  static LogState s;
  return s;
}

void sink(void*, const dds_log_data_t* data) {
  // As Cyclone's default sink: the header (time, domain, thread) sits just before the message.
  std::fwrite(data->message - data->hdrsize, 1, data->hdrsize + data->size, stderr);
  if (data->size == 0 || data->message[data->size - 1] != '\n') std::fputc('\n', stderr);
  std::string line(data->message, data->size);
  while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
  if (line.empty()) return;
  LogState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.capturing) s.captured += (s.captured.empty() ? "" : "; ") + line;
  std::string topic, reason;
  if (parse_deserialisation_failure(line, &topic, &reason)) {
    DeserialisationDrops& d = s.drops[topic];
    ++d.count;
    d.last_reason = reason;
  }
}

}  // namespace

bool parse_deserialisation_failure(const std::string& message, std::string* topic, std::string* reason) {
  // Cyclone 0.10 (dds_receive): "data(application, vendor a.b): GUID #seq: deserialization
  // <topic>/<type> failed (<reason>)"; the type name (fg::msg::...) has no '/', the topic may.
  static const std::string kBefore = "deserialization ", kAfter = " failed (";
  const auto begin = message.find(kBefore);
  if (begin == std::string::npos || message.find("data(application") == std::string::npos) return false;
  const auto names = begin + kBefore.size();
  const auto end = message.find(kAfter, names);
  if (end == std::string::npos) return false;
  const std::string both = message.substr(names, end - names);
  const auto slash = both.rfind('/');
  if (slash == std::string::npos || slash == 0) return false;
  *topic = both.substr(0, slash);
  const auto close = message.rfind(')');
  const auto from = end + kAfter.size();
  *reason = close != std::string::npos && close >= from ? message.substr(from, close - from) : "";
  return true;
}

void install_log_sink() {
  static std::once_flag once;
  std::call_once(once, [] { dds_set_log_sink(&sink, nullptr); });
}

LogCapture::LogCapture() {
  install_log_sink();
  std::lock_guard<std::mutex> lock(state().mutex);
  state().capturing = true;
  state().captured.clear();
}

LogCapture::~LogCapture() {
  std::lock_guard<std::mutex> lock(state().mutex);
  state().capturing = false;
  state().captured.clear();
}

std::string LogCapture::text() const {
  std::lock_guard<std::mutex> lock(state().mutex);
  return state().captured;
}

DeserialisationDrops deserialisation_drops(const std::string& topic) {
  std::lock_guard<std::mutex> lock(state().mutex);
  const auto it = state().drops.find(topic);
  return it == state().drops.end() ? DeserialisationDrops{} : it->second;
}

}  // namespace fg::dds::cyclone
