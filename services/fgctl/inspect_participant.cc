#include "services/fgctl/inspect_participant.h"

#include "common/dds/keystore.h"

#include <cstdio>

namespace fg::fgctl {

namespace {
char kVerbose[] = "--verbose";
}  // namespace

std::vector<cli::OptionSpec> dds_inspection_options() {
  return {{"domain", "ID", "DDS domain id", "0"},
          {"dds-vendor", "NAME", "cyclonedds | fastdds ($FG_DDS_VENDOR, else cyclonedds)", ""},
          {"dds-config", "FILE", "vendor XML config (default: built-in loopback)", ""},
          {"keystore", "DIR",
           "DDS Security: the keystore of a secure system (default: $FG_KEYSTORE; fgctl run's own is "
           "~/.cache/fgnmpc/keystore)",
           ""},
          {"identity", "NAME", "the keystore's identity to take", "inspector"},
          {"insecure", "", "no DDS Security, even with $FG_KEYSTORE set", ""}};
}

std::unique_ptr<dds::Participant> make_inspection_participant(const cli::Args& args) {
  dds::ParticipantConfig config;
  config.domain_id = args.get_int("domain");
  if (config.domain_id < 0 || config.domain_id > 232) throw cli::UsageError("--domain: must be in 0..232");
  try {
    config.vendor = dds::resolve_vendor(args.get("dds-vendor"));
  } catch (const dds::DdsError& e) {
    throw cli::UsageError(e.what());
  }
  config.config_file = args.get("dds-config");
  config.name = "fgctl";
  if (args.has("insecure") && args.has("keystore")) throw cli::UsageError("--insecure and --keystore: choose one");
  const std::string keystore = args.has("keystore") ? args.get("keystore") : dds::env_keystore_dir();
  if (!keystore.empty() && !args.has("insecure")) config.security = dds::identity_files(keystore, args.get("identity"));
  return dds::Participant::create(config);
}

std::string secure_system_hint(const cli::Args& args) {
  if (!args.has("insecure") && (args.has("keystore") || !dds::env_keystore_dir().empty())) return "";
  const std::string runs = dds::default_keystore_dir();
  return " (a system with DDS Security, as fgctl run flies by default, is seen only with --keystore DIR" +
         (runs.empty() ? std::string(")") : ": fgctl run's is " + runs + ")");
}

CommandLine split_command_line(int argc, char** argv, int first) {
  CommandLine out;
  out.options.push_back(argv[0]);
  int i = first;
  for (; i < argc && argv[i][0] != '-'; ++i) out.words.emplace_back(argv[i]);
  for (; i < argc; ++i) out.options.push_back(std::string(argv[i]) == "-v" ? kVerbose : argv[i]);
  return out;
}

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace fg::fgctl
