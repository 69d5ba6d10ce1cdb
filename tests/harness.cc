#include "tests/harness.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/data/synth.h"

namespace camrl::tests {
namespace fs = std::filesystem;

namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

fs::path BuildDir() {
  const std::string bin = CamrlBin();
  return fs::path(bin).parent_path().parent_path();  // <build>/bin/camrl
}

}  // namespace

std::string CamrlBin() {
  // $CAMRL_BIN when set (to test another binary); else the build-time path of camrl.
  const std::string bin = Env("CAMRL_BIN");
  return bin.empty() ? std::string(CAMRL_TESTS_DEFAULT_BIN) : bin;
}

std::string SourceDir() {
  const std::string s = Env("CAMRL_SOURCE_DIR");
  return s.empty() ? std::string(CAMRL_TESTS_SOURCE_DIR) : s;
}

std::string TestConfig(const std::string& name) {
  return (fs::path(SourceDir()) / "tests" / "configs" / name).string();
}

std::string UniqueExperiment(const std::string& tag) {
  return tag + "_" + std::to_string(::getpid());
}

std::string MakeTempDir(const std::string& tag) {
  const fs::path dir = BuildDir() / "tests" / "tmp" / UniqueExperiment(tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string TinyData() {
  const fs::path dir = BuildDir() / "tests" / "data-synth-4";
  const fs::path marker = dir / ".complete";
  fs::create_directories(dir.parent_path());
  const std::string lock_path = (dir.parent_path() / "data-synth-4.lock").string();
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd >= 0) ::flock(fd, LOCK_EX);
  if (!fs::exists(marker)) {
    data::SynthOptions o;
    o.persons = 4;
    o.seed = 11;
    Status s = data::WriteSyntheticHpid(dir.string(), o);
    if (!s.ok()) {
      std::fprintf(stderr, "TinyData: %s\n", s.ToString().c_str());
      std::abort();
    }
    std::ofstream(marker) << "persons=4 seed=11\n";
  }
  if (fd >= 0) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
  }
  return dir.string();
}

std::unique_ptr<cli::ChildProcess> StartProgram(const std::vector<std::string>& argv,
                                                const std::string& log) {
  cli::ChildOptions o;
  o.log_path = log;
  o.parent_death_signal = SIGKILL;
  auto p = cli::ChildProcess::Start(argv, o);
  if (!p.ok()) {
    std::fprintf(stderr, "StartProgram %s: %s\n", argv[0].c_str(), p.status().ToString().c_str());
    std::abort();
  }
  return std::move(p).value();
}

std::unique_ptr<cli::ChildProcess> StartCamrl(const std::vector<std::string>& args,
                                              const std::string& log) {
  std::vector<std::string> argv = {CamrlBin()};
  argv.insert(argv.end(), args.begin(), args.end());
  return StartProgram(argv, log);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::map<std::string, double> ParseKeyValues(const std::string& log, const std::string& prefix) {
  std::istringstream in(ReadFile(log));
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) found = line.substr(prefix.size());
  }
  std::map<std::string, double> kv;
  std::istringstream words(found);
  std::string w;
  while (words >> w) {
    const auto eq = w.find('=');
    if (eq == std::string::npos) continue;
    kv[w.substr(0, eq)] = std::atof(w.c_str() + eq + 1);
  }
  return kv;
}

std::vector<int> ProcessesMentioning(const std::string& needle) {
  std::vector<int> pids;
  DIR* d = ::opendir("/proc");
  if (d == nullptr) return pids;
  const int self = ::getpid();
  while (dirent* e = ::readdir(d)) {
    const int pid = std::atoi(e->d_name);
    if (pid <= 0 || pid == self) continue;
    std::string cmd = ReadFile("/proc/" + std::string(e->d_name) + "/cmdline");
    for (char& c : cmd) {
      if (c == '\0') c = ' ';
    }
    // Zombies have an empty command line and are not running.
    if (cmd.find(needle) != std::string::npos) pids.push_back(pid);
  }
  ::closedir(d);
  return pids;
}

int ChildPid(const std::string& experiment, const std::string& role, const std::string& extra) {
  for (int pid : ProcessesMentioning(experiment)) {
    std::string cmd = ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
    for (char& c : cmd) {
      if (c == '\0') c = ' ';
    }
    if (cmd.find(" " + role + " --config") != std::string::npos &&
        (extra.empty() || cmd.find(extra) != std::string::npos)) {
      return pid;
    }
  }
  return -1;
}

StatsWatch::StatsWatch(std::uint32_t domain, const std::string& experiment) {
  auto p = transport::Participant::Create(domain, experiment);
  if (!p.ok()) {
    std::fprintf(stderr, "StatsWatch: %s\n", p.status().ToString().c_str());
    return;
  }
  participant_ = *p;
  auto s = transport::StatsSubscriber::Create(*participant_);
  if (!s.ok()) {
    std::fprintf(stderr, "StatsWatch: %s\n", s.status().ToString().c_str());
    return;
  }
  subscriber_ = std::move(s).value();
}

std::optional<transport::RoleStats> StatsWatch::Get(const std::string& role, std::uint32_t id) const {
  return subscriber_ ? subscriber_->Latest(role, id) : std::nullopt;
}

std::vector<transport::RoleStats> StatsWatch::All() const {
  return subscriber_ ? subscriber_->Latest() : std::vector<transport::RoleStats>{};
}

bool StatsWatch::WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}

}  // namespace camrl::tests
