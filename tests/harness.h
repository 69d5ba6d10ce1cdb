// Helpers of the multi-process tests: real `camrl` processes (found through the env var
// CAMRL_BIN that ctest sets) in their own process groups, killed by their guard on every
// exit path; tiny synthetic data generated once per build tree; a stats monitor on the
// test's own domain and experiment.
#ifndef CAMRL_TESTS_HARNESS_H_
#define CAMRL_TESTS_HARNESS_H_

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tools/run/run_process.h"
#include "common/transport/participant.h"
#include "common/transport/stats_channel.h"

namespace camrl::tests {

// $CAMRL_BIN, else <build>/bin/camrl of this build tree.
std::string CamrlBin();
std::string SourceDir();
// $CAMRL_SOURCE_DIR/tests/configs/<name>.
std::string TestConfig(const std::string& name);
// A fresh directory under the build tree's tests/tmp, named after `tag` and the pid.
std::string MakeTempDir(const std::string& tag);
// "<tag>_<pid>": an experiment name no other test run uses.
std::string UniqueExperiment(const std::string& tag);

// Synthetic HPID persons 1..4 (train 1-3, test 4 in the test configs), written once per
// build tree (file lock + marker, safe under ctest -j).
std::string TinyData();

// Starts `camrl <args...>` with stdout+stderr into `log`; the guard SIGKILLs its process
// group when destroyed, and the child gets SIGKILL if the test process dies.
std::unique_ptr<cli::ChildProcess> StartCamrl(const std::vector<std::string>& args,
                                              const std::string& log);
std::unique_ptr<cli::ChildProcess> StartProgram(const std::vector<std::string>& argv,
                                                const std::string& log);

// The "key=value" pairs of the last line of `log` that starts with `prefix`.
std::map<std::string, double> ParseKeyValues(const std::string& log, const std::string& prefix);
std::string ReadFile(const std::string& path);

// Pids of live processes whose command line contains `needle` (excluding this one).
std::vector<int> ProcessesMentioning(const std::string& needle);
// The pid of the `camrl <role>` child of experiment `experiment` whose command line also
// has `extra` (e.g. "--id 1 "); -1 when there is none.
int ChildPid(const std::string& experiment, const std::string& role, const std::string& extra = "");

// Watches the stats topic of one experiment.
class StatsWatch {
 public:
  StatsWatch(std::uint32_t domain, const std::string& experiment);
  bool ok() const { return subscriber_ != nullptr; }
  std::optional<transport::RoleStats> Get(const std::string& role, std::uint32_t id) const;
  std::vector<transport::RoleStats> All() const;
  // Polls every 50 ms until pred() or the timeout; returns pred()'s last value.
  static bool WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

 private:
  std::optional<transport::Participant> participant_;
  std::unique_ptr<transport::StatsSubscriber> subscriber_;
};

}  // namespace camrl::tests

#endif  // CAMRL_TESTS_HARNESS_H_
