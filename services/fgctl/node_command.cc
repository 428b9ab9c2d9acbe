#include "services/fgctl/node_command.h"

#include "services/fgctl/inspect_participant.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

namespace fg::fgctl {
namespace {

const char* kNodeUsage =
    "usage: fgctl node list [options]\n\n"
    "  list   the participants on the domain (the services, by name), their vendor, host, process,\n"
    "         writers and readers; alive while their discovery lease holds\n";

struct EndpointCounts {
  int writers = 0;
  int readers = 0;
};

int list_verb(const CommandLine& line) {
  auto options = dds_inspection_options();
  options.push_back({"json", "", "one JSON document: {\"nodes\": [...]}", ""});
  options.push_back({"settle", "S", "let discovery run this long first", "2"});
  cli::Args args("fgctl node list",
                 "The participants seen on the domain through DDS built-in discovery: the services by their\n"
                 "names (plant_sim, perception, governor, nmpc; fgctl for other fgctl processes), vendor,\n"
                 "host and process id (from the USER_DATA fgnmpc participants send), their writers and\n"
                 "readers. A participant is listed while it is alive: until it leaves, or its discovery\n"
                 "lease (Cyclone 10 s, Fast DDS 20 s) runs out after it died.",
                 options);
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  if (line.words.size() > 1) throw cli::UsageError("fgctl node list: unexpected argument '" + line.words[1] + "'");
  const double settle_s = args.get_double("settle");
  if (!(settle_s >= 0.0)) throw cli::UsageError("--settle: must be >= 0");
  const auto settle = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(settle_s));
  const auto participant = make_inspection_participant(args);
  auto nodes = participant->discovered_participants(settle);
  std::map<std::string, EndpointCounts> counts;
  for (const auto& e : participant->discovered_endpoints(settle)) {
    auto& c = counts[e.participant_guid_prefix];
    ++(e.is_writer ? c.writers : c.readers);
  }
  std::sort(nodes.begin(), nodes.end(), [](const auto& a, const auto& b) {
    return a.name != b.name ? a.name < b.name : a.guid_prefix < b.guid_prefix;
  });
  if (args.has("json")) {
    std::string out = "{\"nodes\":[";
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const auto& n = nodes[i];
      const auto& c = counts[n.guid_prefix];
      const dds::ParticipantIdentity id = n.identity.value_or(dds::ParticipantIdentity{});
      out += (i ? "," : "") + std::string("{\"name\":") + json_string(n.name) + ",\"vendor\":" + json_string(n.vendor) +
             ",\"host\":" + json_string(id.host) + ",\"pid\":" + std::to_string(id.process_id) +
             ",\"run_id\":" + json_string(n.identity ? dds::run_id_text(id.run_id) : "") +
             ",\"guid_prefix\":" + json_string(n.guid_prefix) + ",\"writers\":" + std::to_string(c.writers) +
             ",\"readers\":" + std::to_string(c.readers) + ",\"alive\":true}";
    }
    std::cout << out << "]}\n";
    return cli::kOk;
  }
  std::printf("%-12s %-11s %-16s %8s %-16s %7s %7s  %s\n", "NAME", "VENDOR", "HOST", "PID", "RUN", "WRITERS", "READERS",
              "GUID PREFIX");
  for (const auto& n : nodes) {
    const auto& c = counts[n.guid_prefix];
    const dds::ParticipantIdentity id = n.identity.value_or(dds::ParticipantIdentity{});
    std::printf("%-12s %-11s %-16s %8s %-16s %7d %7d  %s\n", n.name.empty() ? "?" : n.name.c_str(), n.vendor.c_str(),
                id.host.empty() ? "?" : id.host.c_str(),
                id.process_id > 0 ? std::to_string(id.process_id).c_str() : "?",
                n.identity && id.run_id != 0 ? dds::run_id_text(id.run_id).c_str() : "-", c.writers, c.readers,
                n.guid_prefix.c_str());
  }
  std::fflush(stdout);
  if (nodes.empty())
    std::cerr << "fgctl node list: no participants seen on domain " << participant->domain_id()
              << secure_system_hint(args) << '\n';
  return cli::kOk;
}

}  // namespace

int node_command(int argc, char** argv, int first) {
  const CommandLine line = split_command_line(argc, argv, first);
  if (line.words.empty()) {
    const bool help =
        line.options.size() > 1 && (std::string(line.options[1]) == "--help" || std::string(line.options[1]) == "-h");
    (help ? std::cout : std::cerr) << kNodeUsage;
    return help ? cli::kOk : cli::kUsage;
  }
  if (line.words[0] == "list") return list_verb(line);
  std::cerr << "fgctl node: unknown verb '" << line.words[0] << "'\n" << kNodeUsage;
  return cli::kUsage;
}

}  // namespace fg::fgctl
