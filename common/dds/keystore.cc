#include "common/dds/keystore.h"

#include "common/dds/config_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fg::dds {

namespace {

namespace fs = std::filesystem;

constexpr const char* kXmlHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
    "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_";
const std::string kDomains =
    "<domains><id_range><min>0</min><max>" + std::to_string(kMaxSecureDomainId) + "</max></id_range></domains>";

// `openssl ARGS...`; throws DdsError with openssl's stderr when it fails.
void openssl(const std::vector<std::string>& args) {
  int err[2];
  if (pipe(err) != 0) throw DdsError(std::string("keystore: pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw DdsError(std::string("keystore: fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(err[1], STDERR_FILENO);
    dup2(err[1], STDOUT_FILENO);
    close(err[0]);
    close(err[1]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>("openssl"));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp("openssl", argv.data());
    _exit(127);
  }
  close(err[1]);
  std::string output;
  char buffer[512];
  for (ssize_t n; (n = read(err[0], buffer, sizeof buffer)) > 0;) output.append(buffer, static_cast<std::size_t>(n));
  close(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw DdsError("keystore: openssl " + args.front() + " failed" +
                   (code == 127 ? " (is the openssl command installed?)" : "") + ": " + output);
  }
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!(out << text)) throw DdsError("keystore: cannot write '" + path.string() + "'");
}

// Signs `xml` with the CA as S/MIME (clear text), the form both vendors' access control reads.
void sign(const fs::path& dir, const fs::path& xml, const fs::path& p7s) {
  openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer", (dir / "ca.pem").string(),
           "-inkey", (dir / "ca.key").string()});
}

// `text` written to `xml` and signed into `p7s`, unless both are there and `xml` already says
// `text`: a keystore made before the governance or a grant changed gets today's, signed again
// (the identity's key and certificate stay), instead of keeping the old permissions in force.
void write_signed(const fs::path& dir, const fs::path& xml, const fs::path& p7s, const std::string& text) {
  if (fs::exists(p7s)) {
    std::ifstream in(xml);
    std::stringstream current;
    current << in.rdbuf();
    if (in && current.str() == text) return;
  }
  write_file(xml, text);
  sign(dir, xml, p7s);
}

std::string governance_xml() {
  std::ostringstream x;
  x << kXmlHead << "domain_governance.xsd\">\n<domain_access_rules>\n <domain_rule>\n  " << kDomains << "\n"
    << "  <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "  <enable_join_access_control>true</enable_join_access_control>\n"
    << "  <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "  <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "  <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "  <topic_access_rules>\n   <topic_rule>\n    <topic_expression>*</topic_expression>\n"
    << "    <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "    <enable_liveliness_protection>false</enable_liveliness_protection>\n"
    << "    <enable_read_access_control>true</enable_read_access_control>\n"
    << "    <enable_write_access_control>true</enable_write_access_control>\n"
    << "    <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
    << "    <data_protection_kind>ENCRYPT</data_protection_kind>\n"
    << "   </topic_rule>\n  </topic_access_rules>\n </domain_rule>\n</domain_access_rules>\n</dds>\n";
  return x.str();
}

std::string topics_xml(const std::vector<std::string>& topics) {
  std::string x = "<topics>";
  for (const auto& t : topics) x += "<topic>" + t + "</topic>";
  return x + "</topics>";
}

std::string permissions_xml(const std::string& name, const Grants& grants) {
  std::ostringstream x;
  x << kXmlHead << "permissions.xsd\">\n<permissions>\n <grant name=\"" << name << "\">\n"
    << "  <subject_name>CN=" << name << "</subject_name>\n"
    << "  <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>\n"
    << "  <allow_rule>\n   " << kDomains << "\n";
  if (!grants.publish.empty()) x << "   <publish>" << topics_xml(grants.publish) << "</publish>\n";
  if (!grants.subscribe.empty()) x << "   <subscribe>" << topics_xml(grants.subscribe) << "</subscribe>\n";
  x << "  </allow_rule>\n  <default>DENY</default>\n </grant>\n</permissions>\n</dds>\n";
  return x.str();
}

}  // namespace

std::vector<std::string> system_identities() {
  return {"plant_sim", "perception", "governor", "nmpc", "mission", "recorder", "inspector", "fgctl"};
}

// The topic table: each topic has one writing service; the recorder and the inspector read them all.
Grants system_grants(const std::string& identity) {
  namespace t = topics;
  if (identity == "plant_sim") return {{t::kPlantState}, {t::kControlCommand}};
  if (identity == "perception") return {{t::kObstacles, t::kSafety}, {t::kPlantState}};
  if (identity == "governor")
    return {{t::kControlCommand, t::kNmpcRequest, t::kGovernorStatus},
            {t::kPlantState, t::kTarget, t::kObstacles, t::kNmpcSolution}};
  if (identity == "nmpc") return {{t::kNmpcSolution}, {t::kNmpcRequest, t::kObstacles}};
  if (identity == "mission") return {{t::kTarget}, {t::kPlantState}};
  if (identity == "recorder" || identity == "inspector") return {{}, {"*"}};
  if (identity == "fgctl") return {{t::kTarget}, {"*"}};  // fgctl run: the mission and the recorder in one process
  return {};
}

void create_keystore(const std::string& dir) {
  const fs::path d(dir);
  std::error_code error;
  fs::create_directories(d / "identities", error);
  if (error) throw DdsError("keystore: cannot create '" + dir + "': " + error.message());
  if (!fs::exists(d / "ca.pem")) {
    openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout",
             (d / "ca.key").string(), "-out", (d / "ca.pem").string(), "-days", "3650", "-subj", "/CN=fgnmpc CA"});
    fs::permissions(d / "ca.key", fs::perms::owner_read | fs::perms::owner_write, error);
  }
  write_signed(d, d / "governance.xml", d / "governance.p7s", governance_xml());
}

void create_identity(const std::string& dir, const std::string& name, const Grants& grants) {
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    throw DdsError("keystore: identity name '" + name + "' must be of a-z 0-9 _ -");
  const fs::path d(dir), id = d / "identities" / name;
  if (!fs::exists(d / "ca.pem")) throw DdsError("keystore: '" + dir + "' has no CA (create the keystore first)");
  if (fs::exists(id / "cert.pem") && fs::exists(id / "key.pem")) {
    write_signed(d, id / "permissions.xml", id / "permissions.p7s", permissions_xml(name, grants));
    return;
  }
  std::error_code error;
  fs::create_directories(id, error);
  if (error) throw DdsError("keystore: cannot create '" + id.string() + "': " + error.message());
  openssl({"req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout",
           (id / "key.pem").string(), "-out", (id / "cert.csr").string(), "-subj", "/CN=" + name});
  openssl({"x509", "-req", "-in", (id / "cert.csr").string(), "-CA", (d / "ca.pem").string(), "-CAkey",
           (d / "ca.key").string(), "-CAcreateserial", "-out", (id / "cert.pem").string(), "-days", "3650"});
  fs::remove(id / "cert.csr", error);
  fs::permissions(id / "key.pem", fs::perms::owner_read | fs::perms::owner_write, error);
  write_signed(d, id / "permissions.xml", id / "permissions.p7s", permissions_xml(name, grants));
}

void create_system_keystore(const std::string& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw DdsError("keystore: cannot create '" + dir + "': " + error.message());
  fs::permissions(dir, fs::perms::owner_all, error);  // it holds the CA's and every identity's key
  const std::string lock_path = (fs::path(dir) / ".lock").string();
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (lock < 0) throw DdsError("keystore: cannot open '" + lock_path + "': " + std::strerror(errno));
  struct Unlock {
    int fd;
    ~Unlock() { close(fd); }  // closing drops the flock
  } unlock{lock};
  while (flock(lock, LOCK_EX) != 0)
    if (errno != EINTR) throw DdsError("keystore: cannot lock '" + lock_path + "': " + std::strerror(errno));
  create_keystore(dir);
  for (const auto& name : system_identities()) create_identity(dir, name, system_grants(name));
}

std::string env_keystore_dir() {
  const char* dir = std::getenv("FG_KEYSTORE");
  return dir ? dir : "";
}

std::string default_keystore_dir() {
  if (const std::string dir = env_keystore_dir(); !dir.empty()) return dir;
  if (const char* cache = std::getenv("XDG_CACHE_HOME"); cache && *cache)
    return std::string(cache) + "/fgnmpc/keystore";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/fgnmpc/keystore";
  return "";
}

SecurityFiles identity_files(const std::string& dir, const std::string& name) {
  const fs::path d(dir), id = d / "identities" / name;
  SecurityFiles f;
  f.identity_ca = (d / "ca.pem").string();
  f.permissions_ca = f.identity_ca;
  f.governance = (d / "governance.p7s").string();
  f.identity_certificate = (id / "cert.pem").string();
  f.private_key = (id / "key.pem").string();
  f.permissions = (id / "permissions.p7s").string();
  for (const std::string* file :
       {&f.identity_ca, &f.governance, &f.identity_certificate, &f.private_key, &f.permissions})
    if (!fs::is_regular_file(*file))
      throw ConfigFileError("keystore '" + dir + "': identity '" + name + "' lacks " + *file);
  return f;
}

}  // namespace fg::dds
