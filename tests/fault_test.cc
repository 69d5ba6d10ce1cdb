// Fault injection: in the middle of a short `camrl run` (tiny synthetic
// set, a few thousand updates), SIGKILL an actor, the learner or the replay; `camrl run`'s
// default restart policy starts it again. Each test asserts that the run completes with
// its evaluation table, that the learner's update counter never goes back by more than
// one checkpoint interval (metrics.csv, written as it trains), and that the chunk
// accounting of the run (accounting.json: the actors' own counts against the replay's)
// has every chunk stored, rejected, discarded at stop or lost within the documented bound,
// and none unaccounted. Each test has its own DDS domain (210-212).
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

constexpr int kCheckpointEvery = 300;
constexpr int kTotalUpdates = 1200;

struct FaultRun {
  std::string dir, exp, config;
  std::uint32_t domain;
  std::unique_ptr<cli::ChildProcess> run;
  std::string run_dir() const { return dir + "/run"; }
  std::string log(const std::string& role) const { return run_dir() + "/logs/" + role + ".log"; }
};

// tiny_dcs.pbtxt with checkpoints every kCheckpointEvery updates, replay snapshots every
// 2 s, paced actors and a quick restart back-off; the restart policy is the default
// (on-failure).
FaultRun StartRun(const std::string& tag, std::uint32_t domain) {
  FaultRun f;
  f.dir = MakeTempDir(tag);
  f.exp = UniqueExperiment(tag);
  f.domain = domain;
  std::string text = ReadFile(TestConfig("tiny_dcs.pbtxt"));
  // Sets `key: value` in `block`, replacing the line when the file has one.
  auto set = [&](const std::string& block, const std::string& key, const std::string& value) {
    const std::size_t line = text.find("\n  " + key + ":");
    if (line != std::string::npos) text.erase(line, text.find('\n', line + 1) - line);
    const std::size_t at = text.find(block + " {");
    CAMRL_CHECK(at != std::string::npos);
    text.insert(at + block.size() + 2, "\n  " + key + ": " + value);
  };
  set("learner", "checkpoint_every", std::to_string(kCheckpointEvery));
  set("replay", "snapshot_every_s", "2");
  // Actors paced to the learner (8 sampled per inserted transition), so they do not take
  // the machine from it; a small table keeps the 2-second snapshots cheap.
  set("replay", "capacity", "2000");
  set("replay", "samples_per_insert", "8");
  set("replay", "error_buffer", "400");
  set("run", "restart_backoff_s", "0.3");
  set("run", "max_restarts", "2");
  f.config = f.dir + "/fault.pbtxt";
  std::ofstream(f.config) << text;
  f.run = StartCamrl({"run", "--config", f.config, "--data", TinyData(), "--domain", std::to_string(domain),
                      "--experiment", f.exp, "--run-dir", f.run_dir(), "--total-updates",
                      std::to_string(kTotalUpdates)},
                     f.dir + "/run.log");
  return f;
}

std::string Diagnostics(const FaultRun& f) {
  return "\n--- run.log\n" + cli::TailOfFile(f.dir + "/run.log", 25) + "--- learner.log\n" +
         cli::TailOfFile(f.log("learner"), 15) + "--- replay.log\n" + cli::TailOfFile(f.log("replay"), 10);
}

// Waits for the end; the run must finish (exit 0) with its table.
void ExpectCompletes(FaultRun& f) {
  ASSERT_TRUE(f.run->WaitFor(seconds(150))) << "the run did not finish" << Diagnostics(f);
  EXPECT_EQ(f.run->exit_code(), 0) << Diagnostics(f);
  EXPECT_NE(ReadFile(f.dir + "/run.log").find("| DDQN hint |"), std::string::npos) << Diagnostics(f);
}

// metrics.csv rows are written every 100 updates as the learner trains; a restarted
// learner continues from its checkpoint, so the update column may step back, but never by
// more than one checkpoint interval. Returns the largest step back seen.
int ExpectUpdatesNeverGoBackMuch(const FaultRun& f) {
  std::istringstream in(ReadFile(f.run_dir() + "/metrics.csv"));
  std::string line;
  std::getline(in, line);  // header
  long prev = -1, last = -1;
  int back = 0, rows = 0;
  while (std::getline(in, line)) {
    const long u = std::stol(line.substr(0, line.find(',')));
    if (prev >= 0 && u < prev) back = std::max<int>(back, static_cast<int>(prev - u));
    EXPECT_LE(prev - u, kCheckpointEvery) << "update counter went back from " << prev << " to " << u;
    prev = u;
    last = u;
    ++rows;
  }
  EXPECT_GE(rows, kTotalUpdates / 100);
  EXPECT_EQ(last, kTotalUpdates);
  return back;
}

// accounting.json: published == stored + rejected + discarded + lost since snapshot + lost
// at actor exit, per actor, with nothing unaccounted and every file present.
nlohmann::json ExpectEveryChunkAccounted(const FaultRun& f) {
  const std::string text = ReadFile(f.run_dir() + "/accounting.json");
  nlohmann::json a = nlohmann::json::parse(text, nullptr, false);
  EXPECT_FALSE(a.is_discarded()) << "no accounting.json" << Diagnostics(f);
  if (a.is_discarded()) return nlohmann::json::object();
  EXPECT_TRUE(a["complete"].get<bool>()) << text;
  EXPECT_EQ(a["actors"].size(), 2u) << text;
  for (const nlohmann::json& x : a["actors"]) {
    const auto v = [&](const char* k) { return x[k].get<std::uint64_t>(); };
    EXPECT_GT(v("published"), 0u) << text;
    EXPECT_GT(v("stored"), 0u) << text;
    EXPECT_EQ(v("unaccounted"), 0u) << text;
    EXPECT_EQ(v("published"), v("stored") + v("rejected") + v("discarded_at_stop") + v("lost_since_snapshot") +
                                  v("lost_at_actor_exit"))
        << text;
    EXPECT_EQ(v("rejected"), 0u) << text;  // real actors send valid chunks
  }
  const std::string out = ReadFile(f.dir + "/run.log");
  EXPECT_NE(out.find("chunks: published"), std::string::npos) << out;
  return a;
}

TEST(FaultInjection, AnActorKilledMidRunIsRestartedAndNothingGoesUnaccounted) {
  FaultRun f = StartRun("fault_actor", 210);
  StatsWatch w(f.domain, f.exp);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    if (!f.run->running()) return true;  // fails below, with the run's log
    auto l = w.Get("learner", 0);
    auto a1 = w.Get("actor", 1);
    return l && l->Get("updates") >= 350 && a1 && a1->Get("weights_version") > 0;
  }, seconds(90))) << Diagnostics(f);
  ASSERT_TRUE(f.run->running()) << Diagnostics(f);
  const int pid = ChildPid(f.exp, "actor", "--id 1 ");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    return ReadFile(f.dir + "/run.log").find("restarting actor-1 (restart 1 of 2)") != std::string::npos;
  }, seconds(20))) << Diagnostics(f);
  ExpectCompletes(f);
  // The restarted actor took the newest weights and continued the exploration schedule
  // from the global step (not from step 0, i.e. epsilon_start).
  const std::string a1 = ReadFile(f.log("actor-1"));
  const std::size_t second = a1.find("actor 1: global step", a1.find("actor 1: global step") + 1);
  ASSERT_NE(second, std::string::npos) << a1;
  EXPECT_GT(std::stoll(a1.substr(second + 21)), 0) << a1.substr(second, 80);
  const std::size_t restart = a1.find("actor 1: dcs on", a1.find("actor 1: dcs on") + 1);
  EXPECT_NE(a1.find("first weights", restart), std::string::npos) << a1;
  ExpectUpdatesNeverGoBackMuch(f);
  nlohmann::json acc = ExpectEveryChunkAccounted(f);
  if (acc.contains("actors")) {
    const nlohmann::json& killed = acc["actors"][1];
    EXPECT_EQ(killed["actor_incarnations"].get<int>(), 2) << acc.dump();
    // What the dead process had handed to DDS but nobody received: at most its writer
    // history (64 chunks) plus the one being written.
    EXPECT_LE(killed["lost_at_actor_exit"].get<std::uint64_t>(), 65u) << acc.dump();
    EXPECT_EQ(acc["actors"][0]["lost_at_actor_exit"].get<std::uint64_t>(), 0u) << acc.dump();
    EXPECT_EQ(acc["total"]["lost_since_snapshot"].get<std::uint64_t>(), 0u) << acc.dump();
  }
}

TEST(FaultInjection, ALearnerKilledMidRunResumesFromItsCheckpoint) {
  FaultRun f = StartRun("fault_learner", 211);
  StatsWatch w(f.domain, f.exp);
  ASSERT_TRUE(w.ok());
  double at_kill = 0;
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    if (!f.run->running()) return true;  // fails below, with the run's log
    auto l = w.Get("learner", 0);
    at_kill = l ? l->Get("updates") : 0;
    return at_kill >= 2 * kCheckpointEvery + 50;
  }, seconds(90))) << Diagnostics(f);
  ASSERT_TRUE(f.run->running()) << Diagnostics(f);
  const int pid = ChildPid(f.exp, "learner");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ExpectCompletes(f);
  const std::string out = ReadFile(f.dir + "/run.log");
  EXPECT_NE(out.find("restarting learner (restart 1 of 2): it resumes from its newest checkpoint"),
            std::string::npos) << out;
  const std::string log = ReadFile(f.log("learner"));
  const std::size_t at = log.find("learner: resumed from ");
  ASSERT_NE(at, std::string::npos) << log;
  const std::size_t u = log.find(" at update ", at);
  const long resumed = std::stol(log.substr(u + 11));
  EXPECT_GE(resumed, static_cast<long>(at_kill) - kCheckpointEvery) << log.substr(at, 200);
  EXPECT_LE(resumed, static_cast<long>(at_kill) + 100);  // stats lag at most a second
  // Resumed from a periodic checkpoint, not from scratch.
  EXPECT_EQ(resumed % kCheckpointEvery, 0) << log.substr(at, 200);
  EXPECT_GT(resumed, 0);
  ExpectUpdatesNeverGoBackMuch(f);
  nlohmann::json acc = ExpectEveryChunkAccounted(f);
  if (acc.contains("total")) {
    EXPECT_EQ(acc["total"]["lost_since_snapshot"].get<std::uint64_t>(), 0u) << acc.dump();
    EXPECT_EQ(acc["total"]["lost_at_actor_exit"].get<std::uint64_t>(), 0u) << acc.dump();
  }
}

TEST(FaultInjection, AReplayKilledMidRunRestoresItsSnapshotAndCountsWhatItLost) {
  FaultRun f = StartRun("fault_replay", 212);
  StatsWatch w(f.domain, f.exp);
  ASSERT_TRUE(w.ok());
  double numbered_at_kill = 0;
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    if (!f.run->running()) return true;  // fails below, with the run's log
    auto l = w.Get("learner", 0);
    auto r = w.Get("replay", 0);
    return l && l->Get("updates") >= 350 && r && r->Get("snapshots_written") >= 1;
  }, seconds(90))) << Diagnostics(f);
  ASSERT_TRUE(f.run->running()) << Diagnostics(f);
  const int pid = ChildPid(f.exp, "replay");
  ASSERT_GT(pid, 0);
  numbered_at_kill = w.Get("replay", 0)->Get("ledger_numbered");
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ExpectCompletes(f);
  const std::string log = ReadFile(f.log("replay"));
  const std::size_t at = log.find("camrl replay: restored ");
  ASSERT_NE(at, std::string::npos) << log;
  const std::size_t n = log.find("numbered=", at);
  ASSERT_NE(n, std::string::npos);
  const double numbered_at_snapshot = std::stod(log.substr(n + 9));
  // numbered_at_kill comes from the replay's stats, which are up to 0.25 s old at the kill,
  // and a snapshot may be written in that gap. In 0.25 s the two actors number well under
  // kStatsLag chunks, so a restored snapshot from before the kill is at most that far ahead.
  constexpr double kStatsLag = 200;
  EXPECT_LE(numbered_at_snapshot, numbered_at_kill + kStatsLag);
  ExpectUpdatesNeverGoBackMuch(f);
  nlohmann::json acc = ExpectEveryChunkAccounted(f);
  if (acc.contains("total")) {
    EXPECT_EQ(acc["replay_restores"].get<int>(), 1) << acc.dump();
    EXPECT_EQ(acc["total"]["lost_at_actor_exit"].get<std::uint64_t>(), 0u) << acc.dump();
    // Lost = what the dead replay took after its last snapshot (numbered_at_kill from its
    // stats, at most kStatsLag behind) plus what was in transit to it: each actor's writer
    // holds at most 64 chunks.
    const double lost = acc["total"]["lost_since_snapshot"].get<double>();
    EXPECT_LE(lost, numbered_at_kill - numbered_at_snapshot + 2 * 64 + kStatsLag) << acc.dump();
  }
}

}  // namespace
}  // namespace camrl::tests
