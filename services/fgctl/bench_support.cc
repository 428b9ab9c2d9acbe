#include "services/fgctl/bench_support.h"

#include "common/cli/args.h"

#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fg::fgctl::bench {

Machine this_machine() {
  Machine m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      m.cpu = line.substr(line.find(':') + 2);
      break;
    }
  if (m.cpu.empty()) m.cpu = "unknown CPU";
  m.cores = std::thread::hardware_concurrency();
  utsname u{};
  m.kernel = uname(&u) == 0 ? std::string(u.sysname) + " " + u.release : "unknown kernel";
#if defined(__clang__)
  m.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  m.compiler = "GCC " __VERSION__;
#else
  m.compiler = "unknown compiler";
#endif
#ifdef NDEBUG
  m.build = "optimised (NDEBUG)";
#else
  m.build = "debug (assertions on)";
#endif
  return m;
}

std::string describe(const Machine& m) {
  return m.cpu + ", " + std::to_string(m.cores) + " cores, " + m.kernel + ", " + m.compiler + ", " + m.build;
}

Progress::Progress(std::string label, int runs, bool enabled)
    : label_(std::move(label)), runs_(std::max(runs, 1)), enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

std::function<void(int, int)> Progress::run(int index, const std::string& name) {
  index_ = index;
  name_ = name;
  if (enabled_ && !tty_) std::fprintf(stderr, "%s: run %d/%d: %s\n", label_.c_str(), index + 1, runs_, name.c_str());
  if (!enabled_ || !tty_) return {};
  draw(static_cast<double>(index) / runs_, name);
  return [this](int k, int steps) {
    const double within = steps > 0 ? static_cast<double>(k) / steps : 1.0;
    char detail[160];
    std::snprintf(detail, sizeof detail, "%s, step %d/%d", name_.c_str(), k, steps);
    draw((index_ + within) / runs_, detail);
  };
}

void Progress::draw(double fraction, const std::string& detail) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::fprintf(stderr, "\r%s [%s%s] %3d%%  run %d/%d: %-40s", label_.c_str(), std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), static_cast<int>(std::lround(100 * fraction)), index_ + 1,
               runs_, detail.c_str());
  std::fflush(stderr);
}

void Progress::done() {
  if (!enabled_) return;
  if (tty_) {
    index_ = runs_ - 1;
    draw(1.0, "done");
    std::fprintf(stderr, "\n");
  } else {
    std::fprintf(stderr, "%s: %d runs done\n", label_.c_str(), runs_);
  }
}

bool reset_peak_rss() {
  std::ofstream clear("/proc/self/clear_refs");
  if (!clear) return false;
  clear << "5";  // 5: reset the peak RSS to the current RSS (proc(5), /proc/pid/clear_refs)
  clear.flush();
  return static_cast<bool>(clear);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

namespace {

std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) throw cli::UsageError("fgctl bench: --" + option + " has an empty item in '" + text + "'");
    items.push_back(item);
  }
  if (items.empty()) throw cli::UsageError("fgctl bench: --" + option + " needs a comma-separated list");
  return items;
}

double parse_positive(const std::string& text, const std::string& option, const std::string& whole) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && std::isfinite(value) && value > 0) return value;
  } catch (const std::exception&) {
  }
  throw cli::UsageError("fgctl bench: --" + option + " needs positive numbers, got '" + text + "' in '" + whole + "'");
}

}  // namespace

std::vector<int> parse_horizons(const std::string& text, const std::string& option) {
  std::vector<int> horizons;
  for (const auto& item : split_list(text, option)) {
    int n = 0;
    try {
      std::size_t used = 0;
      n = std::stoi(item, &used);
      if (used != item.size()) n = 0;
    } catch (const std::exception&) {
      n = 0;
    }
    if (n < 1 || n > config::kMaxHorizon)
      throw cli::UsageError("fgctl bench: --" + option + " needs horizons in 1.." +
                            std::to_string(config::kMaxHorizon) + ", got '" + item + "'");
    if (std::find(horizons.begin(), horizons.end(), n) != horizons.end())
      throw cli::UsageError("fgctl bench: --" + option + " lists N = " + item + " twice");
    horizons.push_back(n);
  }
  return horizons;
}

std::vector<Scale> parse_scales(const std::string& text, const std::string& option) {
  std::vector<Scale> scales;
  for (const auto& item : split_list(text, option)) {
    const auto slash = item.find('/');
    const double value = slash == std::string::npos ? parse_positive(item, option, text)
                                                    : parse_positive(item.substr(0, slash), option, text) /
                                                          parse_positive(item.substr(slash + 1), option, text);
    scales.push_back({item, value});
  }
  return scales;
}

config::LoadedScenario load_scenario(const std::string& path, double duration_override) {
  if (duration_override < 0 || !std::isfinite(duration_override))  // a bad flag before a bad file
    throw cli::UsageError("fgctl bench: --duration must be a positive number of seconds");
  config::LoadedScenario scenario = config::load_scenario_file(path);
  if (duration_override > 0) {
    if (duration_override < scenario.governor.sample_time)
      throw cli::UsageError("fgctl bench: --duration must be at least one sample time (" +
                            std::to_string(scenario.governor.sample_time) + " s)");
    scenario.duration = duration_override;
  }
  return scenario;
}

config::LoadedScenario without_obstacles(const config::LoadedScenario& scenario) {
  config::LoadedScenario free = scenario;
  free.name = scenario.name + "_no_obstacles";
  free.obstacles.clear();
  free.obstacle_names.clear();
  free.proto.mutable_world()->clear_obstacles();
  return free;
}

std::vector<double> cumulative_cost(const config::LoadedScenario& scenario,
                                    const control::SimulationResult<services::Model>& result) {
  const model::PlanarQuadrotor plant(scenario.vehicle);
  const auto& q = scenario.cost.state_weights;
  const auto& r = scenario.cost.input_weights;
  std::vector<double> out;
  out.reserve(result.steps.size());
  double sum = 0.0;
  for (const auto& step : result.steps) {  // (31), with v(k) the applied auxiliary reference
    const auto v = plant.reference_from_position(step.record.v);
    const services::Model::State dx = step.x - plant.equilibrium_state(v);
    const services::Model::Input du = step.u - plant.equilibrium_input(v);
    for (int i = 0; i < services::Model::kStates; ++i) sum += q[static_cast<std::size_t>(i)] * dx(i) * dx(i);
    for (int j = 0; j < services::Model::kInputs; ++j) sum += r[static_cast<std::size_t>(j)] * du(j) * du(j);
    out.push_back(sum);
  }
  return out;
}

std::string draw_figure(const std::string& python, const std::string& script, const std::vector<std::string>& args) {
  if (access(python.c_str(), X_OK) != 0) return python + " is not an executable";
  if (access(script.c_str(), R_OK) != 0)
    return script + " not found (run from the repository root, or pass --figures-script)";
  std::vector<std::string> words{python, script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t child = fork();
  if (child < 0) return "fork failed";
  if (child == 0) {
    dup2(STDERR_FILENO, STDOUT_FILENO);  // the script's chatter goes to stderr, the table stays on stdout
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(child, &status, 0) < 0) return "waitpid failed";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) return script + " skipped: " + python + " lacks matplotlib";
  return script + " failed (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
}

std::string now_text() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M %Z", std::localtime(&now));
  return text;
}

std::string now_stamp() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  return text;
}

namespace {

// "dds" is written by bench/dds/run_dds_bench.sh (the API beside the vendor's own round trip).
const char* kSectionOrder[] = {"table1", "fig4", "fig5", "arrival", "convergence", "services", "dds"};

std::string section_command(const std::string& section) {
  if (section == "dds") return "bench/dds/run_dds_bench.sh --results docs/RESULTS.md";
  return "build/bin/fgctl bench " + section + " --results docs/RESULTS.md";
}

std::string page_header() {
  return "# Results: the paper's Table I, Fig. 4 and Fig. 5, reproduced; arrival; the SQP's convergence; the services "
         "over DDS\n\n"
         "<!-- Generated by `fgctl bench ... --results docs/RESULTS.md` (scripts/results.sh runs all seven).\n"
         "     Do not edit by hand: every number below comes from a run. -->\n\n"
         "Each section below is regenerated by its command, run from the repository root:\n\n"
         "```sh\n"
         "bash scripts/results.sh            # builds, then runs the seven commands below\n"
         "build/bin/fgctl bench table1 --nmpc-alone --results docs/RESULTS.md\n"
         "build/bin/fgctl bench fig4 --results docs/RESULTS.md\n"
         "build/bin/fgctl bench fig5 --results docs/RESULTS.md\n"
         "build/bin/fgctl bench arrival --results docs/RESULTS.md\n"
         "build/bin/fgctl bench convergence --results docs/RESULTS.md\n"
         "tests/netns_run.sh build/bin/fgctl bench services --results docs/RESULTS.md\n"
         "bench/dds/run_dds_bench.sh --results docs/RESULTS.md\n"
         "```\n\n"
         "The first five run in one process (`fgctl sim`'s closed loop: the plant integrated with 20 RK4\n"
         "substeps, every substep checked against (27)); the sixth runs the four services over loopback DDS,\n"
         "in a private network namespace; the last sets the DDS API's request → reply beside the vendor's\n"
         "own. The machine is shared with other work, so times are noisy: each section says how it was\n"
         "measured.\n";
}

std::string begin_marker(const std::string& name) { return "<!-- bench:" + name + " -->"; }
std::string end_marker(const std::string& name) { return "<!-- /bench:" + name + " -->"; }

}  // namespace

void update_results_page(const std::string& path, const std::string& name, const std::string& body) {
  std::map<std::string, std::string> sections;
  if (std::ifstream in(path); in) {
    std::stringstream text;
    text << in.rdbuf();
    const std::string page = text.str();
    for (const char* section : kSectionOrder) {
      const auto begin = page.find(begin_marker(section));
      const auto end = page.find(end_marker(section));
      if (begin != std::string::npos && end != std::string::npos && end > begin)
        sections[section] = page.substr(begin, end + end_marker(section).size() - begin);
    }
  }
  sections[name] =
      begin_marker(name) + "\n" + body + (body.empty() || body.back() == '\n' ? "" : "\n") + end_marker(name);
  std::string page = page_header();
  for (const char* section : kSectionOrder) {
    page += "\n";
    if (sections.count(section)) page += sections[section] + "\n";
    else
      page += begin_marker(section) + "\n(not generated yet: `" + section_command(section) + "`)\n" +
              end_marker(section) + "\n";
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_text_file(path, page);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string command_line(int argc, char** argv) {
  std::string line = "fgctl";
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  return line;
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << text;
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

long fallback_steps(const record::RunSummary& summary) {
  long steps = 0;
  for (const auto& [name, count] : summary.decisions())
    if (name.rfind("fallback", 0) == 0) steps += static_cast<long>(count);
  return steps;
}

int targets_reached(const record::RunSummary& summary) {
  int reached = 0;
  for (const auto& t : summary.targets()) reached += t.reached_at_s().has_number_value() ? 1 : 0;
  return reached;
}

std::vector<std::optional<double>> reach_times(const record::RunSummary& summary) {
  std::vector<std::optional<double>> times;
  for (const auto& t : summary.targets()) {
    if (t.reached_at_s().has_number_value()) times.emplace_back(t.reached_at_s().number_value() - t.requested_at_s());
    else times.emplace_back(std::nullopt);
  }
  return times;
}

std::string format_reach_times(const record::RunSummary& summary) {
  std::string text;
  for (const auto& time : reach_times(summary)) {
    if (!text.empty()) text += " · ";
    text += time ? fixed(*time, 2) : "never";
  }
  return text.empty() ? "no targets" : text + " s";
}

std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace fg::fgctl::bench
