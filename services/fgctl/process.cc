#include "services/fgctl/process.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace fg::fgctl {
namespace {

// fgctl's scheduling class before enter_batch_scheduling(), for its children.
struct SchedulingClass {
  int policy = SCHED_OTHER;
  struct sched_param param {};
};
SchedulingClass& services_class() {
  static SchedulingClass c;
  return c;
}

}  // namespace

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path)
    : name_(std::move(name)) {
  if (access(argv.at(0).c_str(), X_OK) != 0)
    throw std::runtime_error(name_ + ": cannot run " + argv[0] + ": " + std::strerror(errno));
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error(name_ + ": cannot write its log " + log_path + ": " + std::strerror(errno));
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const SchedulingClass scheduling = services_class();  // copied before fork: the child only makes system calls
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) {
    ::close(log);
    throw std::runtime_error(name_ + ": fork failed: " + std::strerror(errno));
  }
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent is already gone
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    // Nothing else of fgctl's goes with the service: Cyclone DDS opens its sockets without
    // close-on-exec, and a service holding fgctl's sockets would keep them bound after fgctl is gone.
    if (close_range(3, ~0U, 0) != 0)
      for (int fd = 3; fd < 1024; ++fd) ::close(fd);
    if (sched_setscheduler(0, scheduling.policy, &scheduling.param) != 0) {
      static const char kWarning[] =
          "fgctl: could not give this service fgctl's own scheduling class; it keeps SCHED_BATCH\n";
      [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kWarning, sizeof kWarning - 1);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  ::close(log);
}

bool enter_batch_scheduling() {
  SchedulingClass before;
  before.policy = sched_getscheduler(0);
  if (before.policy < 0 || sched_getparam(0, &before.param) != 0) return false;
  const struct sched_param batch {};
  if (sched_setscheduler(0, SCHED_BATCH, &batch) != 0) return false;
  if (before.policy != SCHED_BATCH) services_class() = before;
  return true;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) stop(std::chrono::milliseconds(1000));
}

void ChildProcess::reap(int status, const struct rusage& usage) {
  exited_ = true;
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  peak_rss_mb_ = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
}

bool ChildProcess::running() {
  if (exited_) return false;
  int status = 0;
  struct rusage usage {};
  const pid_t r = wait4(pid_, &status, WNOHANG, &usage);
  if (r == pid_) reap(status, usage);
  return !exited_;
}

int ChildProcess::exit_code() const { return exit_code_; }

void ChildProcess::signal(int signal_number) {
  if (!exited_) ::kill(pid_, signal_number);
}

int ChildProcess::stop(std::chrono::milliseconds grace) {
  if (!running()) return exit_code_;
  ::kill(pid_, SIGTERM);
  const auto until = std::chrono::steady_clock::now() + grace;
  while (running() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (running()) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    struct rusage usage {};
    if (wait4(pid_, &status, 0, &usage) == pid_) reap(status, usage);
  }
  return exit_code_;
}

std::optional<CpuUse> read_cpu_use(pid_t pid) {
  namespace fs = std::filesystem;
  CpuUse use;
  clockid_t clock = 0;
  timespec on_cpu{};
  if (pid <= 0 || clock_getcpuclockid(pid, &clock) != 0 || clock_gettime(clock, &on_cpu) != 0) return std::nullopt;
  use.on_cpu_ns = static_cast<std::int64_t>(on_cpu.tv_sec) * 1'000'000'000 + on_cpu.tv_nsec;
  std::error_code error;
  fs::directory_iterator thread(fs::path("/proc") / std::to_string(pid) / "task", error);
  for (; !error && thread != fs::directory_iterator(); thread.increment(error)) {
    std::ifstream status(thread->path() / "status");  // gone if the thread ended meanwhile: not counted
    for (std::string key; status >> key;) {
      if (key == "voluntary_ctxt_switches:" || key == "nonvoluntary_ctxt_switches:") {
        std::int64_t n = 0;
        if (status >> n) use.context_switches += n;
      }
    }
  }
  if (error) return std::nullopt;
  return use;
}

}  // namespace fg::fgctl
