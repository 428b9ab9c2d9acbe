#include "services/fgctl/summary_table.h"

#include <algorithm>
#include <cstdio>

namespace fg::fgctl {

void print_summary(const record::RunSummary& s, const std::string& out_dir) {
  const auto& safety = s.safety();
  std::printf("scenario %s, controller %s, N = %d, %ld steps of %.3f s, %s%s%s\n", s.scenario().c_str(),
              s.controller().c_str(), s.horizon(), static_cast<long>(s.steps()), s.ts_s(), s.mode().c_str(),
              s.vendor().has_string_value() ? ", DDS " : "",
              s.vendor().has_string_value() ? s.vendor().string_value().c_str() : "");
  if (!s.run_id().empty())
    std::printf("run %s, vehicle %s, domain %d, DDS Security %s\n", s.run_id().c_str(), s.vehicle_id().c_str(),
                s.domain_id(), s.dds_security().empty() ? "not recorded" : s.dds_security().c_str());
  std::printf(
      "safety: %ld violations in %ld samples; min clearance %.4f m; max |ydot| %.4f m/s; "
      "T in [%.3f, %.3f] N; tau in [%.3f, %.3f] N m\n",
      static_cast<long>(safety.violations()), static_cast<long>(safety.samples_checked()), safety.min_clearance_m(),
      safety.max_abs_ydot(), safety.t_min(), safety.t_max(), safety.tau_min(), safety.tau_max());
  std::printf("%-16s %-18s %-10s %-10s %-14s\n", "target r", "r*", "requested", "reached", "final error");
  for (const auto& t : s.targets()) {
    char r[40], rs[40], reached[24];
    std::snprintf(r, sizeof r, "[%.2f, %.2f]", t.r(0), t.r(1));
    std::snprintf(rs, sizeof rs, "[%.3f, %.3f]%s%s", t.r_star(0), t.r_star(1), t.admissible() ? "" : "*",
                  t.r_star_tie() ? "~" : "");
    if (t.reached_at_s().has_null_value()) std::snprintf(reached, sizeof reached, "never");
    else std::snprintf(reached, sizeof reached, "%.2f s", t.reached_at_s().number_value());
    std::printf("%-16s %-18s %-10.2f %-10s %.4f m\n", r, rs, t.requested_at_s(), reached, t.final_error_m());
  }
  std::printf("(* inadmissible target: r* is the closest point of R_delta)\n");
  if (std::any_of(s.targets().begin(), s.targets().end(), [](const auto& t) { return t.r_star_tie(); }))
    std::printf("(~ several points of R_delta as close: r* is the one nearest to v when r was requested)\n");
  for (const auto& e : s.service_events()) {
    if (e.restarted_at_s().has_number_value())
      std::printf("service: %s %s at t = %.2f s, started again at t = %.2f s\n", e.service().c_str(), e.exit().c_str(),
                  e.at_s(), e.restarted_at_s().number_value());
    else
      std::printf("service: %s %s at t = %.2f s, not started again\n", e.service().c_str(), e.exit().c_str(), e.at_s());
  }
  for (const auto& f : s.foreign_writers())
    std::printf("foreign writer: %lld samples of %s by %s\n", static_cast<long long>(f.samples()), f.topic().c_str(),
                f.writer().c_str());
  if (s.foreign_states() > 0)
    std::printf("foreign: %lld recorded plant states were not the plant's, left out\n",
                static_cast<long long>(s.foreign_states()));
  std::printf("cost J_cum_cl (31) %.1f; against the target %.1f\n", s.cost().j_cum_cl(), s.cost().j_cum_cl_target());
  const auto& g = s.timing_ms().governor();
  const auto& c = s.timing_ms().nmpc();
  const auto& t = s.timing_ms().total();
  std::printf("time per step [ms]: total mean %.4f p50 %.4f p99 %.4f max %.4f\n", t.mean(), t.p50(), t.p99(), t.max());
  std::printf("                    governor mean %.4f p50 %.4f p99 %.4f max %.4f; nmpc mean %.4f max %.4f\n", g.mean(),
              g.p50(), g.p99(), g.max(), c.mean(), c.max());
  if (s.timing_ms().has_command_latency()) {
    const auto& tr = s.timing_ms().transport();
    const auto& l = s.timing_ms().command_latency();
    std::printf("                    transport mean %.4f max %.4f; command latency p50 %.4f p99 %.4f max %.4f\n",
                tr.mean(), tr.max(), l.p50(), l.p99(), l.max());
  }
  std::printf("decisions:");
  for (const auto& [name, count] : s.decisions()) std::printf(" %s %ld", name.c_str(), static_cast<long>(count));
  std::printf("\noutputs: %s/summary.json, %s/trajectory.csv\n", out_dir.c_str(), out_dir.c_str());
}

}  // namespace fg::fgctl
