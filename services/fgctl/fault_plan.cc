#include "services/fgctl/fault_plan.h"

#include "common/cli/args.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <sstream>

namespace fg::fgctl {
namespace {

double parse_seconds(const std::string& text, const std::string& spec) {
  std::size_t used = 0;
  double value = -1.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value) || value < 0.0)
    throw cli::UsageError("--fault " + spec + ": '" + text + "' is not a time >= 0 in seconds");
  return value;
}

FaultSpec parse_one(const std::string& text, const std::vector<std::string>& services) {
  const std::string usage = "--fault " + text + ": want KIND:SERVICE@T[+D] (KIND kill | freeze | restart)";
  const auto colon = text.find(':');
  const auto at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon) throw cli::UsageError(usage);
  FaultSpec f;
  f.text = text;
  const std::string kind = text.substr(0, colon);
  if (kind == "kill") f.kind = FaultKind::kKill;
  else if (kind == "freeze") f.kind = FaultKind::kFreeze;
  else if (kind == "restart") f.kind = FaultKind::kRestart;
  else throw cli::UsageError(usage);
  f.service = text.substr(colon + 1, at - colon - 1);
  if (std::find(services.begin(), services.end(), f.service) == services.end()) {
    std::string known;
    for (const auto& s : services) known += (known.empty() ? "" : ", ") + s;
    throw cli::UsageError("--fault " + text + ": no service '" + f.service + "' in this run (known: " + known + ")");
  }
  const std::string times = text.substr(at + 1);
  const auto plus = times.find('+');
  f.at_s = parse_seconds(times.substr(0, plus), text);
  if (plus != std::string::npos) f.duration_s = parse_seconds(times.substr(plus + 1), text);
  if (f.kind == FaultKind::kFreeze && !(f.duration_s > 0.0))
    throw cli::UsageError("--fault " + text + ": a freeze needs its duration, freeze:SERVICE@T+D");
  if (f.kind == FaultKind::kKill && plus != std::string::npos)
    throw cli::UsageError("--fault " + text + ": a kill has no duration (restart:SERVICE@T+D restarts it)");
  return f;
}

}  // namespace

const char* fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::kKill:
      return "kill";
    case FaultKind::kFreeze:
      return "freeze";
    case FaultKind::kRestart:
      return "restart";
  }
  return "?";
}

std::vector<FaultSpec> parse_fault_specs(const std::vector<std::string>& texts,
                                         const std::vector<std::string>& services) {
  std::vector<FaultSpec> out;
  for (const auto& text : texts) {
    std::stringstream parts(text);
    std::string part;
    while (std::getline(parts, part, ','))
      if (!part.empty()) out.push_back(parse_one(part, services));
  }
  return out;
}

FaultInjector::FaultInjector(std::vector<FaultSpec> faults, FaultActions actions, bool quiet)
    : actions_(std::move(actions)), quiet_(quiet) {
  for (auto& f : faults) {
    Pending p;
    p.spec = std::move(f);
    pending_.push_back(std::move(p));
  }
}

void FaultInjector::log(const std::string& what, double t) const {
  if (!quiet_) std::fprintf(stderr, "run: fault at t = %.2f s: %s\n", t, what.c_str());
}

bool FaultInjector::is_down(const std::string& service) const {
  return std::find(down_.begin(), down_.end(), service) != down_.end();
}

void FaultInjector::advance(double t) {
  const auto now = Clock::now();
  for (auto it = pending_.begin(); it != pending_.end();) {
    FaultSpec& f = it->spec;
    if (!it->begun) {
      if (t + 1e-9 < f.at_s) {
        ++it;
        continue;
      }
      it->begun = true;
      it->begun_at_s = t;
      it->begun_at = now;
      if (f.kind == FaultKind::kFreeze) {
        actions_.signal(f.service, SIGSTOP);
        log("SIGSTOP " + f.service, t);
      } else {
        actions_.signal(f.service, SIGKILL);
        down_.push_back(f.service);
        log("SIGKILL " + f.service, t);
        if (f.kind == FaultKind::kKill) {
          it = pending_.erase(it);
          continue;
        }
      }
    }
    const bool over =
        t >= it->begun_at_s + f.duration_s - 1e-9 || now - it->begun_at >= std::chrono::duration<double>(f.duration_s);
    if (!over) {
      ++it;
      continue;
    }
    if (f.kind == FaultKind::kFreeze) {
      actions_.signal(f.service, SIGCONT);
      log("SIGCONT " + f.service, t);
    } else {
      down_.erase(std::find(down_.begin(), down_.end(), f.service));
      actions_.start_again(f.service);
      log("started " + f.service + " again", t);
    }
    it = pending_.erase(it);
  }
}

}  // namespace fg::fgctl
