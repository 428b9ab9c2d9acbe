// The fault suite: `fgctl run` of the Fig. 3 world with faults injected at random (seeded) times —
// kills, freezes and restarts of services, a slow, lossy or lying NMPC, a late map, and signals
// from outside (SIGKILL, SIGSEGV, SIGSTOP then SIGCONT sent to a service found by its pid) — and the
// numbers that say the loop stayed alive and safe: constraint violations, steps without a command,
// the largest command gap in real time, fallback steps, and whether the final r* was reached after
// the faults cleared; in real time, one wake-up probe per CPU weighs each gap against what the
// machine's host took meanwhile. Every trial runs in its own private network namespace (netns_run.sh), on a
// domain of 180..232; the table goes to stdout and to $FG_FAULT_TABLE (default
// <build>/tests/faults/fault_table.md), from where tests/faults/update_docs.sh copies it into docs/FAULTS.md.
// Each randomised trial draws the DDS vendor of fgctl and of every service (FG_FAULT_VENDORS).
#include "common/record/topic_record.h"
#include "idl/run_summary.pb.h"
#include "tests/support/fgctl_process.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr double kTs = 0.05;              // the scenario's sample time
constexpr double kReachTolerance = 0.05;  // m, as the summary's
// Each trial runs in its own network namespace; its domain (178..230) is for the reader of its
// logs, and within the range DDS Security covers (0..230), as the one-vendor trials fly secure.
constexpr int kFirstDomain = 178, kDomains = 53;
constexpr int kLockstepDeadlineMs =
    300;  // given to the NMPC per step in lockstep (a timeout costs wall-clock time only)
constexpr int kRealTimeDeadlineMs = 15;  // fgctl run's real-time default, 0.3 Ts

using fg::testing::read_file;
using fg::testing::record_bytes;

// The last `lines` lines of `text`.
std::string tail(const std::string& text, int lines) {
  std::size_t at = text.size();
  for (int n = 0; n <= lines; ++n) {
    if (at == 0) return text;
    at = text.rfind('\n', at - 1);
    if (at == std::string::npos) return text;
  }
  return text.substr(at + 1);
}

std::string scenario(const std::string& name) { return std::string(FG_SOURCE_DIR) + "/" + name + ".textproto"; }

// A fault from outside, as a user's shell or a crashing library would cause it: a signal sent to a
// service found among fgctl's children by its pid, at a random point of the flight. The chaos knows
// pids and files only, not the simulated time: in real time it fires a wall-clock delay after the
// record begins, in lockstep (a flight of a fraction of a second) once the record has grown to a
// size. SIGSTOP is followed by SIGCONT after stop_s.
struct Chaos {
  int signal = 0;                  // SIGKILL, SIGSEGV or SIGSTOP
  std::string service;             // nmpc | perception | governor: the process fg_<service>
  double stop_s = 0.0;             // SIGSTOP: how long, wall clock
  double after_s = 0.0;            // real time
  std::uintmax_t after_bytes = 0;  // lockstep
};

struct Trial {
  int id = 0;
  std::string mode;  // lockstep | realtime
  std::string scenario_path;
  std::string flags;  // faults and the rest
  std::vector<std::string> kinds;
  std::vector<std::string> vendors;  // fgctl's own, then plant_sim, perception, governor, nmpc (empty: the default)
  unsigned seed = 0;
  std::optional<Chaos> chaos;
};

struct Outcome {
  int exit_code = -1;
  std::string output;
  bool completed = false;
  long violations = -1;
  long steps = 0;
  long steps_without_command = 0;
  double max_command_gap_s = 0.0;  // real time: between successive commands, as the governor wrote them
  // What the largest gap is made of: the plant's interval between the two states (its own timer)
  // and the governor's step for the second (state taken → command written, its own clock).
  double gap_state_interval_s = 0.0;
  double gap_governor_step_s = 0.0;
  double gap_at_s = 0.0;  // the simulated time of the step whose command ended it (k Ts)
  // Real time: every gap over 1.5 Ts, as the source times (CLOCK_REALTIME ns) of its two commands,
  // and how many of them stay over 1.5 Ts without the machine's stall in them (WakeupProbe).
  std::vector<std::pair<long long, long long>> gaps_over;
  std::pair<long long, long long> gap_window_ns{0, 0};  // the largest gap's
  double gap_machine_stall_s = 0.0;                     // the probe's largest stall within the largest gap
  int gaps_over_beyond_stalls = 0;
  long fallback_steps = 0;  // POSS backup (Algorithm 1, lines 30-40)
  long degraded_steps = 0;  // the degraded mode's ERG+PSC
  long nmpc_steps = 0;
  bool reached_final = false;
  double final_error_m = 0.0;
  // The chaos: whether its signal reached a service before the run ended, and whether summary.json
  // lists the death it caused (a killed service exits; a stopped one does not).
  bool chaos_delivered = false;
  bool chaos_death_listed = false;
  bool chaos_restarted = false;
};

// The machine itself, probed during the real-time trials: on each CPU a thread pinned to it, in
// SCHED_FIFO at priority 30 (above the loop's 20), that sleeps 5 ms periods and
// records how late each wake-up comes. Nothing of the guest's own at a lower priority can delay it,
// so a wake-up s late is time that the threads on that CPU may have lost, whatever their class:
// the virtual machine's host taking the CPU (up to 23 ms while the loop runs, 6.8 ms idle).
// Which CPU the loop's thread was on is not known, so a gap's machine stall is the largest on any
// CPU: an upper bound of what the machine took from it. A command gap over 1.5 Ts that is within
// 1.5 Ts without that stall is counted as the machine's; one still over is the system's.
class WakeupProbe {
 public:
  explicit WakeupProbe(int cpu) : cpu_(cpu), thread_([this] { run(); }) {}
  ~WakeupProbe() {
    stop_ = true;
    thread_.join();
  }
  WakeupProbe(const WakeupProbe&) = delete;
  WakeupProbe& operator=(const WakeupProbe&) = delete;

  // The largest part of one stall (a wake-up's lateness) inside [from_ns, to_ns], CLOCK_REALTIME, s.
  double largest_stall_within(long long from_ns, long long to_ns) const {
    std::lock_guard<std::mutex> lock(mutex_);
    long long largest = 0;
    for (const auto& [due_ns, late_ns] : stalls_)
      largest = std::max(largest, std::min(to_ns, due_ns + late_ns) - std::max(from_ns, due_ns));
    return 1e-9 * static_cast<double>(largest);
  }
  // One table cell: wake-ups, how many came more than 3 ms / 10 ms late, and the latest.
  std::string summary() const {
    std::lock_guard<std::mutex> lock(mutex_);
    long over_3ms = 0, over_10ms = 0;
    long long latest = 0;
    for (const auto& stall : stalls_) {
      over_3ms += stall.second > 3'000'000;
      over_10ms += stall.second > 10'000'000;
      latest = std::max(latest, stall.second);
    }
    char text[224];
    std::snprintf(text, sizeof text,
                  "CPU %d%s%s: %ld wake-ups, %ld more than 3 ms late, %ld more than 10 ms, the latest %.1f ms", cpu_,
                  fifo_ ? "" : " (SCHED_FIFO refused: in the normal class)", pinned_ ? "" : " (not pinned)", wakeups_,
                  over_3ms, over_10ms, 1e-6 * static_cast<double>(latest));
    return text;
  }

 private:
  static long long ns(const timespec& t) { return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec; }
  void run() {
    struct sched_param param {};
    param.sched_priority = 30;
    fifo_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    CPU_SET(cpu_, &cpus);
    pinned_ = pthread_setaffinity_np(pthread_self(), sizeof cpus, &cpus) == 0;
    constexpr long long kPeriodNs = 5'000'000;
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    long long due = ns(now);
    while (!stop_) {
      due += kPeriodNs;
      const timespec until{static_cast<time_t>(due / 1'000'000'000LL), static_cast<long>(due % 1'000'000'000LL)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr);
      timespec woke{}, wall{};
      clock_gettime(CLOCK_MONOTONIC, &woke);
      clock_gettime(CLOCK_REALTIME, &wall);
      const long long late = ns(woke) - due;
      std::lock_guard<std::mutex> lock(mutex_);
      ++wakeups_;
      if (late > 1'000'000) stalls_.emplace_back(ns(wall) - late, late);  // (due, lateness), wall clock
      if (late > kPeriodNs) due = ns(woke);                               // no burst of catch-up wake-ups
    }
  }
  mutable std::mutex mutex_;
  std::vector<std::pair<long long, long long>> stalls_;  // late by more than 1 ms
  long wakeups_ = 0;
  int cpu_;
  bool fifo_ = false, pinned_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts once the rest is built
};

// The living processes whose parent is `parent` and whose name (/proc/PID/comm) is `name`: a
// zombie (a service fgctl's fault injector has just killed, not yet reaped) takes a signal without
// dying of it, and would count as a death from outside that never was.
std::vector<pid_t> children_named(pid_t parent, const std::string& name) {
  std::vector<pid_t> found;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", error)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    // /proc/PID/stat: "pid (comm) state ppid ..."; comm may hold spaces and parentheses.
    const std::string stat = read_file("/proc/" + pid + "/stat");
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close < open) continue;
    std::istringstream rest(stat.substr(close + 1));
    char state = 0;
    long ppid = 0;
    if (rest >> state >> ppid && ppid == parent && state != 'Z' && state != 'X' &&
        stat.substr(open + 1, close - open - 1) == name)
      found.push_back(static_cast<pid_t>(std::stol(pid)));
  }
  return found;
}

// Sends the chaos's signal to one fg_<service> child of fgctl (drawn by `pick` among them) at its
// point of the flight; false when the run ended first.
bool deliver_chaos(const Chaos& chaos, pid_t fgctl, const std::string& dir, unsigned pick) {
  using Clock = std::chrono::steady_clock;
  auto ended = [&] {
    siginfo_t info{};
    return waitid(P_PID, static_cast<id_t>(fgctl), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid == fgctl;
  };
  std::optional<Clock::time_point> record_began;
  for (;;) {
    if (ended()) return false;
    const std::uintmax_t bytes = record_bytes(dir);
    if (bytes > 0 && !record_began) record_began = Clock::now();
    const bool due = chaos.after_bytes > 0
                         ? bytes >= chaos.after_bytes
                         : record_began && Clock::now() - *record_began >= std::chrono::duration<double>(chaos.after_s);
    if (due) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  const std::vector<pid_t> victims = children_named(fgctl, "fg_" + chaos.service);
  if (victims.empty()) return false;
  const pid_t victim = victims[pick % victims.size()];
  if (kill(victim, chaos.signal) != 0) return false;
  if (chaos.signal == SIGSTOP) {
    std::this_thread::sleep_for(std::chrono::duration<double>(chaos.stop_s));
    kill(victim, SIGCONT);
  }
  return true;
}

Outcome run_trial(const Trial& t, const std::string& dir) {
  Outcome o;
  const int domain = kFirstDomain + t.id % kDomains;
  const std::string shell_command = std::string("exec ") + FG_NETNS_RUN + " " + FG_FGCTL +
                                    " run --quiet --no-figures --json --mode " + t.mode + " --domain " +
                                    std::to_string(domain) + " --scenario " + t.scenario_path + " --out " + dir +
                                    " --timeout-s 240 " + t.flags + " > " + dir + ".stdout 2> " + dir + ".stderr";
  std::filesystem::create_directories(std::filesystem::path(dir).parent_path());
  // netns_run.sh, unshare and sh each exec the next: the child's pid is fgctl's, the services are its children.
  const pid_t fgctl = fork();
  if (fgctl < 0) return o;
  if (fgctl == 0) {
    const rlimit no_core{0, 0};  // a SIGSEGV'd service leaves no core file behind
    setrlimit(RLIMIT_CORE, &no_core);
    execl("/bin/sh", "sh", "-c", shell_command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (t.chaos) o.chaos_delivered = deliver_chaos(*t.chaos, fgctl, dir, t.seed);
  int status = 0;
  waitpid(fgctl, &status, 0);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.output = read_file(dir + ".stderr") + read_file(dir + ".stdout");  // why it failed, or its JSON
  fg::record::RunSummary summary;
  if (!google::protobuf::util::JsonStringToMessage(read_file(dir + "/summary.json"), &summary).ok()) return o;
  if (t.chaos && o.chaos_delivered)
    for (const auto& event : summary.service_events()) {
      if (event.service().rfind(t.chaos->service, 0) != 0) continue;
      o.chaos_death_listed = event.exit().find("signal " + std::to_string(t.chaos->signal) + " ") != std::string::npos;
      o.chaos_restarted = event.restarted_at_s().has_number_value();
    }
  o.violations = summary.safety().violations();
  o.steps = summary.steps();
  if (summary.targets_size() > 0) {
    const auto& last = summary.targets(summary.targets_size() - 1);
    o.final_error_m = last.final_error_m();
    o.reached_final = !last.reached_at_s().has_null_value() && last.final_error_m() <= kReachTolerance;
  }
  // trajectory.csv: the source of each step's command is column 14.
  std::ifstream csv(dir + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string field;
    for (int c = 0; c <= 14 && std::getline(fields, field, ','); ++c) {
    }
    o.fallback_steps += field == "fallback";
    o.degraded_steps += field == "psc";
    o.nmpc_steps += field == "nmpc";
  }
  // The record: which steps got a command, and when the governor wrote each (its source time; the
  // recorder's take times would add the recorder's own polling to the gap).
  std::map<long, long long> command_written, state_written;
  std::map<long, double> governor_step_s;
  long last_state = -1;
  try {
    fg::record::RecordReader reader(dir + "/record.fgrec");
    fg::record::Sample sample;
    while (reader.next(&sample)) {
      // Each command's first writing, but command 0's last: the plant writes state 0 until every
      // reader has it, and the governor answers each; the flight's clock starts with the last answer.
      const long command = sample.has_control_command() ? sample.control_command().seq() : -1;
      if (sample.has_control_command() && (command == 0 || !command_written.count(command)))
        command_written[command] = sample.source_time_ns() > 0 ? sample.source_time_ns() : sample.receive_time_ns();
      if (sample.has_plant_state()) {
        last_state = std::max<long>(last_state, sample.plant_state().seq());
        state_written.emplace(sample.plant_state().seq(), sample.source_time_ns());
      }
      if (sample.has_governor_status())
        governor_step_s.emplace(sample.governor_status().seq(), sample.governor_status().total_time_s());
    }
  } catch (const std::exception&) {
    return o;
  }
  // Steps the plant stepped without the governor's command (its own count: the recorder may miss a sample).
  const std::string plant_log = read_file(dir + "/logs/plant_sim.log");
  const std::string marker = " steps without a command in time";
  const auto at = plant_log.rfind(marker);
  if (at == std::string::npos) o.steps_without_command = last_state + 1;
  else o.steps_without_command = std::stol(plant_log.substr(plant_log.rfind(' ', at - 1) + 1));
  if (t.mode == "realtime")
    for (auto it = command_written.begin(); it != command_written.end() && std::next(it) != command_written.end();
         ++it) {
      const double gap = 1e-9 * static_cast<double>(std::next(it)->second - it->second);
      if (gap > 1.5 * kTs) o.gaps_over.emplace_back(it->second, std::next(it)->second);
      if (gap <= o.max_command_gap_s) continue;
      o.max_command_gap_s = gap;
      const long k = std::next(it)->first;
      o.gap_state_interval_s = state_written.count(k) && state_written.count(it->first)
                                   ? 1e-9 * static_cast<double>(state_written[k] - state_written[it->first])
                                   : 0.0;
      o.gap_governor_step_s = governor_step_s.count(k) ? governor_step_s[k] : 0.0;
      o.gap_at_s = static_cast<double>(k) * kTs;
      o.gap_window_ns = {it->second, std::next(it)->second};
    }
  o.completed = o.exit_code == 0 || o.exit_code == 4;
  return o;
}

// FG_FAULT_VENDORS: "mixed" (the default: each process's vendor drawn on its own, so that the suite
// flies both vendors and systems that mix them), "cyclonedds" or "fastdds" (every process).
std::string vendor_choice() {
  const char* s = std::getenv("FG_FAULT_VENDORS");
  const std::string choice = s ? s : "mixed";
  if (choice != "mixed" && choice != "cyclonedds" && choice != "fastdds")
    throw std::invalid_argument("FG_FAULT_VENDORS must be mixed, cyclonedds or fastdds, not '" + choice + "'");
  return choice;
}

// The DDS vendor of fgctl (its recorder and mission) and of each service, drawn after the faults, so
// that a seed's faults are the ones it drew before vendors were drawn.
void draw_vendors(std::mt19937* random, Trial* t) {
  static const char* const kVendors[] = {"cyclonedds", "fastdds"};
  static const char* const kFlags[] = {"--dds-vendor", "--plant-vendor", "--perception-vendor", "--governor-vendor",
                                       "--nmpc-vendor"};
  const std::string choice = vendor_choice();
  for (const char* flag : kFlags) {
    const std::string vendor = choice == "mixed" ? kVendors[std::uniform_int_distribution<int>(0, 1)(*random)] : choice;
    t->vendors.push_back(vendor);
    t->flags += std::string(" ") + flag + " " + vendor;
  }
  // DDS Security where the vendors allow it: every service on one vendor (docs/SECURITY.md).
  if (std::adjacent_find(t->vendors.begin(), t->vendors.end(), std::not_equal_to<>()) != t->vendors.end())
    t->flags += " --insecure";
}

// One random trial: one or two faults, each at a random time while the mission flies, cleared
// before the final target's phase ends; then the vendors.
Trial random_trial(int id, const std::string& mode, unsigned seed) {
  std::mt19937 random(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(random); };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(random); };
  Trial t;
  t.id = id;
  t.mode = mode;
  t.seed = seed;
  t.scenario_path = scenario("tests/faults/fault_fig3");
  const int deadline_ms = mode == "lockstep" ? kLockstepDeadlineMs : kRealTimeDeadlineMs;
  if (mode == "lockstep") t.flags += " --nmpc-deadline-ms " + std::to_string(kLockstepDeadlineMs);
  // The nmpc's injected faults act from `at` for 0.5..2 s of simulated time, so that they clear
  // within the final target's phase like the other faults do.
  auto window = [&](double at) {
    char text[48];
    std::snprintf(text, sizeof text, " --inject-window %.2f-%.2f", at, at + uniform(0.5, 2.0));
    return std::string(text);
  };
  const int count = 1 + pick(2);
  bool nmpc_injection = false;
  for (int i = 0; i < count; ++i) {
    const double at = uniform(1.0, 9.0);
    char spec[128];
    const int draw = pick(12);
    if (draw >= 9) {  // from outside, by pid: at most one per trial
      spec[0] = '\0';
      if (t.chaos) continue;
      static const char* const kServices[] = {"nmpc", "perception", "governor"};
      static const int kSignals[] = {SIGKILL, SIGSEGV, SIGSTOP};
      Chaos chaos;
      chaos.signal = kSignals[draw - 9];
      chaos.service = kServices[pick(3)];
      if (chaos.signal == SIGSTOP) chaos.stop_s = uniform(0.2, 3.0);
      // The flight's 1..9 s: in real time as wall-clock time after the record began; in lockstep as
      // the record's size then (fault_fig3's record grows by about 38 kB a simulated second).
      if (mode == "lockstep") chaos.after_bytes = static_cast<std::uintmax_t>(38e3 * at);
      else chaos.after_s = at;
      t.kinds.push_back(std::string("from outside: SIG") + sigabbrev_np(chaos.signal) + " " + chaos.service);
      t.chaos = chaos;
      continue;
    }
    switch (draw) {
      case 0:
        std::snprintf(spec, sizeof spec, " --fault kill:nmpc@%.2f --nmpc-replicas 2", at);
        t.kinds.push_back("kill nmpc (1 of 2 replicas)");
        break;
      case 1:
        std::snprintf(spec, sizeof spec, " --fault restart:nmpc@%.2f+%.2f", at, uniform(0.2, 2.0));
        t.kinds.push_back("restart nmpc");
        break;
      case 2:
        std::snprintf(spec, sizeof spec, " --fault freeze:nmpc@%.2f+%.2f", at, uniform(0.2, 1.5));
        t.kinds.push_back("freeze nmpc");
        break;
      case 3:
        std::snprintf(spec, sizeof spec, " --fault restart:perception@%.2f", at);
        t.kinds.push_back("restart perception");
        break;
      case 4:  // in real time a frozen governor means steps without a command: that is the plant's failsafe, not tested
               // here
        if (mode == "lockstep") {
          std::snprintf(spec, sizeof spec, " --fault freeze:governor@%.2f+%.2f", at, uniform(0.05, 0.5));
          t.kinds.push_back("freeze governor");
        } else {
          std::snprintf(spec, sizeof spec, " --fault freeze:perception@%.2f+%.2f", at, uniform(0.2, 1.5));
          t.kinds.push_back("freeze perception");
        }
        break;
      case 5: {
        if (nmpc_injection) {
          spec[0] = '\0';
          break;
        }
        nmpc_injection = true;
        const int least_ms = pick(10);  // each draw in its own statement: a seed gives the same trials on any compiler
        const std::string active = window(at);
        std::snprintf(spec, sizeof spec, " --inject-latency-ms %d-%d --inject-seed %u%s", least_ms, deadline_ms * 4 / 3,
                      seed % 100000, active.c_str());  // up to 4/3 of the deadline: some answers late
        t.kinds.push_back("nmpc latency");
        break;
      }
      case 6: {
        if (nmpc_injection) {
          spec[0] = '\0';
          break;
        }
        nmpc_injection = true;
        const double probability = uniform(0.01, 0.1);
        const std::string active = window(at);
        std::snprintf(spec, sizeof spec, " --inject-drop %.2f --inject-seed %u%s", probability, seed % 100000,
                      active.c_str());
        t.kinds.push_back("nmpc drops");
        break;
      }
      case 7: {
        if (nmpc_injection) {
          spec[0] = '\0';
          break;
        }
        nmpc_injection = true;
        static const char* const kKinds[] = {"nan", "seq", "collide"};
        const char* kind = kKinds[pick(3)];
        const double probability = uniform(0.02, 0.2);
        const std::string active = window(at);
        std::snprintf(spec, sizeof spec, " --inject-corrupt %.2f:%s --inject-seed %u%s", probability, kind,
                      seed % 100000, active.c_str());
        t.kinds.push_back(std::string("nmpc corrupt ") + kind);
        break;
      }
      default:
        std::snprintf(spec, sizeof spec, " --fault kill:nmpc@%.2f", at);
        t.kinds.push_back("kill nmpc (degraded mode)");
        break;
    }
    t.flags += spec;
  }
  // A signal from outside goes to a service no planned fault of the trial acts on: a planned kill
  // and a signal to the same process race, and the death is then the planned one (not listed as
  // from outside) or the signal's, by luck.
  if (t.chaos) {
    std::set<std::string> planned;
    for (const char* action : {"kill:", "restart:", "freeze:"})
      for (std::size_t at = t.flags.find(action); at != std::string::npos; at = t.flags.find(action, at + 1)) {
        const std::size_t begin = at + std::strlen(action), end = t.flags.find('@', begin);
        if (end != std::string::npos) planned.insert(t.flags.substr(begin, end - begin));
      }
    if (planned.count(t.chaos->service) != 0) {
      const std::string old_kind =
          std::string("from outside: SIG") + sigabbrev_np(t.chaos->signal) + " " + t.chaos->service;
      t.kinds.erase(std::remove(t.kinds.begin(), t.kinds.end(), old_kind), t.kinds.end());
      std::optional<std::string> other;
      for (const char* service : {"nmpc", "perception", "governor"})
        if (!other && planned.count(service) == 0) other = service;
      if (other) {
        t.chaos->service = *other;
        t.kinds.push_back(std::string("from outside: SIG") + sigabbrev_np(t.chaos->signal) + " " + *other);
      } else {
        t.chaos.reset();
      }
    }
  }
  draw_vendors(&random, &t);
  return t;
}

std::string describe(const Chaos& c) {
  char text[128];
  std::snprintf(text, sizeof text, " [from outside: SIG%s fg_%s", sigabbrev_np(c.signal), c.service.c_str());
  std::string out = text;
  if (c.signal == SIGSTOP) out += " for " + std::to_string(c.stop_s).substr(0, 4) + " s";
  if (c.after_bytes > 0) out += " once the record holds " + std::to_string(c.after_bytes / 1000) + " kB]";
  else out += " " + std::to_string(c.after_s).substr(0, 4) + " s after the record began]";
  return out;
}

using WakeupProbes = std::vector<std::unique_ptr<WakeupProbe>>;  // one per CPU

// The largest stall any CPU's probe saw within [from_ns, to_ns], s.
double machine_stall_within(const WakeupProbes& probes, long long from_ns, long long to_ns) {
  double largest = 0.0;
  for (const auto& probe : probes) largest = std::max(largest, probe->largest_stall_within(from_ns, to_ns));
  return largest;
}

// A real-time trial's gaps against the machine's stalls seen meanwhile.
void weigh_against_machine(const WakeupProbes& probes, Outcome* o) {
  o->gap_machine_stall_s = machine_stall_within(probes, o->gap_window_ns.first, o->gap_window_ns.second);
  for (const auto& [from, to] : o->gaps_over)
    o->gaps_over_beyond_stalls +=
        1e-9 * static_cast<double>(to - from) - machine_stall_within(probes, from, to) > 1.5 * kTs;
}

// Runs `trials` in `parallel` workers; each trial's namespace and domain are its own. With a
// `probes`, each trial's gaps are weighed against the machine's stalls.
std::vector<Outcome> run_all(const std::vector<Trial>& trials, const std::string& root, int parallel,
                             const WakeupProbes* probes = nullptr) {
  std::vector<Outcome> outcomes(trials.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < trials.size();) {
      outcomes[i] = run_trial(trials[i], root + "/trial" + std::to_string(trials[i].id));
      if (probes) weigh_against_machine(*probes, &outcomes[i]);
      std::lock_guard<std::mutex> lock(print);
      std::printf(
          "trial %2d %-8s seed %10u exit %d violations %ld no-command %ld gap %.3f s (states %.3f, step %.3f, "
          "machine stall %.3f, at %.2f s) "
          "fallback %ld degraded %ld final r* %s (%.3f m):%s\n",
          trials[i].id, trials[i].mode.c_str(), trials[i].seed, outcomes[i].exit_code, outcomes[i].violations,
          outcomes[i].steps_without_command, outcomes[i].max_command_gap_s, outcomes[i].gap_state_interval_s,
          outcomes[i].gap_governor_step_s, outcomes[i].gap_machine_stall_s, outcomes[i].gap_at_s,
          outcomes[i].fallback_steps, outcomes[i].degraded_steps, outcomes[i].reached_final ? "reached" : "NOT reached",
          outcomes[i].final_error_m,
          (trials[i].flags + (trials[i].chaos
                                  ? describe(*trials[i].chaos) +
                                        (outcomes[i].chaos_delivered ? "" : " (not delivered: the run ended first)")
                                  : ""))
              .c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> workers;
  for (int w = 0; w < parallel; ++w) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  return outcomes;
}

std::string output_root(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("fault_suite_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

unsigned suite_seed() {
  if (const char* s = std::getenv("FG_FAULT_SEED")) return static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  return static_cast<unsigned>(std::random_device{}());
}

int env_int(const char* name, int fallback) {
  const char* s = std::getenv(name);
  return s ? std::atoi(s) : fallback;
}

// The randomised fault suite: 50 lockstep and 10 real-time trials (FG_FAULT_LOCKSTEP_TRIALS /
// FG_FAULT_REALTIME_TRIALS), a new seed each run unless FG_FAULT_SEED is set; one table.
TEST(FaultSuite, RandomisedTrialsStaySafeAndReachTheFinalTarget) {
  const unsigned seed = suite_seed();
  const int lockstep = env_int("FG_FAULT_LOCKSTEP_TRIALS", 50), realtime = env_int("FG_FAULT_REALTIME_TRIALS", 10);
  std::printf("fault suite: seed %u (FG_FAULT_SEED=%u repeats it), %d lockstep + %d real-time trials\n", seed, seed,
              lockstep, realtime);
  std::mt19937 seeds(seed);
  std::vector<Trial> lockstep_trials, realtime_trials;
  for (int i = 0; i < lockstep; ++i) lockstep_trials.push_back(random_trial(i, "lockstep", seeds()));
  for (int i = 0; i < realtime; ++i) realtime_trials.push_back(random_trial(lockstep + i, "realtime", seeds()));
  const std::string root = output_root("random");
  // Lockstep trials two at a time (2 cores); real-time ones one at a time, so that the wall clock
  // measures the system and not a queue for the CPU.
  std::vector<Outcome> outcomes = run_all(lockstep_trials, root, 2);
  std::string probe_summary;
  std::vector<Outcome> rt;
  {
    WakeupProbes probes;
    for (int cpu = 0; cpu < std::min(8, static_cast<int>(std::thread::hardware_concurrency())); ++cpu)
      probes.push_back(std::make_unique<WakeupProbe>(cpu));
    rt = run_all(realtime_trials, root, 1, &probes);
    for (const auto& probe : probes) probe_summary += (probe_summary.empty() ? "" : "; ") + probe->summary();
  }
  outcomes.insert(outcomes.end(), rt.begin(), rt.end());
  std::vector<Trial> trials = lockstep_trials;
  trials.insert(trials.end(), realtime_trials.begin(), realtime_trials.end());

  // Asserted: completion, safety, the final r*, and (lockstep, where it is the system's logic and not
  // the machine's timing) a command for every step. In real time the steps without a command and
  // the command gap are timings on a shared 2-core machine: counted and reported, never asserted
  // (a 150 ms stall of the governor process before any fault was seen once).
  std::map<std::string, int> kinds;
  std::map<std::string, int> vendor_processes, systems;  // processes on each vendor; trials all on one, or mixed
  std::vector<std::string> failures;  // reported after the table, so that the end of a long log names them
  long violations = 0, without_command_lockstep = 0, without_command_realtime = 0, fallback = 0, degraded = 0,
       reached = 0, failed_runs = 0, gaps_over = 0, gaps_over_beyond_stalls = 0, chaos_drawn = 0, chaos_delivered = 0,
       chaos_deaths = 0, chaos_deaths_listed = 0, chaos_restarts = 0, without_command_governor_down = 0,
       governor_down_trials = 0, realtime_timed = 0;
  double gap = 0.0, gap_state_interval = 0.0, gap_governor_step = 0.0, gap_machine_stall = 0.0, gap_at = 0.0;
  std::string gap_trial;  // the faults of the trial with the largest gap
  for (std::size_t i = 0; i < trials.size(); ++i) {
    for (const auto& k : trials[i].kinds) ++kinds[k];
    const auto& v = trials[i].vendors;
    for (const auto& vendor : v) ++vendor_processes[vendor];
    const bool one_vendor = std::all_of(v.begin(), v.end(), [&](const std::string& x) { return x == v.front(); });
    if (!v.empty()) ++systems[one_vendor ? "all " + v.front() : "mixed"];
    const Outcome& o = outcomes[i];
    const bool realtime_trial = trials[i].mode == "realtime";
    const std::optional<Chaos>& chaos = trials[i].chaos;
    // A governor dead or stopped from outside: its steps without a command are the plant failsafe's
    // by design (in lockstep after the 2 s command timeout), counted apart from the timings below.
    const bool governor_from_outside = chaos && o.chaos_delivered && chaos->service == "governor";
    failed_runs += !o.completed;
    violations += std::max(o.violations, 0L);
    if (governor_from_outside) {
      without_command_governor_down += o.steps_without_command;
      ++governor_down_trials;
    } else {
      (realtime_trial ? without_command_realtime : without_command_lockstep) += o.steps_without_command;
    }
    fallback += o.fallback_steps;
    degraded += o.degraded_steps;
    reached += o.reached_final;
    if (!governor_from_outside && o.max_command_gap_s > gap) {
      gap = o.max_command_gap_s;
      gap_state_interval = o.gap_state_interval_s;
      gap_governor_step = o.gap_governor_step_s;
      gap_machine_stall = o.gap_machine_stall_s;
      gap_at = o.gap_at_s;
      gap_trial = "trial " + std::to_string(trials[i].id) + ":" + trials[i].flags + (chaos ? describe(*chaos) : "");
    }
    realtime_timed += realtime_trial && !governor_from_outside;
    gaps_over += realtime_trial && !governor_from_outside && o.max_command_gap_s > 1.5 * kTs;
    gaps_over_beyond_stalls += realtime_trial && !governor_from_outside && o.gaps_over_beyond_stalls > 0;
    const std::string trial = "trial " + std::to_string(trials[i].id) + " (" + trials[i].mode + "," + trials[i].flags +
                              (chaos ? describe(*chaos) : "") + "): ";
    const bool chaos_death = chaos && o.chaos_delivered && chaos->signal != SIGSTOP;
    chaos_drawn += chaos.has_value();
    chaos_delivered += o.chaos_delivered;
    chaos_deaths += chaos_death;
    // Listed always; started again within the flight in real time (a lockstep flight may end inside
    // the supervisor's 200 ms backoff: counted).
    chaos_deaths_listed += chaos_death && o.chaos_death_listed;
    chaos_restarts += chaos_death && o.chaos_restarted;
    if (chaos_death && !o.chaos_death_listed)
      failures.push_back(trial + "summary.json does not list the death from outside");
    if (chaos_death && realtime_trial && !o.chaos_restarted)
      failures.push_back(trial + "summary.json does not list the restart of the service killed from outside");
    if (!o.completed)
      failures.push_back(trial + "did not complete, exit " + std::to_string(o.exit_code) + "; its output ends\n" +
                         tail(o.output, 8));
    if (o.violations != 0) failures.push_back(trial + std::to_string(o.violations) + " constraint violations");
    if (!realtime_trial && o.steps_without_command != 0 && !governor_from_outside)
      failures.push_back(trial + std::to_string(o.steps_without_command) + " steps without a command");
    if (!o.reached_final)
      failures.push_back(trial + "final r* not reached, final error " + std::to_string(o.final_error_m) + " m");
  }
  std::ostringstream table;
  table << "| figure | value |\n|---|---|\n";
  table << "| suite seed | " << seed << " |\n";
  table << "| trials (lockstep + real time) | " << trials.size() << " (" << lockstep << " + " << realtime << ") |\n";
  for (const auto& [kind, n] : kinds) table << "| faults: " << kind << " | " << n << " |\n";
  table << "| DDS vendors (fgctl and the four services, each drawn per trial; FG_FAULT_VENDORS=" << vendor_choice()
        << ") | processes:";
  for (const auto& [vendor, n] : vendor_processes) table << " " << vendor << " " << n;
  table << "; trials:";
  for (const auto& [system, n] : systems) table << " " << system << " " << n;
  table << " |\n";
  table << "| faults from outside (a signal by pid) delivered while the run flew | " << chaos_delivered << " of "
        << chaos_drawn << " drawn (the rest: the lockstep flight ended before their time) |\n";
  table << "| deaths from outside (SIGKILL, SIGSEGV): listed in summary.json / the service started again within the "
           "flight | "
        << chaos_deaths_listed << " / " << chaos_restarts << " of " << chaos_deaths << " |\n";
  table << "| runs that did not complete | " << failed_runs << " |\n";
  table << "| constraint violations | " << violations << " |\n";
  table << "| steps without a command, lockstep | " << without_command_lockstep << " |\n";
  table << "| steps without a command, real time (timing: reported, not asserted) | " << without_command_realtime
        << " |\n";
  table << "| steps without a command in the trials whose governor was killed or stopped from outside (the plant's "
           "failsafe; left out of the rows around) | "
        << without_command_governor_down << " in " << governor_down_trials << " trials |\n";
  table << "| max command gap, real time (between the governor's writes) | " << gap * 1e3
        << " ms (1.5 Ts = " << 1.5 * kTs * 1e3 << " ms) |\n";
  table << "| the largest gap's plant state interval / governor step (state taken → command written) | "
        << gap_state_interval * 1e3 << " ms / " << gap_governor_step * 1e3 << " ms (Ts = " << kTs * 1e3
        << " ms, NMPC deadline " << kRealTimeDeadlineMs << " ms) |\n";
  table << "| the largest gap: when, and its trial's faults | t = " << gap_at << " s; " << gap_trial << " |\n";
  table << "| the largest gap's machine stall (the wake-up probes' largest lateness within it, any CPU) | "
        << gap_machine_stall * 1e3 << " ms |\n";
  table << "| real-time trials with a gap over 1.5 Ts | " << gaps_over << " of " << realtime_timed << " |\n";
  table << "| real-time trials with a gap over 1.5 Ts even without the machine's stall within it | "
        << gaps_over_beyond_stalls << " of " << realtime_timed << " |\n";
  table << "| the machine during the real-time trials (wake-up probes: one per CPU, SCHED_FIFO 30, above the loop, 5 "
           "ms periods) | "
        << probe_summary << " |\n";
  table << "| fallback steps (POSS) | " << fallback << " |\n";
  table << "| degraded-mode steps (ERG+PSC) | " << degraded << " |\n";
  table << "| trials that reached the final r* within 0.05 m | " << reached << " of " << trials.size() << " |\n";
  std::printf("\n%s", table.str().c_str());
  const char* path = std::getenv("FG_FAULT_TABLE");
  const std::string file = path ? path : std::string(FG_FAULT_TABLE_FILE);
  std::ofstream(file) << table.str();
  std::printf("table written to %s\n", file.c_str());
  for (const std::string& failure : failures) ADD_FAILURE() << failure;
  if (failures.empty()) std::filesystem::remove_all(root);
  else std::printf("%zu failure(s); the trials' outputs are kept in %s\n", failures.size(), root.c_str());
}

// The NMPC killed at t = 2 s and never restarted: collision-free; with the degraded mode every
// admissible target is still reached (and the final r*); without it v is held where it was.
TEST(FaultSuite, NmpcKilledAtTwoSecondsDegradedModeReachesEveryTarget) {
  const std::string root = output_root("killed_degraded");
  Trial t;
  t.mode = "lockstep";
  t.scenario_path = scenario("deploy/scenarios/paper_fig3_long");
  t.flags = "--fault kill:nmpc@2";
  const Outcome o = run_trial(t, root + "/run");
  ASSERT_TRUE(o.completed) << o.output;
  EXPECT_EQ(o.violations, 0);
  EXPECT_EQ(o.steps_without_command, 0);
  EXPECT_GT(o.degraded_steps, 0);
  fg::record::RunSummary s;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(root + "/run/summary.json"), &s).ok());
  for (const auto& target : s.targets()) {
    EXPECT_FALSE(target.reached_at_s().has_null_value()) << "target [" << target.r(0) << ", " << target.r(1) << "]";
    EXPECT_LE(target.final_error_m(), kReachTolerance) << "target [" << target.r(0) << ", " << target.r(1) << "]";
  }
  if (!HasFailure()) std::filesystem::remove_all(root);
}

TEST(FaultSuite, NmpcKilledAtTwoSecondsWithoutDegradedModeHoldsASafeV) {
  const std::string root = output_root("killed_held");
  Trial t;
  t.id = 1;
  t.mode = "lockstep";
  t.scenario_path = scenario("deploy/scenarios/paper_fig3");
  t.flags = "--fault kill:nmpc@2 --degraded-mode off --duration 10";
  const Outcome o = run_trial(t, root + "/run");
  ASSERT_TRUE(o.completed) << o.output;
  EXPECT_EQ(o.violations, 0);
  EXPECT_EQ(o.steps_without_command, 0);
  EXPECT_EQ(o.degraded_steps, 0);
  // From the kill on, every step is the POSS fallback with v(k) = v(k−1).
  std::ifstream csv(root + "/run/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> v_after_kill;
  int fallback_after_kill = 0, steps_after_kill = 0;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::vector<std::string> f;
    for (std::string field; f.size() <= 14 && std::getline(fields, field, ',');) f.push_back(field);
    if (std::stod(f[1]) < 2.5) continue;  // the kill is noticed within a step or two
    ++steps_after_kill;
    fallback_after_kill += f[14] == "fallback";
    v_after_kill.push_back(f[10] + "," + f[11]);
  }
  ASSERT_GT(steps_after_kill, 0);
  EXPECT_EQ(fallback_after_kill, steps_after_kill);
  EXPECT_EQ(std::count(v_after_kill.begin(), v_after_kill.end(), v_after_kill.front()),
            static_cast<long>(v_after_kill.size()))
      << "v moved after the NMPC died";
  if (!HasFailure()) std::filesystem::remove_all(root);
}

// Two NMPC replicas, one killed mid-flight: the other answers, no fallback step at all.
// Found by the randomised suite (seed 118564217, trial 59, in real time): the NMPC killed while the
// vehicle accelerates to its |ẏ| bound. POSS flew the last accepted ξ, whose nodes kept the NMPC's
// margin while its path between two nodes reached |ẏ| = 3.0008. In lockstep the kill at 0.95 s gives
// the same run every time; line 23 now also checks ξ between its nodes (trajectory_bounds.h).
TEST(FaultSuite, NmpcKilledNearTheSpeedBoundStaysInsideBetweenSamples) {
  const std::string root = output_root("killed_at_speed");
  Trial t;
  t.mode = "lockstep";
  t.scenario_path = scenario("tests/faults/fault_fig3");
  t.flags = "--nmpc-deadline-ms 300 --fault kill:nmpc@0.95";
  const Outcome o = run_trial(t, root + "/run");
  ASSERT_TRUE(o.completed) << o.output;
  EXPECT_EQ(o.violations, 0);
  EXPECT_EQ(o.steps_without_command, 0);
  EXPECT_TRUE(o.reached_final) << o.output;
  if (!HasFailure()) std::filesystem::remove_all(root);
}

// The nmpc's injected faults bounded by --inject-window: every answer to a request of 2..3 s dropped,
// none outside. Found by the randomised suite (seed 4286208019, trial 52, in real time): latency of
// 7..20 ms against the 15 ms deadline for the whole run cost half the steps to the fallback, and the
// final r* was 0.28 m away when the run ended; the suite's injections now clear like its other faults.
TEST(FaultSuite, InjectedDropsActOnlyInsideTheirWindow) {
  const std::string root = output_root("window");
  Trial t;
  t.id = 3;
  t.mode = "lockstep";
  t.scenario_path = scenario("tests/faults/fault_fig3");
  t.flags = "--nmpc-deadline-ms 300 --inject-drop 1 --inject-window 2-3 --inject-seed 7 --duration 6";
  const Outcome o = run_trial(t, root + "/run");
  ASSERT_TRUE(o.completed) << o.output;
  EXPECT_EQ(o.violations, 0);
  EXPECT_EQ(o.steps_without_command, 0);
  // trajectory.csv: k is column 0, the command's source column 14, the governor's decision column 15.
  std::ifstream csv(root + "/run/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  long failed_before = 0, from_nmpc_inside = 0, failed_inside = 0, failed_after = 0;
  std::optional<long> first_nmpc_after;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::vector<std::string> f;
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    ASSERT_GT(f.size(), 15u) << line;
    const long k = std::stol(f[0]);
    const bool failed = f[15] == "fallback_solver_failed";
    if (k < 40) failed_before += failed;
    else if (k < 60) {
      from_nmpc_inside += f[14] == "nmpc";
      failed_inside += failed;
    } else {
      failed_after += failed;
      if (f[14] == "nmpc" && !first_nmpc_after) first_nmpc_after = k;
    }
  }
  EXPECT_EQ(failed_before, 0);
  EXPECT_EQ(from_nmpc_inside, 0);
  EXPECT_GT(failed_inside, 0);
  EXPECT_EQ(failed_after, 0);
  ASSERT_TRUE(first_nmpc_after.has_value()) << "the NMPC never came back after the window";
  EXPECT_LE(*first_nmpc_after, 60 + 20) << "the NMPC's commands came back more than 1 s after the window";
  if (!HasFailure()) std::filesystem::remove_all(root);
}

TEST(FaultSuite, RedundantNmpcKilledCostsNoFallbackStep) {
  const std::string root = output_root("redundant");
  Trial t;
  t.id = 2;
  t.mode = "lockstep";
  t.scenario_path = scenario("deploy/scenarios/paper_fig3");
  t.flags = "--nmpc-replicas 2 --fault kill:nmpc@3 --duration 8";
  const Outcome o = run_trial(t, root + "/run");
  ASSERT_TRUE(o.completed) << o.output;
  EXPECT_EQ(o.violations, 0);
  EXPECT_EQ(o.degraded_steps, 0);
  // Fallback steps of Algorithm 1's own (a candidate DSM < 0) may be there; none for want of the NMPC.
  fg::record::RunSummary s;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(root + "/run/summary.json"), &s).ok());
  for (const auto& [reason, n] : s.fallback_reasons())
    EXPECT_TRUE(reason.find("NMPC") == std::string::npos && reason.find("solution") == std::string::npos)
        << n << " fallback steps: " << reason;
  const std::string log = read_file(root + "/run/logs/governor.log");
  EXPECT_NE(log.find("duplicate"), std::string::npos) << log;
  if (!HasFailure()) std::filesystem::remove_all(root);
}

// The recorder (fgctl itself) frozen for 2 s once its record has begun, while the lockstep loop flies
// on without it (here its 360 steps take a tenth of a second to a second). Found by CI (suite seed
// 2440905424, trials 12, 13 and 17, fgctl on Fast DDS): a recorder descheduled for a moment behind
// a loop of ~3000 steps/s missed plant states that had left the plant's 32-sample writer history,
// so the run ended incomplete. The writers now keep 1024 samples, Fast DDS's sockets receive into
// 1 MiB as Cyclone's do, and the plant waits for every reader's acknowledgment before it goes.
class RecorderFrozen : public ::testing::TestWithParam<const char*> {};

TEST_P(RecorderFrozen, BehindALockstepLoopLosesNoStep) {
  const std::string vendor = GetParam();
  const std::string root = output_root(std::string("recorder_frozen_") + vendor);
  const std::string dir = root + "/run";
  std::filesystem::create_directories(root);
  const int domain = kFirstDomain + (vendor == "fastdds" ? 5 : 4);
  const std::string command = std::string("exec ") + FG_NETNS_RUN + " " + FG_FGCTL +
                              " run --quiet --no-figures --mode lockstep --dds-vendor " + vendor + " --domain " +
                              std::to_string(domain) + " --scenario " + scenario("tests/faults/fault_fig3") +
                              " --out " + dir + " --timeout-s 120 > " + root + "/fgctl.out 2>&1";
  // netns_run.sh, unshare and sh each exec the next: the child's pid is fgctl's.
  const pid_t fgctl = fork();
  ASSERT_GE(fgctl, 0);
  if (fgctl == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  bool exited = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!exited && std::chrono::steady_clock::now() < give_up && record_bytes(dir) < 20000) {
    exited = waitpid(fgctl, &status, WNOHANG) == fgctl;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  timespec frozen{}, thawed{};
  if (!exited) {
    kill(fgctl, SIGSTOP);
    clock_gettime(CLOCK_REALTIME, &frozen);
    std::this_thread::sleep_for(std::chrono::seconds(2));
    clock_gettime(CLOCK_REALTIME, &thawed);
    kill(fgctl, SIGCONT);
    waitpid(fgctl, &status, 0);
  }
  const std::string output = read_file(root + "/fgctl.out");
  ASSERT_FALSE(exited) << "fgctl ended before its record began:\n" << output;
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 0) << output;

  // Every state recorded, and the loop went on while the recorder was frozen.
  const auto ns = [](const timespec& t) { return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec; };
  std::set<long> states;
  long written_while_frozen = 0;
  fg::record::RecordReader reader(dir + "/record.fgrec");
  fg::record::Sample sample;
  while (reader.next(&sample)) {
    if (!sample.has_plant_state()) continue;
    states.insert(sample.plant_state().seq());
    written_while_frozen += sample.source_time_ns() > ns(frozen) && sample.source_time_ns() < ns(thawed);
  }
  EXPECT_EQ(states.size(), 361u) << "states 0..360 of the run's 18 s";
  EXPECT_GT(written_while_frozen, 100) << "fewer recorded states were written while the recorder was frozen";
  fg::record::RunSummary summary;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(dir + "/summary.json"), &summary).ok()) << output;
  EXPECT_EQ(summary.steps(), static_cast<long>(states.size()));
  if (!HasFailure()) std::filesystem::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(Vendors, RecorderFrozen, ::testing::Values("cyclonedds", "fastdds"));

}  // namespace
