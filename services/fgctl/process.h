#pragma once
// Child processes of `fgctl run`: started with their output in a log file, asked to stop with
// SIGTERM, killed if they do not. A child dies with its parent (PR_SET_PDEATHSIG), so not even a
// `kill -9` of fgctl leaves a service behind. A child starts in the scheduling class fgctl had
// before enter_batch_scheduling() (SCHED_OTHER, or what the user started fgctl with, e.g. `chrt -f`).
#include <sys/resource.h>
#include <sys/types.h>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fg::fgctl {

class ChildProcess {
 public:
  // Starts `argv[0]` (a path) with `argv`; stdout and stderr go to `log_path`. Throws
  // std::runtime_error naming the program when it cannot be started.
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path);
  ~ChildProcess();  // stops it if it still runs
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  bool running();                                      // false once it exited (and reaped)
  int exit_code() const;                               // after it exited: its code, or 128 + signal
  double peak_rss_mb() const { return peak_rss_mb_; }  // after it exited: its peak resident set
  // SIGTERM, then SIGKILL after `grace`. Returns the exit code.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  void signal(int signal_number);

 private:
  void reap(int status, const struct rusage& usage);
  std::string name_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  double peak_rss_mb_ = 0.0;
};

// Puts the calling thread, and the threads it creates from now on (a DDS participant's receive
// threads among them), in SCHED_BATCH: the same share of the CPU as any other thread, but a wake-up
// never preempts the running one. For fgctl's own threads (the recorder above all, whose every
// sample would otherwise wake a thread that competes with the control loop it records), before they
// are created. Children of ChildProcess get the class from before. False (errno set) when refused.
bool enter_batch_scheduling();

// A process's use of the CPU so far: its time on a CPU, every thread's (its CPU-time clock), and
// the context switches, voluntary and not, of the threads it has now (/proc/PID/task/*/status; a
// thread that already ended is not counted).
struct CpuUse {
  std::int64_t on_cpu_ns = 0;
  std::int64_t context_switches = 0;
};
// nullopt when the process is gone or /proc does not tell.
std::optional<CpuUse> read_cpu_use(pid_t pid);

// A process's CPU use per step of a flight, as `fgctl run` records it in resources.json
// (flight_cpu_ms_per_step, flight_context_switches_per_step) and `fgctl bench services` reads it.
struct CpuUsePerStep {
  double cpu_ms = 0.0;
  double context_switches = 0.0;
};

}  // namespace fg::fgctl
