#pragma once
// A small command-line parser in the habits of git/ros2: `--name value`, `--name=value`, flags,
// `--help`; unknown options and missing values are usage errors (exit code 2).
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::cli {

enum ExitCode : int {
  kOk = 0,
  kFailure = 1,         // the run could not be completed
  kUsage = 2,           // bad command line
  kBadInput = 3,        // a bad scenario or other input file
  kSafetyViolated = 4,  // the run completed, but a constraint was violated
  kDomainTaken = 5,     // the DDS domain asked for is in use by another system (fgctl run --domain)
  kForeignWriter = 6,   // the run completed, but a writer not of the system wrote samples the loop took
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;        // without the leading "--"
  std::string value_name;  // empty for a flag
  std::string help;
  std::string default_value;  // shown in --help; empty = none
};

class Args {
 public:
  Args(std::string command, std::string summary, std::vector<OptionSpec> options);
  // Parses argv[first..argc); returns false if --help was given (help is then printed to stdout).
  bool parse(int argc, char** argv, int first);
  std::string help() const;

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;  // the value or the spec's default
  int get_int(const std::string& name) const;      // throws UsageError naming the option
  double get_double(const std::string& name) const;

 private:
  const OptionSpec& spec(const std::string& name) const;
  std::string command_, summary_;
  std::vector<OptionSpec> options_;
  std::map<std::string, std::string> values_;
};

}  // namespace fg::cli
