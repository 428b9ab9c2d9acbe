#include "common/cli/args.h"

#include <cmath>
#include <iostream>
#include <sstream>

namespace fg::cli {

Args::Args(std::string command, std::string summary, std::vector<OptionSpec> options)
    : command_(std::move(command)), summary_(std::move(summary)), options_(std::move(options)) {}

const OptionSpec& Args::spec(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return o;
  throw UsageError(command_ + ": unknown option '--" + name + "' (see --help)");
}

bool Args::parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--help" || word == "-h") {
      std::cout << help();
      return false;
    }
    if (word.rfind("--", 0) != 0) throw UsageError(command_ + ": unexpected argument '" + word + "' (see --help)");
    word = word.substr(2);
    std::optional<std::string> value;
    if (const auto eq = word.find('='); eq != std::string::npos) {
      value = word.substr(eq + 1);
      word = word.substr(0, eq);
    }
    const OptionSpec& o = spec(word);
    if (o.value_name.empty()) {
      if (value) throw UsageError(command_ + ": option '--" + word + "' takes no value");
      values_[word] = "true";
      continue;
    }
    if (!value) {
      if (i + 1 >= argc) throw UsageError(command_ + ": option '--" + word + "' needs a value " + o.value_name);
      value = argv[++i];
    }
    values_[word] = *value;
  }
  return true;
}

std::string Args::help() const {
  std::ostringstream out;
  out << "usage: " << command_ << " [options]\n\n" << summary_ << "\n\noptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    out << left << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << o.help;
    if (!o.default_value.empty()) out << " (default: " << o.default_value << ")";
    out << '\n';
  }
  out << "  --help                    show this help\n";
  return out.str();
}

bool Args::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::string Args::get(const std::string& name) const {
  const auto it = values_.find(name);
  return it != values_.end() ? it->second : spec(name).default_value;
}

int Args::get_int(const std::string& name) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw UsageError(command_ + ": option '--" + name + "' needs an integer, got '" + text + "'");
}

double Args::get_double(const std::string& name) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  throw UsageError(command_ + ": option '--" + name + "' needs a finite number, got '" + text + "'");
}

}  // namespace fg::cli
