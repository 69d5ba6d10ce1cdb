// DDS Security. deploy/security/gen.sh writes a CA, per-role certificates
// and signed governance/permissions for one experiment; with CAMRL_DDS_SECURITY_DIR pointing
// at them every participant authenticates, is access-controlled and encrypts
// (common/transport/dds_config.h), or the config's `security` block does it. Loopback, DDS
// domains 222-224.
//
// Intruders are real processes: the rogue publisher (tests/rogue_publisher.cc) trying to
// write chunks into the experiment, and `camrl bench probe` trying to read the replay's
// stats. Each runs three ways: with the experiment's own credentials (the control: it must
// get through, or the measurement could not see an intrusion), without credentials, and
// with valid credentials of another experiment (its own CA; and the same CA but permissions
// for another partition).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/cluster.h"
#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

double Stat(const StatsWatch& w, const std::string& role, std::uint32_t id, const std::string& name,
            double fallback = -1) {
  auto s = w.Get(role, id);
  return s ? s->Get(name, fallback) : fallback;
}

// Runs gen.sh EXPERIMENT DIR; `ca_from`: reuse that directory's CA.
void Generate(const std::string& experiment, const std::string& dir, const std::string& ca_from = "") {
  std::filesystem::create_directories(dir);
  if (!ca_from.empty()) {
    for (const char* f : {"ca.pem", "ca_key.pem"}) {
      std::filesystem::copy_file(ca_from + "/" + f, dir + "/" + f,
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }
  auto p = StartProgram({"/bin/bash", SourceDir() + "/deploy/security/gen.sh", experiment, dir}, dir + "/gen.log");
  ASSERT_TRUE(p->WaitFor(seconds(60)));
  ASSERT_EQ(p->exit_code(), 0) << ReadFile(dir + "/gen.log");
}

// argv run with the given credentials ("" = none) instead of the test's own.
std::vector<std::string> WithCredentials(const std::string& dir, const std::vector<std::string>& argv,
                                         const std::string& role = "") {
  std::vector<std::string> a = {"/usr/bin/env", "-u", "CAMRL_DDS_SECURITY_DIR", "-u", "CAMRL_DDS_SECURITY_ROLE"};
  if (!dir.empty()) a.push_back("CAMRL_DDS_SECURITY_DIR=" + dir);
  if (!role.empty()) a.push_back("CAMRL_DDS_SECURITY_ROLE=" + role);
  a.insert(a.end(), argv.begin(), argv.end());
  return a;
}

class Security : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access("/usr/bin/openssl", X_OK) != 0) GTEST_SKIP() << "security test skipped: openssl not installed";
  }
  // Credentials of `c`'s experiment, used by this process (role operator) and its children.
  void Secure(const Cluster& c) {
    sec_ = c.dir() + "/sec";
    Generate(c.experiment(), sec_);
    setenv("CAMRL_DDS_SECURITY_DIR", sec_.c_str(), 1);
  }
  std::string sec_;
};

TEST_F(Security, ATinyTrainingRunWorksEndToEndWithAuthenticationAccessControlAndEncryption) {
  Cluster c(222, "sec_run");
  Secure(c);
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  c.StartReplay();
  c.StartLearner(400);
  c.StartActor(0, 1);
  auto logs = [&] {
    std::string out;
    for (const char* r : {"replay", "learner", "actor-0"}) out += std::string("---- ") + r + ":\n" + cli::TailOfFile(c.log(r), 12);
    return out;
  };
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    return Stat(w, "actor", 0, "weights_version") > 0 && Stat(w, "learner", 0, "updates", 0) >= 100;
  }, seconds(120))) << "no secure training\n" << logs();
  EXPECT_GT(Stat(w, "replay", 0, "chunks_stored", 0), 0);
  ASSERT_TRUE(c.learner()->WaitFor(seconds(120))) << logs();
  EXPECT_EQ(c.learner()->exit_code(), 0) << logs();
  ASSERT_TRUE(c.replay()->WaitFor(seconds(20))) << "replay ignored the learner's stop\n" << logs();
  EXPECT_EQ(c.replay()->exit_code(), 0);
  c.actor(0)->Signal(SIGTERM);
  ASSERT_TRUE(c.actor(0)->WaitFor(seconds(20)));
  EXPECT_EQ(c.actor(0)->exit_code(), 0) << logs();
  const auto eval = nlohmann::json::parse(ReadFile(c.run_dir() + "/eval.json"), nullptr, false);
  EXPECT_FALSE(eval.is_discarded()) << "no eval.json in " << c.run_dir();
}

// The user's path: only the experiment config's `security { enabled dir }` block, no
// environment variable. `camrl run` and its children must come up secured: the run trains to
// its end, and this process, which has no credentials, hears nothing of it (without
// security it would see every role's stats). DDS domain 224.
TEST_F(Security, TheConfigSwitchAloneSecuresACampaignRun) {
  unsetenv("CAMRL_DDS_SECURITY_DIR");
  unsetenv("CAMRL_DDS_SECURITY_ROLE");
  const std::string dir = MakeTempDir("sec_config");
  const std::string experiment = UniqueExperiment("sec_cfg");
  Generate(experiment, dir + "/sec");
  const std::string cfg = dir + "/secure.pbtxt";
  {
    std::ofstream out(cfg);
    out << ReadFile(TestConfig("tiny_synth.pbtxt")) << "\nsecurity { enabled: true dir: \"" << dir << "/sec\" }\n";
  }
  StatsWatch open(224, experiment);
  ASSERT_TRUE(open.ok());
  auto run = StartCamrl({"run", "--config", cfg, "--domain", "224", "--experiment", experiment, "--run-dir",
                         dir + "/run", "--data", TinyData(), "--total-updates", "300"},
                        dir + "/run.log");
  ASSERT_TRUE(run->WaitFor(seconds(240))) << cli::TailOfFile(dir + "/run.log", 20);
  EXPECT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/run.log", 20);
  EXPECT_TRUE(std::filesystem::exists(dir + "/run/eval.json")) << cli::TailOfFile(dir + "/run.log", 20);
  EXPECT_TRUE(open.All().empty()) << "a reader without credentials heard the secured run";
}

TEST_F(Security, ParticipantsWithoutValidCredentialsNeitherWriteNorReadAnything) {
  Cluster c(223, "sec_in");
  Secure(c);
  const std::string other_ca = c.dir() + "/other_ca", same_ca = c.dir() + "/same_ca";
  Generate("other_" + c.experiment(), other_ca);
  Generate("other_" + c.experiment(), same_ca, sec_);  // same CA, permissions for another partition
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  c.StartReplay();
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "replay", 0, "chunks_received") >= 0; }, seconds(30)))
      << cli::TailOfFile(c.log("replay"), 20);

  const std::vector<std::string> rogue = {CAMRL_ROGUE_BIN, std::to_string(c.domain()), c.experiment(), "5"};
  const std::vector<std::string> probe = {CamrlBin(), "bench", "probe", "--domain", std::to_string(c.domain()),
                                          "--experiment", c.experiment(), "--role", "replay", "--within", "5"};
  struct Intruder {
    const char* name;
    std::string dir;
  };
  const Intruder intruders[] = {{"no-credentials", ""}, {"other-ca", other_ca}, {"same-ca-other-experiment", same_ca}};
  for (const auto& in : intruders) {
    SCOPED_TRACE(in.name);
    const double before = Stat(w, "replay", 0, "chunks_received", 0);
    // Writing: the rogue never matches the replay (it waits 10 s, then gives up).
    auto writer = StartProgram(WithCredentials(in.dir, rogue, "actor"), c.dir() + "/rogue-" + in.name + ".log");
    // Reading: the probe gets no stats sample of the replay within 5 s.
    auto reader = StartProgram(WithCredentials(in.dir, probe), c.dir() + "/probe-" + in.name + ".log");
    ASSERT_TRUE(writer->WaitFor(seconds(40)));
    ASSERT_TRUE(reader->WaitFor(seconds(40)));
    EXPECT_NE(writer->exit_code(), 0) << "the intruder wrote: " << ReadFile(c.dir() + "/rogue-" + in.name + ".log");
    EXPECT_NE(reader->exit_code(), 0) << "the intruder read: " << ReadFile(c.dir() + "/probe-" + in.name + ".log");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // a stats period
    EXPECT_EQ(Stat(w, "replay", 0, "chunks_received", 0), before) << "the replay received the intruder's chunks";
    std::printf("security: intruder %s: replay received %.0f of its chunks; its reader: %s\n", in.name,
                Stat(w, "replay", 0, "chunks_received", 0) - before,
                reader->exit_code() == 0 ? "GOT stats" : "got nothing");
  }

  // The control: with the experiment's credentials the same two programs get through.
  auto writer = StartProgram(WithCredentials(sec_, rogue, "actor"), c.dir() + "/rogue-valid.log");
  auto reader = StartProgram(WithCredentials(sec_, probe), c.dir() + "/probe-valid.log");
  ASSERT_TRUE(writer->WaitFor(seconds(40)));
  ASSERT_TRUE(reader->WaitFor(seconds(40)));
  EXPECT_EQ(writer->exit_code(), 0) << ReadFile(c.dir() + "/rogue-valid.log");
  EXPECT_EQ(reader->exit_code(), 0) << ReadFile(c.dir() + "/probe-valid.log");
  EXPECT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "replay", 0, "chunks_received", 0) >= 15; }, seconds(10)))
      << "the control writer's chunks did not arrive: the intrusion counts above prove nothing";
  EXPECT_TRUE(c.replay()->running());
}

// A participant whose files are missing fails with one line naming the file and the fix.
TEST_F(Security, MissingCredentialsFailWithTheFileAndTheGenCommand) {
  const std::string dir = MakeTempDir("sec_missing");
  auto p = StartProgram(WithCredentials(dir, {CamrlBin(), "bench", "probe", "--domain", "222", "--experiment", "x",
                                              "--role", "replay", "--within", "1"}),
                        dir + "/probe.log");
  ASSERT_TRUE(p->WaitFor(seconds(20)));
  EXPECT_EQ(p->exit_code(), 1);
  const std::string log = ReadFile(dir + "/probe.log");
  EXPECT_NE(log.find(dir + "/ca.pem"), std::string::npos) << log;
  EXPECT_NE(log.find("deploy/security/gen.sh x " + dir), std::string::npos) << log;
}

}  // namespace
}  // namespace camrl::tests
