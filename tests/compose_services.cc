#include "tests/compose_services.h"

#include <filesystem>

#include "tests/harness.h"

namespace camrl::tests {
namespace {

StatusOr<std::vector<std::string>> InterpolateAll(const std::vector<std::string>& in,
                                                  const std::map<std::string, std::string>& vars) {
  std::vector<std::string> out;
  for (const auto& s : in) {
    CAMRL_ASSIGN_OR_RETURN(std::string v, Interpolate(s, vars));
    out.push_back(std::move(v));
  }
  return out;
}

bool UnderPrefix(const std::string& path, const std::string& prefix) {
  return path == prefix || (path.size() > prefix.size() && path.rfind(prefix, 0) == 0 &&
                            (prefix.back() == '/' || path[prefix.size()] == '/'));
}

}  // namespace

std::string ComposePath() { return SourceDir() + "/deploy/docker/docker-compose.yml"; }

const ComposeService* ComposeFile::Find(const std::string& name) const {
  for (const auto& s : services) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

StatusOr<ComposeFile> LoadCompose(const std::string& path, const std::map<std::string, std::string>& vars) {
  ComposeFile f;
  CAMRL_ASSIGN_OR_RETURN(f.root, ParseYamlFile(path));
  f.dir = std::filesystem::path(path).parent_path().string();
  const YamlNode* services = f.root.Find("services");
  if (services == nullptr || !services->is_map()) return InvalidArgumentError(path + ": no services map");
  for (const auto& [name, node] : services->map) {
    ComposeService s;
    s.name = name;
    const std::string where = path + ": services." + name;
    const YamlNode* cmd = node.Find("command");
    if (cmd == nullptr || !cmd->is_list()) return InvalidArgumentError(where + ".command: must be a list");
    CAMRL_ASSIGN_OR_RETURN(s.command, InterpolateAll(cmd->Strings(), vars));
    if (const YamlNode* t = node.At({"healthcheck", "test"})) {
      std::vector<std::string> test = t->Strings();
      if (test.empty() || test[0] != "CMD") {
        return InvalidArgumentError(where + ".healthcheck.test: must be [\"CMD\", ...]");
      }
      test.erase(test.begin());
      CAMRL_ASSIGN_OR_RETURN(s.healthcheck, InterpolateAll(test, vars));
    }
    if (const YamlNode* env = node.Find("environment")) {
      if (!env->is_map()) return InvalidArgumentError(where + ".environment: must be a map");
      for (const auto& [k, v] : env->map) {
        CAMRL_ASSIGN_OR_RETURN(s.environment[k], Interpolate(v.scalar, vars));
      }
    }
    if (const YamlNode* vols = node.Find("volumes")) {
      for (const auto& v : vols->Strings()) {
        CAMRL_ASSIGN_OR_RETURN(std::string m, Interpolate(v, vars));
        const auto c1 = m.find(':');
        if (c1 == std::string::npos) return InvalidArgumentError(where + ".volumes: '" + m + "' is not SOURCE:TARGET");
        const auto c2 = m.find(':', c1 + 1);
        s.mounts[m.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1)] = m.substr(0, c1);
      }
    }
    if (const YamlNode* nets = node.Find("networks"); nets != nullptr && nets->is_map()) {
      for (const auto& [net, cfg] : nets->map) {
        if (const YamlNode* a = cfg.Find("ipv4_address")) s.ipv4_address = a->scalar;
      }
    }
    if (const YamlNode* r = node.Find("restart")) s.restart = r->scalar;
    if (const YamlNode* c = node.At({"deploy", "placement", "constraints"})) s.placement = c->Strings();
    f.services.push_back(std::move(s));
  }
  return f;
}

StatusOr<std::vector<std::string>> ToHostArgv(const ComposeService& service, const std::vector<std::string>& argv,
                                              const std::map<std::string, std::string>& paths) {
  std::vector<std::string> out;
  for (const auto& a : argv) {
    if (a.empty() || a[0] != '/') {
      out.push_back(a);
      continue;
    }
    // The image holds /opt/camrl (binary, configs, DDS files) and the state directory
    // /var/lib/camrl (accounting files), both owned by the image's user.
    bool mounted = UnderPrefix(a, "/opt/camrl") || UnderPrefix(a, "/var/lib/camrl");
    for (const auto& [target, source] : service.mounts) mounted = mounted || UnderPrefix(a, target);
    if (!mounted) {
      return InvalidArgumentError("service " + service.name + ": '" + a +
                                  "' is neither mounted into the container nor part of the image");
    }
    std::string best;
    for (const auto& [prefix, host] : paths) {
      if (UnderPrefix(a, prefix) && prefix.size() > best.size()) best = prefix;
    }
    if (best.empty()) return InvalidArgumentError("service " + service.name + ": no host path for '" + a + "'");
    out.push_back(paths.at(best) + a.substr(best.size()));
  }
  return out;
}

std::string FlagValue(const std::vector<std::string>& argv, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
    if (argv[i] == flag) return argv[i + 1];
  }
  return "";
}

std::vector<std::string> UnrecordedServices(const std::string& csv_text, const std::vector<std::string>& services) {
  std::vector<std::string> missing;
  for (const auto& s : services) {
    const auto space = s.find(' ');
    const std::string row = "," + s.substr(0, space) + "," + s.substr(space + 1) + ",";
    if (csv_text.find(row) == std::string::npos) missing.push_back(s);
  }
  return missing;
}

}  // namespace camrl::tests
