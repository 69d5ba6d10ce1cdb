// The distributed system across hosts. Three network namespaces joined by
// veth pairs to a bridge (tests/netns.h) stand in for three machines: replay + learner on
// host 0 (the sample path stays on one host) with the monitor that records the services,
// one actor on each of hosts 1 and 2. Every process runs the command line and DDS
// environment of its service in deploy/docker/docker-compose.yml (the same flags `camrl run` gives its children; Cyclone
// on unicast peers only through deploy/cyclonedds-hosts.xml, multicast off), with the
// compose addresses translated to the namespaces' and `ip netns exec` in front. The test
// process is a fourth host on the bridge and watches the stats topic.
//
// Needs root; skipped with a message otherwise. DDS domain 220.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/compose_services.h"
#include "tests/harness.h"
#include "tests/netns.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;
constexpr std::uint32_t kDomain = 220;

double Stat(const StatsWatch& w, const std::string& role, std::uint32_t id, const std::string& name,
            double fallback = -1) {
  auto s = w.Get(role, id);
  return s ? s->Get(name, fallback) : fallback;
}

// The compose services placed on the lab's hosts: services sharing the learner's placement
// constraint on host 0, every other service (the actors) on a host of its own.
struct Placed {
  const ComposeService* service;
  int host;
};

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = NetnsLab::CanCreateNamespaces();
    if (!why.empty()) GTEST_SKIP() << "multi-host test skipped: " << why;
    experiment_ = UniqueExperiment("mh");
    auto f = LoadCompose(ComposePath(), {{"CAMRL_DOMAIN", std::to_string(kDomain)}, {"CAMRL_EXPERIMENT", experiment_}});
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    compose_ = std::move(f).value();
    const auto* learner = compose_.Find("learner");
    ASSERT_NE(learner, nullptr);
    int next = 1;
    for (const auto& s : compose_.services) {
      placed_.push_back({&s, !s.placement.empty() && s.placement == learner->placement ? 0 : next++});
    }
    auto lab = NetnsLab::Create("mh", next);
    ASSERT_TRUE(lab.ok()) << lab.status().ToString();
    lab_ = std::move(lab).value();
    dir_ = MakeTempDir("multihost");
    // The test's copy of the tiny config: enough updates to outlast the link cut.
    std::string text = ReadFile(TestConfig("tiny_dcs.pbtxt"));
    const std::string from = "total_updates: 1500";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "total_updates: 2000");
    std::ofstream(dir_ + "/experiment.pbtxt") << text;
    paths_ = {{"/etc/camrl/experiment.pbtxt", dir_ + "/experiment.pbtxt"},
              {"/data", TinyData()},
              {"/runs", dir_ + "/runs"},
              {"/opt/camrl/build/bin/camrl", CamrlBin()},
              // Each container's own state directory (the chunk accounting files); the
              // file names differ by service, so one directory serves the lab's hosts.
              {"/var/lib/camrl", dir_ + "/state"}};
    std::filesystem::create_directories(dir_ + "/state");
    // This process joins as the bridge's host (before its first participant), with every
    // host as a peer.
    for (const auto& kv : Environment(*compose_.Find("replay"))) {
      const auto eq = kv.find('=');
      setenv(kv.substr(0, eq).c_str(), kv.substr(eq + 1).c_str(), 1);
    }
    setenv("CAMRL_DDS_IFACE", lab_->bridge().c_str(), 1);
  }

  // The service's environment with compose addresses translated to the lab's hosts and
  // file:// URIs of mounted files to their sources.
  std::vector<std::string> Environment(const ComposeService& s) const {
    std::vector<std::string> env;
    for (auto [k, v] : s.environment) {
      for (const auto& p : placed_) {
        if (v == p.service->ipv4_address) v = lab_->address(p.host);
      }
      if (v.rfind("file://", 0) == 0 && s.mounts.count(v.substr(7))) {
        v = "file://" + compose_.dir + "/" + s.mounts.at(v.substr(7));
      }
      env.push_back(k + "=" + v);
    }
    return env;
  }

  std::unique_ptr<cli::ChildProcess> Start(const Placed& p) {
    auto argv = ToHostArgv(*p.service, p.service->command, paths_);
    if (!argv.ok()) {
      ADD_FAILURE() << argv.status().ToString();
      return nullptr;
    }
    argv->insert(argv->begin(), CamrlBin());  // the image's entry point
    return StartProgram(lab_->Wrap(p.host, *argv, Environment(*p.service)), log(p.service->name));
  }
  std::string log(const std::string& role) const { return dir_ + "/" + role + ".log"; }
  std::string Logs() const {
    std::string out;
    for (const auto& p : placed_) out += "---- " + p.service->name + ":\n" + cli::TailOfFile(log(p.service->name), 12);
    return out;
  }

  std::string experiment_;
  ComposeFile compose_;
  std::vector<Placed> placed_;
  std::unique_ptr<NetnsLab> lab_;
  std::string dir_;
  std::map<std::string, std::string> paths_;
};

// What tests/distributed_test.cc (a) asserts on one host, across three, with the compose
// file's command lines and DDS settings: replay, learner and the recording monitor on host 0,
// actor-1 and actor-2 on hosts 1 and 2. Then host 2 (the actor with --id 1) is cut off for 5 s: the learner and the
// other actor go on meanwhile, the cut actor resumes after the link comes back, and every
// chunk written is stored, rejected or counted missing.
TEST_F(MultiHost, TrainsAcrossThreeHostsAndAnActorResumesAfterItsLinkIsCutForFiveSeconds) {
  ASSERT_EQ(placed_.size(), 5u) << "the test expects replay, learner, monitor, actor-1, actor-2";
  ASSERT_EQ(lab_->hosts(), 3);
  std::map<std::string, std::unique_ptr<cli::ChildProcess>> procs;
  StatsWatch w(kDomain, experiment_);
  ASSERT_TRUE(w.ok());
  for (const auto& p : placed_) {
    procs[p.service->name] = Start(p);
    ASSERT_NE(procs[p.service->name], nullptr);
  }
  auto& learner = procs.at("learner");
  auto& replay = procs.at("replay");
  const int cut_host = 2;  // actor-2 = --id 1

  double v0 = -1, v1 = -1;
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    v0 = Stat(w, "actor", 0, "weights_version");
    v1 = Stat(w, "actor", 1, "weights_version");
    return v0 > 0 && v1 > 0 && Stat(w, "learner", 0, "updates", 0) >= 50;
  }, seconds(90))) << "the actors on hosts 1 and 2 never got weights\n" << Logs();

  const double a1_before = Stat(w, "actor", 1, "chunks_written");
  const double a1_version_at_cut = Stat(w, "actor", 1, "weights_version");
  const double a0_before = Stat(w, "actor", 0, "chunks_written");
  const double updates_before = Stat(w, "learner", 0, "updates");
  ASSERT_TRUE(lab_->SetLinkUp(cut_host, false).ok());
  std::this_thread::sleep_for(seconds(5));
  const double updates_during = Stat(w, "learner", 0, "updates");
  const double a0_during = Stat(w, "actor", 0, "chunks_written");
  ASSERT_TRUE(lab_->SetLinkUp(cut_host, true).ok());
  const auto restored_at = std::chrono::steady_clock::now();
  EXPECT_GT(updates_during, updates_before) << "the learner stalled while host 2 was cut off";
  EXPECT_GT(a0_during, a0_before) << "actor 0 stalled while host 2 was cut off";

  double a1_after = -1;
  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    a1_after = Stat(w, "actor", 1, "chunks_written");
    return a1_after >= a1_before + 20;
  }, seconds(60))) << "actor 1 did not resume after its link came back: chunks_written " << a1_before
                   << " -> " << a1_after << "\n" << Logs();
  // Newer weights reach the cut actor again (the learner published several during the cut).
  const double v1_cut = std::max(v1, a1_version_at_cut);
  EXPECT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "actor", 1, "weights_version") > v1_cut; }, seconds(30)))
      << "actor 1 gets no newer weights after the cut: still v" << Stat(w, "actor", 1, "weights_version") << "\n"
      << Logs();
  const double weights_back_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - restored_at).count();
  EXPECT_GT(Stat(w, "actor", 0, "weights_version"), v0);

  for (const char* name : {"actor-1", "actor-2"}) {
    auto& a = procs.at(name);
    a->Signal(SIGTERM);
    ASSERT_TRUE(a->WaitFor(seconds(20))) << name << " ignored SIGTERM";
    EXPECT_EQ(a->exit_code(), 0) << name << " " << a->DescribeExit() << "\n" << Logs();
  }
  const auto f0 = ParseKeyValues(log("actor-1"), "actor 0 final:");
  const auto f1 = ParseKeyValues(log("actor-2"), "actor 1 final:");
  ASSERT_TRUE(f0.count("chunks_written") && f1.count("chunks_written")) << Logs();
  const double written = f0.at("chunks_written") + f1.at("chunks_written");
  double stored = 0, rejected = 0, missing = 0;
  StatsWatch::WaitUntil([&] {
    stored = Stat(w, "replay", 0, "chunks_stored", 0);
    rejected = Stat(w, "replay", 0, "chunks_rejected", 0);
    missing = Stat(w, "replay", 0, "chunks_missing", 0);
    return stored + rejected + missing >= written;
  }, seconds(15));
  std::printf("multihost: written %.0f (actor 0 %.0f, actor 1 %.0f) stored %.0f rejected %.0f missing %.0f; "
              "learner updates %.0f -> %.0f during the 5 s cut; actor 1 had newer weights %.1f s after the restore\n",
              written, f0.at("chunks_written"), f1.at("chunks_written"), stored, rejected, missing,
              updates_before, updates_during, weights_back_s);
  EXPECT_EQ(stored + rejected + missing, written) << "chunks neither delivered nor counted";
  EXPECT_EQ(rejected, 0);

  ASSERT_TRUE(learner->WaitFor(seconds(150))) << Logs();
  ASSERT_EQ(learner->exit_code(), 0) << Logs();
  ASSERT_TRUE(replay->WaitFor(seconds(20))) << "replay ignored the learner's stop\n" << Logs();
  EXPECT_EQ(replay->exit_code(), 0);
  // The monitor beside the learner ends with the experiment, having recorded the services of
  // all three hosts into the learner's run directory.
  auto& monitor = procs.at("monitor");
  ASSERT_TRUE(monitor->WaitFor(seconds(20))) << "the monitor did not end with the experiment\n" << Logs();
  EXPECT_EQ(monitor->exit_code(), 0) << Logs();
  const std::string record = dir_ + "/runs/" + experiment_ + "/services.csv";
  EXPECT_EQ(UnrecordedServices(ReadFile(record), {"replay 0", "learner 0", "actor 0", "actor 1"}),
            std::vector<std::string>{})
      << record;

  const std::string run_dir = dir_ + "/runs/" + experiment_;
  const auto eval = nlohmann::json::parse(ReadFile(run_dir + "/eval.json"), nullptr, false);
  ASSERT_FALSE(eval.is_discarded()) << "no eval.json in " << run_dir;
  const auto& learned = eval["learned"]["train"];
  const auto& stay = eval["stay"]["train"];
  const double l = learned["tilt_error_deg"].get<double>() + learned["pan_error_deg"].get<double>();
  const double s = stay["tilt_error_deg"].get<double>() + stay["pan_error_deg"].get<double>();
  EXPECT_LT(l, s) << ReadFile(run_dir + "/eval.md");
}

// The lab itself: what it creates is reachable, and it is all gone after destruction.
TEST(NetnsLab, HostsReachEachOtherAndEverythingIsRemovedAfterwards) {
  const std::string why = NetnsLab::CanCreateNamespaces();
  if (!why.empty()) GTEST_SKIP() << "netns test skipped: " << why;
  std::string ns0, bridge, link1;
  {
    auto lab = NetnsLab::Create("lab", 2);
    ASSERT_TRUE(lab.ok()) << lab.status().ToString();
    ns0 = (*lab)->ns(0);
    bridge = (*lab)->bridge();
    link1 = (*lab)->link(1);
    // Inside host 1: eth0 has its carrier, and a route to host 0.
    EXPECT_TRUE(NetnsLab::Run((*lab)->Wrap(1, {"/bin/grep", "-qx", "1", "/sys/class/net/eth0/carrier"})).ok());
    EXPECT_TRUE(NetnsLab::Run((*lab)->Wrap(1, {NetnsLab::IpTool(), "route", "get", (*lab)->address(0)})).ok());
    const std::string ping = "/usr/bin/ping";  // iputils-ping, when installed
    if (::access(ping.c_str(), X_OK) == 0) {
      EXPECT_TRUE(NetnsLab::Run((*lab)->Wrap(0, {ping, "-c1", "-W2", (*lab)->address(1)})).ok());
    }
    ASSERT_TRUE((*lab)->SetLinkUp(1, false).ok());
    // /sys inside `ip netns exec` is the namespace's: host 1's eth0 has lost its carrier.
    EXPECT_TRUE(NetnsLab::Run((*lab)->Wrap(1, {"/bin/grep", "-qx", "0", "/sys/class/net/eth0/carrier"})).ok())
        << "host 1 still has a carrier after its link was cut";
    if (::access(ping.c_str(), X_OK) == 0) {
      EXPECT_FALSE(NetnsLab::Run((*lab)->Wrap(0, {ping, "-c1", "-W1", (*lab)->address(1)})).ok());
    }
    ASSERT_TRUE((*lab)->SetLinkUp(1, true).ok());
    EXPECT_TRUE(NetnsLab::Run({NetnsLab::IpTool(), "link", "show", link1}).ok());
  }
  EXPECT_FALSE(NetnsLab::Run({NetnsLab::IpTool(), "link", "show", bridge}).ok()) << bridge << " left behind";
  EXPECT_FALSE(NetnsLab::Run({NetnsLab::IpTool(), "link", "show", link1}).ok()) << link1 << " left behind";
  EXPECT_FALSE(NetnsLab::Run({NetnsLab::IpTool(), "netns", "exec", ns0, "/bin/true"}).ok()) << ns0 << " left behind";
}

// A test process killed outright (SIGKILL: no destructor runs) leaves nothing behind either.
TEST(NetnsLab, TheJanitorRemovesEverythingWhenTheOwnerIsKilled) {
  const std::string why = NetnsLab::CanCreateNamespaces();
  if (!why.empty()) GTEST_SKIP() << "netns test skipped: " << why;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    auto lab = NetnsLab::Create("kill", 1);
    std::string names = lab.ok() ? (*lab)->ns(0) + " " + (*lab)->bridge() : "failed";
    names += "\n";
    (void)!::write(fds[1], names.data(), names.size());
    ::pause();
    ::_exit(0);
  }
  ::close(fds[1]);
  char buf[256] = {};
  const ssize_t n = ::read(fds[0], buf, sizeof buf - 1);
  ::close(fds[0]);
  ASSERT_GT(n, 0);
  std::string ns(buf), bridge;
  ns = ns.substr(0, ns.find('\n'));
  ASSERT_NE(ns, "failed");
  bridge = ns.substr(ns.find(' ') + 1);
  ns = ns.substr(0, ns.find(' '));
  EXPECT_TRUE(NetnsLab::Run({NetnsLab::IpTool(), "link", "show", bridge}).ok());
  ::kill(pid, SIGKILL);
  int st;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    return !NetnsLab::Run({NetnsLab::IpTool(), "link", "show", bridge}).ok() &&
           !NetnsLab::Run({NetnsLab::IpTool(), "netns", "exec", ns, "/bin/true"}).ok();
  }, seconds(10))) << ns << " or " << bridge << " left behind after SIGKILL";
}

}  // namespace
}  // namespace camrl::tests
