#include "services/fgctl/supervisor.h"

#include <algorithm>
#include <csignal>
#include <cstring>

namespace fg::fgctl {

std::string Supervisor::describe_exit(int exit_code) {
  if (exit_code > 128 && exit_code < 128 + 65) {
    const int signal_number = exit_code - 128;
    const char* name = sigabbrev_np(signal_number);
    return "killed by signal " + std::to_string(signal_number) +
           (name ? std::string(" (SIG") + name + ")" : std::string());
  }
  return "exited with code " + std::to_string(exit_code);
}

bool Supervisor::exited(const std::string& service, int exit_code, double at_s, Clock::time_point now) {
  events_.push_back({service, describe_exit(exit_code), at_s, std::nullopt});
  const int made = restarts_[service];
  if (!policy_.on_failure || made >= policy_.limit) return false;
  auto backoff = policy_.first_backoff * (1 << std::min(made, 16));
  if (backoff > policy_.max_backoff) backoff = policy_.max_backoff;
  pending_[service] = now + backoff;
  open_event_[service] = events_.size() - 1;
  return true;
}

std::vector<std::string> Supervisor::due(Clock::time_point now) const {
  std::vector<std::string> out;
  for (const auto& [service, when] : pending_)
    if (when <= now) out.push_back(service);
  return out;
}

void Supervisor::restarted(const std::string& service, double at_s) {
  pending_.erase(service);
  ++restarts_[service];
  if (const auto it = open_event_.find(service); it != open_event_.end()) {
    events_[it->second].restarted_at_s = at_s;
    open_event_.erase(it);
  }
}

}  // namespace fg::fgctl
