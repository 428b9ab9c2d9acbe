#pragma once
// The faults `fgctl run --fault SPEC` injects into its own services (off unless asked for): SIGKILL,
// freeze (SIGSTOP, then SIGCONT) and restart, each at a simulated time taken from the recorded plant
// state seq. SPEC is KIND:SERVICE@T[+D]:
//   kill:nmpc@2        SIGKILL at t = 2 s, never restarted
//   freeze:nmpc@3+1.5  SIGSTOP at t = 3 s, SIGCONT 1.5 s later
//   restart:perception@5[+D]  SIGKILL at t = 5 s and started again (after D s, default 0)
// A duration D ends at simulated t + D or after D seconds of wall-clock time, whichever comes first
// (a frozen loop master stops simulated time in lockstep).
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace fg::fgctl {

enum class FaultKind { kKill, kFreeze, kRestart };
const char* fault_kind_name(FaultKind kind);

struct FaultSpec {
  FaultKind kind = FaultKind::kKill;
  std::string service;
  double at_s = 0.0;
  double duration_s = 0.0;
  std::string text;  // as given
};

// Parses every SPEC (each may hold several, separated by commas) for the services named in
// `services`; throws cli::UsageError naming the bad one.
std::vector<FaultSpec> parse_fault_specs(const std::vector<std::string>& texts,
                                         const std::vector<std::string>& services);

// What the injector does to a service; the run's process table provides it.
struct FaultActions {
  std::function<void(const std::string& service, int signal_number)> signal;
  std::function<void(const std::string& service)> start_again;
};

class FaultInjector {
 public:
  using Clock = std::chrono::steady_clock;
  FaultInjector(std::vector<FaultSpec> faults, FaultActions actions, bool quiet);
  // Applies what is due at simulated time t (and at the wall clock's now).
  void advance(double t);
  // A service that the injector killed (and has not started again): its exit is no reason to stop.
  bool is_down(const std::string& service) const;
  bool empty() const { return pending_.empty(); }

 private:
  struct Pending {
    FaultSpec spec;
    bool begun = false;
    double begun_at_s = 0.0;
    Clock::time_point begun_at;
  };
  void log(const std::string& what, double t) const;
  std::vector<Pending> pending_;
  std::vector<std::string> down_;
  FaultActions actions_;
  bool quiet_;
};

}  // namespace fg::fgctl
