#pragma once
// What `fgctl run` does when a service exits without being asked to, in the manner of compose's
// `restart: on-failure` and systemd's `Restart=`: the exit is an event (which service, how it ended,
// when), the flight goes on, and the service is started again after a backoff that doubles with each
// restart of it, until a limit. The vehicle is the plant: only its exit ends a flight, which is the
// caller's to decide; this class keeps the books and the clock of the restarts.
#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fg::fgctl {

struct RestartPolicy {
  bool on_failure = true;  // --restart on-failure (false: --restart no)
  int limit = 5;           // restarts per service
  std::chrono::milliseconds first_backoff{200};
  std::chrono::milliseconds max_backoff{3200};
};

struct ServiceEvent {
  std::string service;
  std::string exit;                      // "exited with code 1", "killed by signal 9 (SIGKILL)"
  double at_s = 0.0;                     // the flight's time when the exit was seen
  std::optional<double> restarted_at_s;  // the flight's time of the restart, if one was made
};

class Supervisor {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Supervisor(RestartPolicy policy) : policy_(policy) {}

  // `service` was found ended with `exit_code` (128 + signal for a signal) at flight time `at_s`.
  // True when it is to be started again (then due() names it once its backoff has passed).
  bool exited(const std::string& service, int exit_code, double at_s, Clock::time_point now);
  // The services whose restart is due at `now`; each is to be started and then restarted().
  std::vector<std::string> due(Clock::time_point now) const;
  void restarted(const std::string& service, double at_s);
  bool waiting(const std::string& service) const { return pending_.count(service) > 0; }

  const std::vector<ServiceEvent>& events() const { return events_; }
  static std::string describe_exit(int exit_code);

 private:
  RestartPolicy policy_;
  std::map<std::string, int> restarts_;               // per service, made so far
  std::map<std::string, Clock::time_point> pending_;  // service -> when its restart is due
  std::map<std::string, std::size_t> open_event_;     // service -> its event awaiting the restart
  std::vector<ServiceEvent> events_;
};

}  // namespace fg::fgctl
