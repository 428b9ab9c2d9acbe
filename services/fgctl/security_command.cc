#include "services/fgctl/security_command.h"

#include "common/dds/keystore.h"
#include "services/fgctl/inspect_participant.h"

#include <iostream>

namespace fg::fgctl {
namespace {

const char* kSecurityUsage =
    "usage: fgctl security <verb> [options]\n\n"
    "  create-keystore DIR         a CA and the signed governance in DIR, and every identity of the\n"
    "                              system (plant_sim perception governor nmpc mission recorder inspector)\n"
    "  create-identity DIR NAME    one identity of the system, or with --publish/--subscribe one of your own\n";

std::vector<std::string> topic_list(const std::string& text) {
  std::vector<std::string> topics;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) topics.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return topics;
}

int create_keystore_verb(const CommandLine& line) {
  cli::Args args("fgctl security create-keystore",
                 "Makes DIR a DDS Security keystore (with the openssl command): a CA, the governance every\n"
                 "participant of the system uses (authentication required, discovery and data encrypted),\n"
                 "signed, and one identity per service, for the mission, the recorder and a read-only\n"
                 "inspector, each with permissions that follow the topic table. What exists is kept.",
                 {{"json", "", "print {\"keystore\": DIR, \"identities\": [...]}", ""}});
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  if (line.words.size() != 2) throw cli::UsageError("fgctl security create-keystore: expected DIR");
  const std::string& dir = line.words[1];
  dds::create_system_keystore(dir);
  std::string names;
  for (const auto& name : dds::system_identities()) names += (names.empty() ? "\"" : ",\"") + name + "\"";
  if (args.has("json")) std::cout << "{\"keystore\":" << json_string(dir) << ",\"identities\":[" << names << "]}\n";
  else std::cerr << "fgctl security: keystore " << dir << " with identities " << names << '\n';
  return cli::kOk;
}

int create_identity_verb(const CommandLine& line) {
  cli::Args args("fgctl security create-identity",
                 "Adds identity NAME to the keystore DIR: a key, a certificate signed by its CA and signed\n"
                 "permissions. A name of the system gets its grants from the topic table; another name\n"
                 "needs --publish and/or --subscribe.",
                 {{"publish", "TOPICS", "comma-separated topics it may write", ""},
                  {"subscribe", "TOPICS", "comma-separated topics it may read (* for all)", ""}});
  if (!args.parse(static_cast<int>(line.options.size()), const_cast<char**>(line.options.data()), 1)) return cli::kOk;
  if (line.words.size() != 3) throw cli::UsageError("fgctl security create-identity: expected DIR NAME");
  dds::Grants grants = dds::system_grants(line.words[2]);
  if (args.has("publish") || args.has("subscribe"))
    grants = {topic_list(args.get("publish")), topic_list(args.get("subscribe"))};
  if (grants.publish.empty() && grants.subscribe.empty())
    throw cli::UsageError("fgctl security create-identity: '" + line.words[2] +
                          "' is not an identity of the system; give --publish and/or --subscribe");
  dds::create_identity(line.words[1], line.words[2], grants);
  std::cerr << "fgctl security: identity " << line.words[2] << " in " << line.words[1] << '\n';
  return cli::kOk;
}

}  // namespace

int security_command(int argc, char** argv, int first) {
  const CommandLine line = split_command_line(argc, argv, first);
  if (line.words.empty()) {
    const bool help =
        line.options.size() > 1 && (std::string(line.options[1]) == "--help" || std::string(line.options[1]) == "-h");
    (help ? std::cout : std::cerr) << kSecurityUsage;
    return help ? cli::kOk : cli::kUsage;
  }
  if (line.words[0] == "create-keystore") return create_keystore_verb(line);
  if (line.words[0] == "create-identity") return create_identity_verb(line);
  std::cerr << "fgctl security: unknown verb '" << line.words[0] << "'\n" << kSecurityUsage;
  return cli::kUsage;
}

}  // namespace fg::fgctl
