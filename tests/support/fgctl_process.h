#pragma once
// What the tests that start the real fgctl share: run it and collect its output and exit code, or
// start it in the background and wait for it; read a file whole, how far a run's record has grown,
// read summary.json and trajectory.csv back, and compare two runs' trajectories.
#include "idl/run_summary.pb.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace fg::testing {

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

// `fgctl ARGS` through the shell, stderr folded into the output.
inline ProcessResult run_fgctl(const std::string& fgctl, const std::string& args) {
  const std::string command = fgctl + " " + args + " 2>&1";
  ProcessResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The bytes of a run's record so far: 0 while there is none (not file_size's (uintmax_t)-1).
inline std::uintmax_t record_bytes(const std::string& dir) {
  std::error_code error;
  const std::uintmax_t bytes = std::filesystem::file_size(dir + "/record.fgrec", error);
  return error ? 0 : bytes;
}

inline record::RunSummary read_summary(const std::string& dir) {
  record::RunSummary summary;
  const auto status = google::protobuf::util::JsonStringToMessage(read_file(dir + "/summary.json"), &summary);
  EXPECT_TRUE(status.ok()) << dir << ": " << status.ToString();
  return summary;
}

// trajectory.csv as rows of numbers: k, t, the six states and the two inputs.
inline std::vector<std::vector<double>> states_and_inputs(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::vector<double> row;
    std::string field;
    for (int c = 0; c < 10 && std::getline(fields, field, ','); ++c) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

// The largest difference of a state or an input (trajectory.csv's columns 2..9) between two runs'
// trajectories, and the step it is at; infinite when their lengths differ.
struct TrajectoryDifference {
  double largest = 0.0;
  std::size_t at_step = 0;
};
inline TrajectoryDifference trajectory_difference(const std::string& a_csv, const std::string& b_csv) {
  const auto a = states_and_inputs(a_csv), b = states_and_inputs(b_csv);
  TrajectoryDifference out;
  if (a.size() != b.size() || a.empty()) return {std::numeric_limits<double>::infinity(), 0};
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].size() != b[k].size()) return {std::numeric_limits<double>::infinity(), k};
    for (std::size_t j = 2; j < a[k].size(); ++j)
      if (const double d = std::abs(a[k][j] - b[k][j]); d > out.largest) out = {d, k};
  }
  return out;
}

// `fgctl ARGS` in the background, its stdout and stderr into `log`; its pid is fgctl's own (sh execs it).
inline pid_t start_fgctl(const std::string& fgctl, const std::string& args, const std::string& log) {
  const std::string command = "exec " + fgctl + " " + args + " > " + log + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// The exit code of a child started so (-1: killed by a signal).
inline int wait_exit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace fg::testing
