#include "common/transport/dds_config.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#ifndef CAMRL_SOURCE_DIR_AT_BUILD
#define CAMRL_SOURCE_DIR_AT_BUILD ""
#endif

namespace camrl::transport {
namespace {

bool FileExists(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

std::string ExecutableDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  std::string path(buf, static_cast<std::size_t>(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "" : path.substr(0, slash);
}

// min(4 MiB, net.core.rmem_max): a socket buffer minimum above rmem_max fails participant
// creation on an unprivileged host.
std::string ReceiveBufferSize() {
  long long want = 4ll << 20;
  std::ifstream f("/proc/sys/net/core/rmem_max");
  long long rmem_max = 0;
  if (f >> rmem_max && rmem_max > 0) want = std::min(want, rmem_max);
  return std::to_string(want) + "B";
}

std::string Configure() {
  if (std::getenv("CAMRL_DDS_RCVBUF") == nullptr) {
    setenv("CAMRL_DDS_RCVBUF", ReceiveBufferSize().c_str(), 1);
  }
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') return uri;
  std::vector<std::string> candidates;
  if (const char* c = std::getenv("CAMRL_DDS_CONFIG")) candidates.push_back(c);
  const std::string exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    candidates.push_back(exe_dir + "/../../deploy/cyclonedds.xml");
    candidates.push_back(exe_dir + "/../share/camrl/cyclonedds.xml");
  }
  if (const char* s = std::getenv("CAMRL_SOURCE_DIR")) candidates.push_back(std::string(s) + "/deploy/cyclonedds.xml");
  if (*CAMRL_SOURCE_DIR_AT_BUILD) candidates.push_back(std::string(CAMRL_SOURCE_DIR_AT_BUILD) + "/deploy/cyclonedds.xml");
  for (const auto& path : candidates) {
    if (FileExists(path)) {
      char resolved[4096];
      const std::string abs = realpath(path.c_str(), resolved) ? resolved : path;
      const std::string uri = "file://" + abs;
      setenv("CYCLONEDDS_URI", uri.c_str(), 1);
      return uri;
    }
  }
  return "";
}

// argv[1] of this process: the camrl subcommand.
std::string Subcommand() {
  std::ifstream f("/proc/self/cmdline");
  std::string arg0, arg1;
  std::getline(f, arg0, '\0');
  std::getline(f, arg1, '\0');
  return arg1;
}

}  // namespace

std::optional<DdsSecurity> DdsSecurityInEffect() {
  const char* dir = std::getenv("CAMRL_DDS_SECURITY_DIR");
  if (dir == nullptr || *dir == '\0') return std::nullopt;
  DdsSecurity s;
  s.dir = dir;
  if (const char* r = std::getenv("CAMRL_DDS_SECURITY_ROLE"); r != nullptr && *r != '\0') {
    s.role = r;
  } else {
    const std::string sub = Subcommand();
    s.role = (sub == "replay" || sub == "learner" || sub == "actor") ? sub : "operator";
  }
  return s;
}

void EnableDdsSecurity(const std::string& dir) {
  char resolved[4096];
  const std::string abs = realpath(dir.c_str(), resolved) ? resolved : dir;
  setenv("CAMRL_DDS_SECURITY_DIR", abs.c_str(), 1);
}

Status CheckDdsSecurityFiles(const DdsSecurity& s, const std::string& experiment) {
  for (const std::string& f : {std::string("ca.pem"), s.role + "_cert.pem", s.role + "_key.pem",
                               std::string("governance.p7s"), "permissions_" + s.role + ".p7s"}) {
    const std::string path = s.dir + "/" + f;
    if (!FileExists(path)) {
      return NotFoundError("DDS Security (role " + s.role + "): " + path +
                           " is missing or unreadable: run deploy/security/gen.sh " + experiment + " " + s.dir);
    }
  }
  return Status::Ok();
}

std::string ConfigureDdsEnvironment() {
  static std::once_flag once;
  static std::string uri;
  std::call_once(once, [] { uri = Configure(); });
  return uri;
}

}  // namespace camrl::transport
