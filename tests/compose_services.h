// The services of deploy/docker/docker-compose.yml as the tests run them outside containers:
// command, health check, environment, mounts, address and placement, after compose's
// ${VAR:-default} interpolation. Container paths in commands are translated to host paths
// through a table the test gives (e.g. /data -> the tiny synthetic set), and each of those
// paths must be a mount target of the service (or inside the image's /opt/camrl), so a
// command that uses something its container does not have fails the test.
#ifndef CAMRL_TESTS_COMPOSE_SERVICES_H_
#define CAMRL_TESTS_COMPOSE_SERVICES_H_

#include <map>
#include <string>
#include <vector>

#include "common/status.h"
#include "tests/compose_yaml.h"

namespace camrl::tests {

struct ComposeService {
  std::string name;
  std::vector<std::string> command;      // after interpolation, without the entry point
  std::vector<std::string> healthcheck;  // the "CMD" test's argv (argv[0] a container path)
  std::map<std::string, std::string> environment;
  std::map<std::string, std::string> mounts;  // container target -> host source (as written)
  std::string ipv4_address;
  std::string restart;
  std::vector<std::string> placement;  // deploy.placement.constraints
};

struct ComposeFile {
  YamlNode root;
  std::string dir;  // directory of the compose file (relative sources are resolved from it)
  std::vector<ComposeService> services;  // file order
  const ComposeService* Find(const std::string& name) const;
};

// deploy/docker/docker-compose.yml of the source tree.
std::string ComposePath();

// Parses and interpolates with `vars` (the rest of compose's variables take their defaults).
StatusOr<ComposeFile> LoadCompose(const std::string& path, const std::map<std::string, std::string>& vars);

// Translates the container paths of `argv` by `paths` (container path prefix -> host path).
// Fails when an absolute path argument is neither under a mount target of `service` nor
// under /opt/camrl or /var/lib/camrl (the image), or has no translation.
StatusOr<std::vector<std::string>> ToHostArgv(const ComposeService& service, const std::vector<std::string>& argv,
                                              const std::map<std::string, std::string>& paths);

// The value following `flag` in `argv`, or "" when the flag is absent or last.
std::string FlagValue(const std::vector<std::string>& argv, const std::string& flag);

// Of `services` ("role id", e.g. "actor 1"), those with no row in the services record
// `csv_text` (`wall_s,role,id,key,value`, tools/run/run_services_log.h).
std::vector<std::string> UnrecordedServices(const std::string& csv_text, const std::vector<std::string>& services);

}  // namespace camrl::tests

#endif  // CAMRL_TESTS_COMPOSE_SERVICES_H_
