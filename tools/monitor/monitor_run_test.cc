// Multi-process tests of `camrl monitor`: against a real tiny `camrl run`
// on its own DDS domain (208), and with no experiment at all (domain 209).
#include <gtest/gtest.h>

#include <csignal>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

// The last line of `log` that starts with '{', parsed; null when there is none.
nlohmann::json LastJsonLine(const std::string& log) {
  std::istringstream in(ReadFile(log));
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '{') last = line;
  }
  if (last.empty()) return nullptr;
  return nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
}

TEST(Monitor, OnceJsonReportsActorsReplayAndLearnerOfARunThenFollowsItToTheEnd) {
  const std::string dir = MakeTempDir("monitor");
  const std::string exp = UniqueExperiment("monitor");
  const std::string domain = "208";
  StatsWatch w(208, exp);
  ASSERT_TRUE(w.ok());
  auto run = StartCamrl({"run", "--config", TestConfig("tiny_synth.pbtxt"), "--data", TinyData(), "--domain", domain,
                         "--experiment", exp, "--run-dir", dir + "/run", "--total-updates", "1000000"},
                        dir + "/run.log");
  const bool working = StatsWatch::WaitUntil([&] {
    auto l = w.Get("learner", 0);
    auto a0 = w.Get("actor", 0), a1 = w.Get("actor", 1);
    return l && l->Get("updates") > 0 && a0 && a0->Get("env_steps") > 0 && a1 && a1->Get("env_steps") > 0;
  }, seconds(120));
  ASSERT_TRUE(working) << cli::TailOfFile(dir + "/run.log", 20);

  auto once = StartCamrl({"monitor", "--experiment", exp, "--domain", domain, "--once", "--json", "--timeout", "30"},
                         dir + "/once.log");
  ASSERT_TRUE(once->WaitFor(seconds(60))) << "monitor --once did not exit";
  EXPECT_EQ(once->exit_code(), 0) << ReadFile(dir + "/once.log");
  const nlohmann::json j = LastJsonLine(dir + "/once.log");
  ASSERT_TRUE(j.is_object()) << ReadFile(dir + "/once.log");
  EXPECT_EQ(j["experiment"], exp);
  EXPECT_TRUE(j["complete"].get<bool>()) << j.dump();
  ASSERT_EQ(j["actors"].size(), 2u) << j.dump();
  for (const auto& a : j["actors"]) {
    EXPECT_GT(a["env_steps"].get<double>(), 0) << a.dump();
    EXPECT_GE(a["version_lag"].get<double>(), 0) << a.dump();  // a learner was heard
    EXPECT_GE(a["epsilon"].get<double>(), 0.1) << a.dump();
  }
  ASSERT_TRUE(j["replay"].is_object());
  EXPECT_GT(j["replay"]["size"].get<double>(), 0);
  EXPECT_GT(j["replay"]["insert_rate"].get<double>(), 0) << j["replay"].dump();
  ASSERT_TRUE(j["learner"].is_object());
  EXPECT_GT(j["learner"]["updates"].get<double>(), 0);
  EXPECT_EQ(j["learner"]["total_updates"].get<double>(), 1000000);

  // Live, plain (not a terminal): blocks until every process is silent after the stop.
  // It also keeps the history a `camrl run` run directory has (for deployments without one).
  auto live = StartCamrl({"monitor", "--experiment", exp, "--domain", domain, "--refresh", "0.5", "--exit-when-done",
                          "--stale-after", "2", "--record", dir + "/rec", "--record-every", "0.5"},
                         dir + "/live.log");
  // A recorder drawing once every 10 minutes (the compose file's draws once a minute) still
  // ends with the experiment, not at its next refresh.
  auto slow = StartCamrl({"monitor", "--experiment", exp, "--domain", domain, "--refresh", "600", "--exit-when-done",
                          "--stale-after", "2"},
                         dir + "/slow.log");
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    return ReadFile(dir + "/live.log").find("learner  upd") != std::string::npos;
  }, seconds(20))) << ReadFile(dir + "/live.log");
  EXPECT_TRUE(live->running());
  EXPECT_TRUE(slow->running());
  ::kill(run->pid(), SIGINT);
  ASSERT_TRUE(run->WaitFor(seconds(30)));
  ASSERT_TRUE(live->WaitFor(seconds(30))) << "monitor --exit-when-done did not exit after the run stopped";
  EXPECT_EQ(live->exit_code(), 0) << ReadFile(dir + "/live.log");
  ASSERT_TRUE(slow->WaitFor(seconds(30))) << "monitor --exit-when-done --refresh 600 waits for its next refresh";
  EXPECT_EQ(slow->exit_code(), 0) << ReadFile(dir + "/slow.log");
  EXPECT_NE(ReadFile(dir + "/slow.log").find("experiment '" + exp + "' is over"), std::string::npos)
      << ReadFile(dir + "/slow.log");
  const std::string out = ReadFile(dir + "/live.log");
  EXPECT_NE(out.find("experiment '" + exp + "' is over"), std::string::npos) << out;
  EXPECT_EQ(out.find('\033'), std::string::npos) << "escape codes in plain output";
  EXPECT_NE(out.find("rate limiter: inserts blocked"), std::string::npos) << out;
  EXPECT_NE(out.find("rows in " + dir + "/rec/services.csv"), std::string::npos) << out;
  const std::string rec = ReadFile(dir + "/rec/services.csv");
  EXPECT_EQ(rec.rfind("wall_s,role,id,key,value\n", 0), 0u) << rec.substr(0, 200);
  for (const char* row : {",replay,0,chunks_staged,", ",learner,0,updates,", ",actor,0,env_steps,",
                          ",actor,1,env_steps,"}) {
    EXPECT_NE(rec.find(row), std::string::npos) << row;
  }
}

TEST(Monitor, NoExperimentFailsWithinItsTimeoutSayingWhatToDo) {
  const std::string dir = MakeTempDir("monitor_none");
  const std::string exp = UniqueExperiment("nobody");
  // Live: with the default refresh, and with one far longer than the timeout.
  for (const std::string mode : {"once", "live", "live-slow"}) {
    std::vector<std::string> args = {"monitor", "--experiment", exp, "--domain", "209", "--timeout", "2"};
    const bool once = mode == "once";
    if (once) args.push_back("--once");
    if (mode == "live-slow") args.insert(args.end(), {"--refresh", "600"});
    const std::string log = dir + "/" + mode + ".log";
    auto m = StartCamrl(args, log);
    ASSERT_TRUE(m->WaitFor(seconds(30))) << "monitor ignored its --timeout";
    EXPECT_EQ(m->exit_code(), 1) << ReadFile(log);
    const std::string out = ReadFile(log);
    EXPECT_NE(out.find("camrl monitor: "), std::string::npos) << out;
    EXPECT_NE(out.find("nothing heard from experiment '" + exp + "' on DDS domain 209 within 2 s"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("camrl run --config FILE"), std::string::npos) << out;
  }
  auto once_record = StartCamrl({"monitor", "--experiment", exp, "--domain", "209", "--once", "--record", dir + "/rec"},
                                dir + "/once_record.log");
  ASSERT_TRUE(once_record->WaitFor(seconds(30)));
  EXPECT_EQ(once_record->exit_code(), 1);
  EXPECT_NE(ReadFile(dir + "/once_record.log").find("--record keeps a history: use it without --once"),
            std::string::npos)
      << ReadFile(dir + "/once_record.log");
}

TEST(Monitor, SigtermEndsTheLiveViewCleanly) {
  const std::string dir = MakeTempDir("monitor_term");
  const std::string log = dir + "/live.log";
  // No --timeout: without the signal it would wait for the experiment forever.
  auto m = StartCamrl({"monitor", "--experiment", UniqueExperiment("term"), "--domain", "209", "--refresh", "0.2"}, log);
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return ReadFile(log).find("nothing heard yet") != std::string::npos; },
                                    seconds(20)))
      << ReadFile(log);
  EXPECT_TRUE(m->running());
  ::kill(m->pid(), SIGTERM);
  ASSERT_TRUE(m->WaitFor(seconds(10))) << "monitor ignored SIGTERM";
  EXPECT_EQ(m->exit_code(), 0) << m->DescribeExit() << ReadFile(log);
}

}  // namespace
}  // namespace camrl::tests
