#include "services/fgctl/topic_command.h"

#include "common/config/scenario.h"
#include "common/record/topic_record.h"
#include "services/common/mission.h"
#include "services/common/runtime.h"
#include "services/fgctl/inspect_participant.h"
#include "services/fgctl/rate_window.h"
#include "services/fgctl/topic_catalog.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

namespace fg::fgctl {
namespace {

using Clock = std::chrono::steady_clock;

const char* kTopicUsage =
    "usage: fgctl topic <verb> [TOPIC] [options]\n\n"
    "verbs:\n"
    "  list              the topics seen on the domain by DDS discovery, with types, writers, readers\n"
    "  echo TOPIC        print the samples of an fg/ topic (one line each, or JSON with --json)\n"
    "  hz TOPIC          the rate of an fg/ topic and the jitter of its intervals\n"
    "  pub fg/mission/target '{r: [9, 0]}'   publish a target by hand\n\n"
    "`fgctl topic <verb> --help` describes each verb.\n";

// --run-id HEX; a usage error when it is not 1..16 hex digits.
std::uint64_t run_id_option(const cli::Args& args) {
  const std::optional<std::uint64_t> id = dds::parse_run_id(args.get("run-id"));
  if (!id) throw cli::UsageError("--run-id: '" + args.get("run-id") + "' is not 1..16 hex digits");
  return *id;
}

std::chrono::nanoseconds seconds_option(const cli::Args& args, const std::string& name) {
  const double s = args.get_double(name);
  if (!(s >= 0.0)) throw cli::UsageError("--" + name + ": must be >= 0");
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

std::vector<cli::OptionSpec> with_dds_options(std::vector<cli::OptionSpec> options) {
  for (auto& option : dds_inspection_options()) options.push_back(std::move(option));
  return options;
}

const TopicEntry& topic_argument(const CommandLine& line, const std::string& verb) {
  if (line.words.size() < 2)
    throw cli::UsageError("fgctl topic " + verb + ": which topic? (known topics: " + known_topic_names() + ")");
  const TopicEntry* topic = find_topic(line.words[1]);
  if (topic == nullptr) throw cli::UsageError("fgctl topic " + verb + ": " + unknown_topic_message(line.words[1]));
  return *topic;
}

void expect_words(const CommandLine& line, std::size_t count, const std::string& verb) {
  if (line.words.size() > count)
    throw cli::UsageError("fgctl topic " + verb + ": unexpected argument '" + line.words[count] + "' (see --help)");
}

// ---- list ----------------------------------------------------------------------------------------

struct TopicSummary {
  std::set<std::string> types;
  std::vector<dds::DiscoveredEndpoint> writers, readers;
};

std::string endpoint_owner(const dds::DiscoveredEndpoint& e) {
  return (e.participant_name.empty() ? "?" : e.participant_name) + " (" + e.vendor + ")";
}

std::string owners(const std::vector<dds::DiscoveredEndpoint>& endpoints) {
  std::map<std::string, int> count;
  for (const auto& e : endpoints) ++count[endpoint_owner(e)];
  std::string out;
  for (const auto& [owner, n] : count)
    out += (out.empty() ? "" : ", ") + owner + (n > 1 ? " x" + std::to_string(n) : "");
  return out;
}

std::string endpoints_json(const std::vector<dds::DiscoveredEndpoint>& endpoints) {
  std::string out = "[";
  for (const auto& e : endpoints) {
    out += (out.size() > 1 ? "," : "") + std::string("{\"participant\":") + json_string(e.participant_name) +
           ",\"vendor\":" + json_string(e.vendor) + ",\"guid\":" + json_string(e.guid) + "}";
  }
  return out + "]";
}

int list_verb(const CommandLine& line) {
  cli::Args args("fgctl topic list",
                 "The topics seen on the domain through DDS built-in discovery (every participant's writers\n"
                 "and readers, whichever vendor), with their type names, writers, readers and vendors.",
                 with_dds_options({{"verbose", "", "also each writer and reader (-v)", ""},
                                   {"json", "", "one JSON document: {\"topics\": [...]}", ""},
                                   {"settle", "S", "let discovery run this long first", "2"}}));
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  expect_words(line, 1, "list");
  const auto settle = seconds_option(args, "settle");
  const auto participant = make_inspection_participant(args);
  std::map<std::string, TopicSummary> topics;
  for (auto& e : participant->discovered_endpoints(settle)) {
    auto& summary = topics[e.topic];
    summary.types.insert(e.type_name);
    (e.is_writer ? summary.writers : summary.readers).push_back(std::move(e));
  }
  if (args.has("json")) {
    std::string out = "{\"topics\":[";
    bool first = true;
    for (const auto& [name, s] : topics) {
      std::string types;
      for (const auto& t : s.types) types += (types.empty() ? "" : ",") + json_string(t);
      out += (first ? "" : ",") + std::string("{\"name\":") + json_string(name) + ",\"types\":[" + types +
             "],\"writers\":" + endpoints_json(s.writers) + ",\"readers\":" + endpoints_json(s.readers) + "}";
      first = false;
    }
    std::cout << out << "]}\n";
    return cli::kOk;
  }
  for (const auto& [name, s] : topics) {
    std::string types;
    for (const auto& t : s.types) types += (types.empty() ? "" : ", ") + t;
    std::cout << name << " [" << types << "] " << s.writers.size() << (s.writers.size() == 1 ? " writer" : " writers")
              << ", " << s.readers.size() << (s.readers.size() == 1 ? " reader" : " readers") << '\n';
    if (!args.has("verbose")) continue;
    if (!s.writers.empty()) std::cout << "    writers: " << owners(s.writers) << '\n';
    if (!s.readers.empty()) std::cout << "    readers: " << owners(s.readers) << '\n';
  }
  if (topics.empty())
    std::cerr << "fgctl topic list: no topics seen on domain " << participant->domain_id() << secure_system_hint(args)
              << '\n';
  return cli::kOk;
}

// ---- echo ----------------------------------------------------------------------------------------

int echo_verb(const CommandLine& line) {
  cli::Args args("fgctl topic echo TOPIC",
                 "Prints the samples of an fg/ topic as they arrive: one line each (time, topic, writer,\n"
                 "payload in protobuf text format), or one JSON object a line (the record's Sample).\n"
                 "Latched topics (target, obstacle map) show their history first. Exit 1 when fewer\n"
                 "samples than asked for arrived within --timeout.",
                 with_dds_options({{"json", "", "one JSON object a line", ""},
                                   {"once", "", "the first sample only (= --count 1)", ""},
                                   {"count", "N", "stop after N samples", ""},
                                   {"timeout", "S", "give up after S seconds (default: no limit)", ""},
                                   {"vehicle", "ID", "only this vehicle's samples (default: all)", ""}}));
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  const TopicEntry& topic = topic_argument(line, "echo");
  expect_words(line, 2, "echo");
  const int count = args.has("once") ? 1 : args.has("count") ? args.get_int("count") : 0;
  if (args.has("count") && count < 1) throw cli::UsageError("--count: must be >= 1");
  const bool bounded = args.has("timeout");
  const auto until = Clock::now() + (bounded ? seconds_option(args, "timeout") : std::chrono::nanoseconds::zero());
  const bool json = args.has("json");
  services::install_stop_handlers();
  const auto participant = make_inspection_participant(args);
  const auto reader = open_topic_reader(*participant, topic, args.get("vehicle"));
  int printed = 0;
  while (!services::stop_requested() && (count == 0 || printed < count)) {
    if (bounded && Clock::now() >= until) break;
    record::Sample sample;
    if (!reader->next(&sample, std::chrono::milliseconds(100))) continue;
    std::cout << (json ? record::to_json(sample) : record::to_line(sample)) << std::endl;
    ++printed;
  }
  if (printed == 0 || (count > 0 && printed < count)) {
    std::cerr << "fgctl topic echo: " << printed << " sample(s) on " << topic.name
              << (count > 0 ? " of " + std::to_string(count) : std::string()) << " before the end";
    const auto status = reader->status();
    std::cerr << " (" << status.matched_writers << " writer(s) matched";
    if (status.rejected > 0) std::cerr << ", " << status.rejected << " rejected: " << status.last_rejection;
    std::cerr << ")";
    if (status.matched_writers == 0) std::cerr << secure_system_hint(args);
    std::cerr << "\n";
    return services::stop_requested() ? cli::kOk : cli::kFailure;
  }
  return cli::kOk;
}

// ---- hz ------------------------------------------------------------------------------------------

void print_rate(const std::string& topic, const RateReport& r, bool json) {
  char text[256];
  if (json) {
    std::snprintf(text, sizeof text,
                  "{\"topic\":%s,\"rate_hz\":%.4f,\"min_s\":%.6f,\"max_s\":%.6f,\"std_dev_s\":%.6f,\"window\":%d}",
                  json_string(topic).c_str(), r.rate_hz, r.min_s, r.max_s, r.std_dev_s, r.intervals);
  } else {
    std::snprintf(text, sizeof text, "average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %d", r.rate_hz,
                  r.min_s, r.max_s, r.std_dev_s, r.intervals);
  }
  std::cout << text << std::endl;
}

int hz_verb(const CommandLine& line) {
  cli::Args args(
      "fgctl topic hz TOPIC",
      "The rate at which samples of an fg/ topic arrive here (1 / mean interval) and the jitter\n"
      "of the intervals (min, max, standard deviation) over the last --window of them, printed\n"
      "every second like `ros2 topic hz`. What the reader is handed as it joins (a reliable writer's\n"
      "resends of what it wrote while matching) is not measured. Exit 1 when fewer than two samples arrived.",
      with_dds_options({{"window", "N", "intervals in the window", "100"},
                        {"duration", "S", "stop after S seconds and print the last report (default: no limit)", ""},
                        {"json", "", "each report as one JSON object a line", ""}}));
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  const TopicEntry& topic = topic_argument(line, "hz");
  expect_words(line, 2, "hz");
  const int window = args.get_int("window");
  if (window < 1) throw cli::UsageError("--window: must be >= 1");
  const bool bounded = args.has("duration");
  const auto until = Clock::now() + (bounded ? seconds_option(args, "duration") : std::chrono::nanoseconds::zero());
  const bool json = args.has("json");
  services::install_stop_handlers();
  const auto participant = make_inspection_participant(args);
  const auto reader = open_topic_reader(*participant, topic);
  RateWindow rates(window);
  auto next_report = Clock::now() + std::chrono::seconds(1);
  bool reported = false;
  while (!services::stop_requested() && !(bounded && Clock::now() >= until)) {
    record::Sample sample;
    if (reader->next(&sample, std::chrono::milliseconds(20)))
      rates.add(sample.receive_time_ns(), sample.source_time_ns());
    if (!bounded && Clock::now() >= next_report) {
      next_report += std::chrono::seconds(1);
      if (rates.report().intervals > 0) print_rate(topic.name, rates.report(), json);
      else if (!json) std::cout << "no new messages" << std::endl;
    }
    reported = rates.report().intervals > 0;
  }
  if (!reported) {
    std::cerr << "fgctl topic hz: fewer than two samples on " << topic.name << '\n';
    return services::stop_requested() ? cli::kOk : cli::kFailure;
  }
  if (bounded) print_rate(topic.name, rates.report(), json);
  return cli::kOk;
}

// ---- pub -----------------------------------------------------------------------------------------

std::vector<double> parse_numbers(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const double value = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(value)) throw std::invalid_argument(item);
      out.push_back(value);
    } catch (const std::exception&) {
      throw cli::UsageError(what + ": '" + item + "' is not a finite number");
    }
  }
  return out;
}

// A TargetReference from JSON ({"r": [9, 0]}) or protobuf text format ({r: [9, 0]} or r: [9, 0]).
record::TargetReference parse_target(const std::string& text) {
  record::TargetReference target;
  if (google::protobuf::util::JsonStringToMessage(text, &target).ok()) return target;
  std::string body = text;
  const auto open = body.find_first_not_of(" \t\n");
  const auto close = body.find_last_not_of(" \t\n");
  if (open != std::string::npos && body[open] == '{' && body[close] == '}')
    body = body.substr(open + 1, close - open - 1);
  target.Clear();
  if (google::protobuf::TextFormat::ParseFromString(body, &target)) return target;
  throw cli::UsageError("fgctl topic pub: '" + text +
                        "' is neither JSON nor protobuf text format of a TargetReference (e.g. '{r: [9, 0]}')");
}

// What `topic pub` needs to know of the running mission: the latest plant state (the sim time
// now) and the seq the next target gets (targets count from 0; the latched history tells how many
// there were).
struct MissionView {
  std::optional<dds::PlantState> state;
  std::int64_t next_target_seq = 0;
};

MissionView observe_mission(dds::Participant& participant, std::chrono::nanoseconds wait) {
  constexpr auto kHistorySettle = std::chrono::milliseconds(1500);  // for the latched targets to arrive
  const auto started = Clock::now();
  auto states = participant.reader<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState);
  auto targets = participant.reader<dds::TargetReference>(dds::topics::kTarget, dds::QosProfile::kLatched,
                                                          services::target_qos_options());
  MissionView view;
  dds::PlantState state;
  if (states->take_within(state, wait)) {
    while (states->take(state)) {
    }
    view.state = state;
  }
  std::this_thread::sleep_until(started + std::min<std::chrono::nanoseconds>(wait, kHistorySettle));
  dds::TargetReference target;
  while (targets->take(target)) view.next_target_seq = std::max(view.next_target_seq, target.seq + 1);
  return view;
}

// Waits for a reader of fg/mission/target, writes the targets, and keeps the writer for --linger.
int publish_targets(dds::Participant& participant, const cli::Args& args,
                    const std::vector<dds::TargetReference>& targets) {
  auto writer = participant.writer<dds::TargetReference>(dds::topics::kTarget, dds::QosProfile::kLatched,
                                                         services::target_qos_options());
  if (!writer->wait_for_readers(1, seconds_option(args, "wait"))) {
    std::cerr << "fgctl topic pub: no reader of " << dds::topics::kTarget << " within " << args.get("wait")
              << " s (is the governor running on domain " << participant.domain_id() << "?); nothing published\n";
    return cli::kFailure;
  }
  for (const auto& target : targets) writer->write(target);
  std::this_thread::sleep_for(seconds_option(args, "linger"));
  for (const auto& target : targets) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "published target [%g, %g, %g] for %s, seq %lld, requested_at_s %.3f, to %d reader(s)", target.r[0],
                  target.r[1], target.r[2], target.vehicle_id.c_str(), static_cast<long long>(target.seq),
                  target.requested_at_s, writer->status().matched_readers);
    std::cout << text << '\n';
  }
  return cli::kOk;
}

int publish_mission(const cli::Args& args) {
  for (const char* option : {"at", "seq"}) {
    if (args.has(option))
      throw cli::UsageError("fgctl topic pub: --" + std::string(option) + " does not go with --scenario");
  }
  config::LoadedScenario scenario;
  try {
    scenario = config::load_scenario_file(args.get("scenario"));
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl topic pub: " << e.what() << '\n';
    return cli::kBadInput;
  }
  if (static_cast<int>(scenario.targets.size()) > services::kTargetHistoryDepth) {
    throw cli::UsageError("fgctl topic pub: the scenario has " + std::to_string(scenario.targets.size()) +
                          " targets; the governor keeps " + std::to_string(services::kTargetHistoryDepth));
  }
  std::vector<dds::TargetReference> targets =
      services::mission_targets(scenario, args.has("vehicle") ? args.get("vehicle") : services::kDefaultVehicleId);
  if (args.has("run-id"))
    for (auto& t : targets) t.run_id = run_id_option(args);
  const auto participant = make_inspection_participant(args);
  return publish_targets(*participant, args, targets);
}

int pub_verb(const CommandLine& line) {
  cli::Args args("fgctl topic pub fg/mission/target [PAYLOAD]",
                 "Publishes a target by hand, as the mission would: PAYLOAD is a TargetReference in JSON\n"
                 "('{\"r\": [9, 0]}') or protobuf text format ('{r: [9, 0]}'), or --r Y,Z. r has 2 or 3 values\n"
                 "(a missing third is 0). The governor applies the latest target whose requested_at_s is at\n"
                 "or before the state's sim time, so requested_at_s defaults to the sim time of the latest\n"
                 "fg/plant/state (0 when none arrives within --wait): the target applies at once, until a\n"
                 "target scheduled later takes over; seq defaults to one more than the latest target's. The\n"
                 "writer is the mission's (reliable, transient local); fgctl keeps it for --linger so it is\n"
                 "delivered.\n"
                 "--scenario FILE publishes the scenario's whole mission instead, each target with its time\n"
                 "(what `fgctl run` does; the mission container of deploy/docker-compose.yml).",
                 with_dds_options({{"r", "Y,Z", "the target's position (instead of PAYLOAD)", ""},
                                   {"scenario", "FILE", "publish this scenario's mission targets at their times", ""},
                                   {"at", "S", "requested_at_s (default: the latest state's sim time)", ""},
                                   {"seq", "N", "seq (default: one more than the latest target's)", ""},
                                   {"vehicle", "ID", "vehicle id (default: the payload's, else uav0)", ""},
                                   {"run-id", "HEX",
                                    "the run addressed (a system of fgctl run takes only its own run's samples; "
                                    "default: the payload's, else the run of the latest plant state, else 0)",
                                    ""},
                                   {"wait", "S", "wait this long for a plant state and for the governor", "5"},
                                   {"linger", "S", "keep the writer this long after writing", "1"}}));
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  if (line.words.size() < 2)
    throw cli::UsageError("fgctl topic pub: which topic? (only " + std::string(dds::topics::kTarget) + ")");
  if (find_topic(line.words[1]) == nullptr)
    throw cli::UsageError("fgctl topic pub: " + unknown_topic_message(line.words[1]));
  if (line.words[1] != dds::topics::kTarget)
    throw cli::UsageError("fgctl topic pub: only " + std::string(dds::topics::kTarget) + " can be published by hand");
  expect_words(line, 3, "pub");
  const int given = (line.words.size() == 3) + args.has("r") + args.has("scenario");
  if (given != 1)
    throw cli::UsageError("fgctl topic pub: give the target as PAYLOAD, --r Y,Z or --scenario FILE (one of them)");
  if (args.has("scenario")) return publish_mission(args);
  record::TargetReference proto = line.words.size() == 3 ? parse_target(line.words[2]) : record::TargetReference();
  if (args.has("r")) {
    for (const double value : parse_numbers(args.get("r"), "--r")) proto.add_r(value);
  }
  if (proto.r_size() == 2) proto.add_r(0.0);
  if (proto.r_size() != 3)
    throw cli::UsageError("fgctl topic pub: r needs 2 or 3 values, got " + std::to_string(proto.r_size()));
  for (const double value : proto.r()) {
    if (!std::isfinite(value)) throw cli::UsageError("fgctl topic pub: r must be finite");
  }
  if (args.has("vehicle")) proto.set_vehicle_id(args.get("vehicle"));
  if (proto.vehicle_id().empty()) proto.set_vehicle_id(services::kDefaultVehicleId);
  if (args.has("run-id")) proto.set_run_id(run_id_option(args));
  const auto wait = seconds_option(args, "wait");
  if (args.has("at")) proto.set_requested_at_s(args.get_double("at"));
  if (args.has("seq")) proto.set_seq(args.get_int("seq"));
  // A non-zero value in the payload counts as given (proto3 does not tell a 0 from no value).
  const bool at_given = args.has("at") || proto.requested_at_s() != 0.0;
  const bool seq_given = args.has("seq") || proto.seq() != 0;
  const bool run_given = proto.run_id() != 0;

  const auto participant = make_inspection_participant(args);
  if (!at_given || !seq_given || !run_given) {
    const MissionView mission = observe_mission(*participant, wait);
    if (!seq_given) proto.set_seq(mission.next_target_seq);
    if (!run_given && mission.state) proto.set_run_id(mission.state->run_id);
    if (!at_given && mission.state) proto.set_requested_at_s(mission.state->sim_time_s);
    if (!at_given && !mission.state) {
      std::cerr << "fgctl topic pub: no " << dds::topics::kPlantState << " within " << args.get("wait")
                << " s; requested_at_s = 0\n";
    }
  }
  dds::TargetReference target;
  record::from_proto(proto, &target);
  return publish_targets(*participant, args, {target});
}

}  // namespace

int topic_command(int argc, char** argv, int first) {
  const CommandLine line = split_command_line(argc, argv, first);
  if (line.words.empty()) {
    const bool help =
        line.options.size() > 1 && (std::string(line.options[1]) == "--help" || std::string(line.options[1]) == "-h");
    (help ? std::cout : std::cerr) << kTopicUsage;
    return help ? cli::kOk : cli::kUsage;
  }
  const std::string& verb = line.words[0];
  if (verb == "list") return list_verb(line);
  if (verb == "echo") return echo_verb(line);
  if (verb == "hz") return hz_verb(line);
  if (verb == "pub") return pub_verb(line);
  std::cerr << "fgctl topic: unknown verb '" << verb << "'\n" << kTopicUsage;
  return cli::kUsage;
}

}  // namespace fg::fgctl
