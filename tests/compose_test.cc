// deploy/docker/ checked without Docker. The compose file is parsed
// (tests/compose_yaml.h) and held to the deployment rules (static addresses, unicast peers
// listing every service, multicast off, health checks, restart policies, volumes, replay
// and the recording monitor beside the learner); the Dockerfile is checked line by line;
// then every service's command and health check is run outside containers on loopback (DDS
// domain 221), with the container paths translated to host paths, so a command the binary
// does not accept fails, and the monitor's record is checked for every service.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tools/run/run_accounting.h"
#include "tools/run/run_plan.h"
#include "tests/compose_services.h"
#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

std::map<std::string, std::string> DefaultVars() { return {}; }

TEST(ComposeYaml, ReadsTheSubsetAndRefusesWhatItDoesNotKnowWithTheLine) {
  auto y = ParseYaml("a:\n  b: \"x # not a comment\"  # a comment\n  c: [\"1\", two, '3']\n"
                     "  d:\n    - e: 1\n      f: 2\n    - plain\n",
                     "t.yml");
  ASSERT_TRUE(y.ok()) << y.status().ToString();
  EXPECT_EQ(y->At({"a", "b"})->scalar, "x # not a comment");
  EXPECT_EQ(y->At({"a", "c"})->Strings(), (std::vector<std::string>{"1", "two", "3"}));
  const YamlNode* d = y->At({"a", "d"});
  ASSERT_TRUE(d && d->is_list() && d->list.size() == 2);
  EXPECT_EQ(d->list[0].Find("f")->scalar, "2");
  EXPECT_EQ(d->list[1].scalar, "plain");
  for (const char* bad : {"a: &x 1\n", "a: *x\n", "a: |\n  text\n", "a: {b: 1}\n", "a: 1\na: 2\n", "a:\n\tb: 1\n"}) {
    auto r = ParseYaml(bad, "bad.yml");
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.status().message().find("bad.yml:"), std::string::npos) << r.status().message();
    }
  }
}

TEST(ComposeYaml, InterpolatesLikeCompose) {
  EXPECT_EQ(*Interpolate("/runs/${E:-camrl}", {}), "/runs/camrl");
  EXPECT_EQ(*Interpolate("/runs/${E:-camrl}", {{"E", "x1"}}), "/runs/x1");
  EXPECT_EQ(*Interpolate("$${E}", {}), "${E}");
  EXPECT_FALSE(Interpolate("${E}", {}).ok());
}

TEST(ComposeFile, HasReplayLearnerAndActorsWithStaticAddressesPeersHealthChecksAndRestarts) {
  auto f = LoadCompose(ComposePath(), DefaultVars());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  const std::string subnet = f->root.At({"networks", "camrl", "ipam", "config"})->list.at(0).Find("subnet")->scalar;
  ASSERT_EQ(subnet.substr(subnet.size() - 5), ".0/24") << subnet;
  const std::string net = subnet.substr(0, subnet.size() - 4);  // "172.28.0."
  ASSERT_NE(f->root.At({"volumes"})->Find("runs"), nullptr) << "no named volume for the run directories";

  std::set<std::string> addresses;
  int actors = 0;
  for (const auto& s : f->services) {
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.ipv4_address.rfind(net, 0), 0u) << "static address " << s.ipv4_address << " outside " << subnet;
    EXPECT_TRUE(addresses.insert(s.ipv4_address).second) << "address used twice";
    EXPECT_TRUE(s.restart == "on-failure" || s.restart == "unless-stopped" || s.restart == "always") << s.restart;
    ASSERT_FALSE(s.healthcheck.empty()) << "no health check";
    EXPECT_EQ(s.healthcheck[0], "/opt/camrl/build/bin/camrl");
    ASSERT_FALSE(s.command.empty());
    EXPECT_EQ(s.command[0], s.name.rfind("actor-", 0) == 0 ? "actor" : s.name);
    if (s.command[0] == "actor") ++actors;
  }
  ASSERT_NE(f->Find("replay"), nullptr);
  ASSERT_NE(f->Find("learner"), nullptr);
  EXPECT_GE(actors, 2);

  // DDS: every service lists every address as a peer, multicast off in the mounted XML.
  for (const auto& s : f->services) {
    SCOPED_TRACE(s.name);
    std::set<std::string> peers;
    for (const auto& [k, v] : s.environment) {
      if (k.rfind("CAMRL_DDS_PEERS_", 0) == 0) peers.insert(v);
    }
    EXPECT_EQ(peers, addresses);
    const std::string uri = s.environment.count("CYCLONEDDS_URI") ? s.environment.at("CYCLONEDDS_URI") : "";
    ASSERT_EQ(uri.rfind("file://", 0), 0u) << "CYCLONEDDS_URI " << uri;
    const std::string target = uri.substr(7);
    ASSERT_TRUE(s.mounts.count(target)) << target << " is not mounted";
    const std::string xml = ReadFile(f->dir + "/" + s.mounts.at(target));
    EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
    EXPECT_NE(xml.find("${CAMRL_DDS_IFACE"), std::string::npos);
    for (const auto& [k, v] : s.environment) {
      if (k.rfind("CAMRL_DDS_PEERS_", 0) != 0) continue;
      EXPECT_NE(xml.find("<Peer address=\"${" + k + ":-"), std::string::npos)
          << k << " has no <Peer> slot in the mounted XML, so that address is never contacted";
    }
  }

  // Placement: replay beside the learner (same constraint), actors unconstrained.
  const auto* replay = f->Find("replay");
  const auto* learner = f->Find("learner");
  EXPECT_FALSE(replay->placement.empty());
  EXPECT_EQ(replay->placement, learner->placement);
  std::set<std::string> ids;
  for (const auto& s : f->services) {
    if (s.command[0] != "actor") continue;
    SCOPED_TRACE(s.name);
    EXPECT_TRUE(s.placement.empty()) << "actors may run anywhere";
    EXPECT_TRUE(s.mounts.count("/data"));
    for (std::size_t i = 0; i + 1 < s.command.size(); ++i) {
      if (s.command[i] == "--id") ids.insert(s.command[i + 1]);
      if (s.command[i] == "--actors") {
        EXPECT_EQ(s.command[i + 1], std::to_string(actors));
      }
    }
  }
  std::set<std::string> want;
  for (int i = 0; i < actors; ++i) want.insert(std::to_string(i));
  EXPECT_EQ(ids, want) << "actor ids must be 0..N-1, once each";
  EXPECT_TRUE(learner->mounts.count("/runs"));
  EXPECT_TRUE(learner->mounts.count("/data"));

  // The monitor keeps the services record in the learner's run directory, on the same
  // volume and so on the learner's host.
  const auto* monitor = f->Find("monitor");
  ASSERT_NE(monitor, nullptr) << "no service records the services' stats";
  EXPECT_EQ(FlagValue(monitor->command, "--record"), FlagValue(learner->command, "--run-dir"));
  EXPECT_FALSE(FlagValue(monitor->command, "--record").empty());
  ASSERT_TRUE(monitor->mounts.count("/runs"));
  EXPECT_EQ(monitor->mounts.at("/runs"), learner->mounts.at("/runs"));
  EXPECT_EQ(monitor->placement, learner->placement);
}

// The containers run exactly what `camrl run` would start (tools/run/run_plan.h), with the
// config file at its mount point instead of <run_dir>/camrl-run.pbtxt and the chunk
// accounting files in the container's own /var/lib/camrl instead of <run_dir>/accounting.
TEST(ComposeFile, CommandsAreTheOnesCamrlRunGivesItsChildren) {
  auto f = LoadCompose(ComposePath(), {{"CAMRL_DOMAIN", "7"}, {"CAMRL_EXPERIMENT", "exp7"}});
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  int actors = 0;
  for (const auto& s : f->services) actors += s.command[0] == "actor";
  cli::RunOverrides o;
  o.actors = actors;
  o.data = "/data";
  o.domain = 7;
  o.experiment = "exp7";
  o.run_dir = "/runs/exp7";
  auto plan = cli::MakeRunPlan(TestConfig("tiny_dcs.pbtxt"), o, "camrl");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const std::string accounting = cli::AccountingDir(*plan) + "/";
  auto container = [&](const std::vector<std::string>& argv) {
    std::vector<std::string> out;
    for (std::size_t i = 1; i < argv.size(); ++i) {
      if (argv[i] == plan->child_config_path) {
        out.push_back("/etc/camrl/experiment.pbtxt");
      } else if (argv[i].rfind(accounting, 0) == 0) {
        out.push_back("/var/lib/camrl/" + argv[i].substr(accounting.size()));
      } else {
        out.push_back(argv[i]);
      }
    }
    return out;
  };
  EXPECT_EQ(f->Find("replay")->command, container(cli::ReplayCommand(*plan)));
  EXPECT_EQ(f->Find("learner")->command, container(cli::LearnerCommand(*plan)));
  for (int i = 0; i < actors; ++i) {
    const auto* s = f->Find("actor-" + std::to_string(i + 1));
    ASSERT_NE(s, nullptr) << "actor services are named actor-1..actor-N";
    EXPECT_EQ(s->command, container(cli::ActorCommand(*plan, i)));
  }
}

// Two stages: the build stage runs deploy/setup.sh on the copied repository; the runtime
// stage starts again from Debian 12 and takes only the binary from it, so the compiler,
// the -dev packages and the sources stay behind.
TEST(Dockerfile, BuildsWithSetupShAndRunsOnlyTheBinaryAsANonRootUser) {
  std::istringstream in(ReadFile(SourceDir() + "/deploy/docker/Dockerfile"));
  std::vector<std::vector<std::string>> stages;
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    current += line;
    if (!current.empty() && current.back() == '\\') {
      current.pop_back();
      continue;
    }
    if (current.rfind("FROM ", 0) == 0) stages.emplace_back();
    ASSERT_FALSE(stages.empty()) << "an instruction before the first FROM: " << current;
    stages.back().push_back(current);
    current.clear();
  }
  ASSERT_EQ(stages.size(), 2u) << "a build stage and a runtime stage";
  auto find = [](const std::vector<std::string>& stage, const std::string& prefix, const std::string& part) {
    int at = -1;
    for (int i = 0; i < static_cast<int>(stage.size()); ++i) {
      if (stage[i].rfind(prefix, 0) == 0 && stage[i].find(part) != std::string::npos) at = i;
    }
    return at;
  };

  const auto& build = stages[0];
  EXPECT_EQ(build[0], "FROM debian:12 AS build");
  const int copy = find(build, "COPY . ", "/opt/camrl");
  const int setup = find(build, "RUN ", "deploy/setup.sh");
  ASSERT_GE(copy, 0) << "the repository is not copied into the build stage";
  ASSERT_GT(setup, copy) << "deploy/setup.sh must run after the copy";
  EXPECT_NE(build[setup].find("CAMRL_PORTABLE=1"), std::string::npos) << "the image may run on another CPU";
  EXPECT_NE(build[setup].find("CAMRL_BINARY_ONLY=1"), std::string::npos) << "the image needs no tests";
  // setup.sh builds into build/ by default: the runtime stage copies what it produces.
  EXPECT_NE(ReadFile(SourceDir() + "/deploy/setup.sh").find("BUILD_DIR=${CAMRL_BUILD_DIR:-build}"), std::string::npos);

  const auto& run = stages[1];
  EXPECT_EQ(run[0], "FROM debian:12");
  EXPECT_LT(find(run, "COPY . ", ""), 0) << "the runtime stage must not take the sources";
  EXPECT_LT(find(run, "RUN ", "setup.sh"), 0) << "the runtime stage must not install the build packages";
  EXPECT_GE(find(run, "COPY --from=build ", "/opt/camrl/build/bin/camrl /opt/camrl/build/bin/camrl"), 0);
  EXPECT_GE(find(run, "COPY ", "deploy/configs /opt/camrl/deploy/configs"), 0);
  EXPECT_GE(find(run, "COPY ", "deploy/cyclonedds-hosts.xml"), 0);
  const int user = find(run, "USER ", "");
  const int add = find(run, "RUN ", "useradd");
  ASSERT_GE(add, 0) << "no user is created";
  ASSERT_GT(user, add);
  const std::string who = run[user].substr(5);
  EXPECT_NE(who, "root");
  EXPECT_NE(who, "0");
  EXPECT_NE(run[add].find(who), std::string::npos) << "USER " << who << " is never created";
  // The accounting files of the compose file's commands go there, written as that user.
  EXPECT_NE(run[add].find("/var/lib/camrl"), std::string::npos);
  EXPECT_NE(run[add].find("chown " + who + ":" + who), std::string::npos);
  EXPECT_EQ(run.back(), "CMD [\"--help\"]");
  EXPECT_GE(find(run, "ENTRYPOINT [\"/opt/camrl/build/bin/camrl\"]", ""), 0);
}

// Every command line and health check of the compose file, run outside containers: replay,
// learner and the actors train together; each health check passes while its service runs
// and fails once it has stopped.
TEST(ComposeCommands, EveryServiceCommandAndHealthCheckRunsOutsideContainers) {
  const std::string dir = MakeTempDir("compose");
  const std::string experiment = UniqueExperiment("compose");
  auto f = LoadCompose(ComposePath(),
                       {{"CAMRL_DOMAIN", "221"}, {"CAMRL_EXPERIMENT", experiment}, {"CAMRL_RECORD_EVERY", "1"}});
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  const std::string config = dir + "/experiment.pbtxt";
  std::ofstream(config) << ReadFile(TestConfig("tiny_dcs.pbtxt"));
  const std::map<std::string, std::string> paths = {{"/etc/camrl/experiment.pbtxt", config},
                                                    {"/data", TinyData()},
                                                    {"/runs", dir + "/runs"},
                                                    {"/opt/camrl/build/bin/camrl", CamrlBin()},
                                                    {"/var/lib/camrl", dir + "/state"}};
  std::filesystem::create_directories(dir + "/state");
  StatsWatch w(221, experiment);
  ASSERT_TRUE(w.ok());
  std::map<std::string, std::unique_ptr<cli::ChildProcess>> procs;
  int actors_started = 0;
  for (const auto& s : f->services) {
    auto argv = ToHostArgv(s, s.command, paths);
    ASSERT_TRUE(argv.ok()) << argv.status().ToString();
    procs[s.name] = StartCamrl(*argv, dir + "/" + s.name + ".log");
    actors_started += s.command[0] == "actor";
  }
  auto logs = [&] {
    std::string out;
    for (const auto& s : f->services) out += "---- " + s.name + ":\n" + cli::TailOfFile(dir + "/" + s.name + ".log", 10);
    return out;
  };
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    auto r = w.Get("replay", 0);
    auto l = w.Get("learner", 0);
    return r && l && r->Get("chunks_stored") >= 30 && l->Get("updates") >= 10;
  }, seconds(120))) << "the compose services did not train together\n" << logs();

  for (const auto& s : f->services) {
    auto argv = ToHostArgv(s, s.healthcheck, paths);
    ASSERT_TRUE(argv.ok()) << argv.status().ToString();
    auto probe = StartProgram(*argv, dir + "/health-" + s.name + ".log");
    ASSERT_TRUE(probe->WaitFor(seconds(30)));
    EXPECT_EQ(probe->exit_code(), 0) << s.name << " health check: " << ReadFile(dir + "/health-" + s.name + ".log");
  }

  // The monitor records every service, the actors too, into the learner's run directory.
  const std::string record = dir + "/runs/" + experiment + "/services.csv";
  const std::vector<std::string> all = {"replay 0", "learner 0", "actor 0", "actor 1"};
  std::vector<std::string> unrecorded = all;
  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    unrecorded = UnrecordedServices(ReadFile(record), all);
    return unrecorded.empty();
  }, seconds(30))) << record << " has no rows of " << unrecorded.size() << " services, the first "
                   << (unrecorded.empty() ? "" : unrecorded[0]) << "\n" << logs();

  // A stopped actor fails its health check.
  const ComposeService* last = &f->services.back();
  ASSERT_EQ(last->command[0], "actor");
  procs[last->name]->Signal(SIGTERM);
  ASSERT_TRUE(procs[last->name]->WaitFor(seconds(20)));
  EXPECT_EQ(procs[last->name]->exit_code(), 0) << logs();
  auto argv = ToHostArgv(*last, last->healthcheck, paths);
  ASSERT_TRUE(argv.ok());
  for (auto& a : *argv) {
    if (a == "15") a = "3";  // --within: no need to wait long for what is known to be absent
  }
  auto probe = StartProgram(*argv, dir + "/health-stopped.log");
  ASSERT_TRUE(probe->WaitFor(seconds(30)));
  EXPECT_NE(probe->exit_code(), 0) << "the health check passes for a stopped actor";

  for (auto& [name, p] : procs) {
    if (!p->running()) continue;
    p->Signal(SIGTERM);
  }
  for (auto& [name, p] : procs) {
    ASSERT_TRUE(p->WaitFor(seconds(60))) << name << " ignored SIGTERM\n" << logs();
    EXPECT_EQ(p->exit_code(), 0) << name << " " << p->DescribeExit() << "\n" << logs();
  }
  // The replay's and the actors' accounting files are where `camrl accounting` looks for
  // them once gathered (here the services shared one state directory). Every process was
  // stopped at once, so chunks in flight may be unaccounted; deploy/docker/test.sh checks
  // that figure after the learner's own stop.
  const cli::RunAccount account = cli::ComputeRunAccount(dir + "/state", actors_started);
  EXPECT_TRUE(account.complete) << (account.problems.empty() ? "" : account.problems[0]);
  EXPECT_GT(account.total.stored, 0u);
}

}  // namespace
}  // namespace camrl::tests
