// Bad input at the command line: a malformed config, a missing data directory, a checkpoint
// of another architecture (or algorithm, or corrupt). Each must end the command with a
// non-zero exit and ONE line on stderr that names what is wrong and where.
// The libFuzzer side of bad input (parsers and validators) is fuzz/; this is the user's view.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/pose_regressor.h"
#include "tests/harness.h"

namespace camrl::tests {
namespace {

// Only the DDS domain the commands below would use if they got that far (they must not).
constexpr const char* kDomain = "216";

struct Outcome {
  int exit_code = -1;
  std::vector<std::string> stderr_lines;
};

// Runs `camrl <args>`; stdout is dropped, stderr collected line by line.
Outcome RunCamrl(const std::vector<std::string>& args) {
  std::string cmd = "'" + CamrlBin() + "'";
  for (const std::string& a : args) cmd += " '" + a + "'";
  cmd += " 2>&1 >/dev/null </dev/null";
  Outcome out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int status = ::pclose(p);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) out.stderr_lines.push_back(line);
  }
  return out;
}

// Runs `camrl <args>` and returns its stdout (stderr dropped) and exit code.
Outcome RunCamrlStdout(const std::vector<std::string>& args, std::string* out) {
  std::string cmd = "'" + CamrlBin() + "'";
  for (const std::string& a : args) cmd += " '" + a + "'";
  cmd += " 2>/dev/null </dev/null";
  Outcome o;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return o;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out->append(buf, n);
  const int status = ::pclose(p);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

std::string Joined(const Outcome& o) {
  std::string s;
  for (const auto& l : o.stderr_lines) s += "\n  " + l;
  return "exit " + std::to_string(o.exit_code) + ", stderr:" + s;
}

// Non-zero exit, exactly one stderr line, containing every one of `needles`.
void ExpectOneClearLine(const Outcome& o, const std::vector<std::string>& needles) {
  EXPECT_NE(o.exit_code, 0) << Joined(o);
  EXPECT_LT(o.exit_code, 128) << "killed by a signal: " << Joined(o);
  ASSERT_EQ(o.stderr_lines.size(), 1u) << Joined(o);
  for (const std::string& n : needles) {
    EXPECT_NE(o.stderr_lines[0].find(n), std::string::npos) << "'" << n << "' missing: " << Joined(o);
  }
}

std::string WriteFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const char* kValidHead = "name: \"bad_input\"\ndata { synthetic: true }\n";

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir("bad_input"); }
  std::string dir_;
};

TEST_F(BadInputTest, ConfigSyntaxErrorNamesFileLineAndColumnInEveryRole) {
  const std::string cfg = WriteFile(dir_, "syntax.pbtxt", std::string(kValidHead) + "replay {\n  capacity: -3\n}\n");
  for (const char* role : {"run", "learner"}) {
    SCOPED_TRACE(role);
    ExpectOneClearLine(RunCamrl({role, "--config", cfg, "--domain", kDomain, "--run-dir", dir_ + "/run"}),
                       {cfg + ":4:13:", "integer"});
  }
  ExpectOneClearLine(RunCamrl({"replay", "--config", cfg, "--domain", kDomain}), {cfg + ":4:13:"});
  ExpectOneClearLine(RunCamrl({"actor", "--config", cfg, "--id", "0", "--domain", kDomain}), {cfg + ":4:13:"});
}

TEST_F(BadInputTest, ConfigUnknownFieldIsNamedWithItsLine) {
  const std::string cfg = WriteFile(dir_, "unknown.pbtxt", std::string(kValidHead) + "learner { batchsize: 3 }\n");
  ExpectOneClearLine(RunCamrl({"learner", "--config", cfg, "--domain", kDomain, "--run-dir", dir_ + "/run"}),
                     {cfg + ":3:", "batchsize"});
}

TEST_F(BadInputTest, ConfigValueOutOfRangeNamesTheField) {
  const std::string cfg = WriteFile(dir_, "range.pbtxt",
                                    std::string(kValidHead) + "replay { capacity: 100 min_size_to_sample: 500 }\n");
  ExpectOneClearLine(RunCamrl({"run", "--config", cfg, "--domain", kDomain, "--run-dir", dir_ + "/run"}),
                     {cfg, "replay.capacity", "100", "500"});
  const std::string ddpg = WriteFile(dir_, "ddpg.pbtxt", std::string(kValidHead) + "learner { algorithm: \"ddpg\" }\n");
  ExpectOneClearLine(RunCamrl({"learner", "--config", ddpg, "--domain", kDomain, "--run-dir", dir_ + "/run"}),
                     {ddpg, "learner.algorithm", "ccs-cont"});
}

TEST_F(BadInputTest, MissingConfigFileIsNamed) {
  const std::string cfg = dir_ + "/absent.pbtxt";
  const Outcome o = RunCamrl({"learner", "--config", cfg, "--domain", kDomain});
  EXPECT_NE(o.exit_code, 0) << Joined(o);
  // CLI11's own check: the message line, then its standard "Run with --help" hint.
  ASSERT_GE(o.stderr_lines.size(), 1u) << Joined(o);
  EXPECT_LE(o.stderr_lines.size(), 2u) << Joined(o);
  EXPECT_NE(o.stderr_lines[0].find(cfg), std::string::npos) << Joined(o);
}

// A mistyped command is named, with the commands there are, not "A subcommand is required".
TEST_F(BadInputTest, UnknownCommandIsNamedWithTheCommandsThereAre) {
  ExpectOneClearLine(RunCamrl({"trian", "--config", "x.pbtxt"}), {"unknown command 'trian'", "run, replay"});
  ExpectOneClearLine(RunCamrl({"bench", "speed"}), {"camrl bench: unknown command 'speed'", "nn"});
  ExpectOneClearLine(RunCamrl({"dataset", "synthetic", "--out", dir_ + "/d"}),
                     {"unknown command 'synthetic'", "synth, sheet"});
}

// --version says what the build can do (the container image has no video files), and still
// answers when CAMRL_ISA names a path this CPU cannot run.
TEST_F(BadInputTest, VersionNamesTheBuildsVideoAndKernels) {
  std::string out;
  EXPECT_EQ(RunCamrlStdout({"--version"}, &out).exit_code, 0);
  EXPECT_EQ(out.rfind("camrl 0.1.0 (video files: yes; kernels: ", 0), 0u) << out;  // tests need video
  out.clear();
  ::setenv("CAMRL_ISA", "no-such-isa", 1);
  const int code = RunCamrlStdout({"--version"}, &out).exit_code;
  ::unsetenv("CAMRL_ISA");
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("kernels: none: CAMRL_ISA is not usable here"), std::string::npos) << out;
}

TEST_F(BadInputTest, MissingDataDirectoryIsNamedByEveryCommandThatReadsImages) {
  const std::string none = dir_ + "/no-such-data";
  const std::string cfg = TestConfig("tiny_dcs.pbtxt");
  ExpectOneClearLine(RunCamrl({"eval", "--data", none, "--agent", "stay", "--episodes", "5"}),
                     {none, "no such data directory", "--data"});
  ExpectOneClearLine(RunCamrl({"train-pose", "--data", none, "--out", dir_ + "/pose.ckpt"}),
                     {none, "no such data directory"});
  ExpectOneClearLine(RunCamrl({"actor", "--config", cfg, "--id", "0", "--data", none, "--domain", kDomain}),
                     {none, "no such data directory"});
  ExpectOneClearLine(
      RunCamrl({"learner", "--config", cfg, "--data", none, "--domain", kDomain, "--run-dir", dir_ + "/run"}),
      {none, "no such data directory"});
}

// `camrl run` checks the directory before it starts any child (with restarts on by default,
// a child-side failure would take every child's restarts first).
TEST_F(BadInputTest, RunWithMissingDataDirectoryFailsBeforeStartingChildren) {
  const std::string none = dir_ + "/no-such-data";
  ExpectOneClearLine(RunCamrl({"run", "--config", TestConfig("tiny_dcs.pbtxt"), "--data", none, "--domain",
                               kDomain, "--run-dir", dir_ + "/run"}),
                     {none, "no such data directory"});
}

// Checkpoints for `camrl eval --env dcs --agent dqn` (a 5-action Q network).
class BadCheckpointTest : public BadInputTest {
 protected:
  Outcome EvalDqn(const std::string& checkpoint) {
    return RunCamrl({"eval", "--env", "dcs", "--agent", "dqn", "--checkpoint", checkpoint, "--data", TinyData(),
                     "--persons-train", "1-3", "--episodes", "5"});
  }
  std::string SaveDdqn(int outputs, const std::string& name) {
    nn::DdqnOptions o;
    o.network.outputs = outputs;
    nn::DdqnLearner learner(o);
    const std::string path = dir_ + "/" + name;
    EXPECT_TRUE(checkpoint::SaveCheckpointFile(path, learner.Snapshot()).ok());
    return path;
  }
};

TEST_F(BadCheckpointTest, MatchingCheckpointIsAccepted) {
  // The control: the same command with a 5-action checkpoint succeeds.
  const Outcome o = EvalDqn(SaveDdqn(5, "dcs.ckpt"));
  EXPECT_EQ(o.exit_code, 0) << Joined(o);
}

TEST_F(BadCheckpointTest, CheckpointOfAnotherArchitectureNamesFileNetworkAndEnv) {
  const std::string path = SaveDdqn(7, "ccs.ckpt");  // a CCS (7-action) network
  ExpectOneClearLine(EvalDqn(path), {path, "q_net(outputs=7", "dcs"});
}

TEST_F(BadCheckpointTest, CheckpointOfAnotherAlgorithmIsNamed) {
  nn::PoseRegressor pose{nn::PoseRegressorOptions{}};
  const std::string path = dir_ + "/pose.ckpt";
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, pose.Snapshot()).ok());
  ExpectOneClearLine(EvalDqn(path), {path, "'pose'", "'ddqn'"});
}

TEST_F(BadCheckpointTest, CorruptOrTruncatedCheckpointIsNamed) {
  const std::string good = SaveDdqn(5, "good.ckpt");
  const std::string bytes = ReadFile(good);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  const std::string corrupt = WriteFile(dir_, "corrupt.ckpt", flipped);
  ExpectOneClearLine(EvalDqn(corrupt), {corrupt, "checksum"});
  const std::string truncated = WriteFile(dir_, "truncated.ckpt", bytes.substr(0, bytes.size() / 3));
  ExpectOneClearLine(EvalDqn(truncated), {truncated, "corrupt"});
  const std::string missing = dir_ + "/absent.ckpt";
  ExpectOneClearLine(EvalDqn(missing), {missing, "cannot open"});
}

// An option that is accepted must do something: a checkpoint picks the agent it holds, and
// an option that has no effect with the others given is refused, naming itself.
TEST_F(BadCheckpointTest, EvalWithOnlyACheckpointEvaluatesTheAgentItHolds) {
  const std::string path = SaveDdqn(5, "dcs.ckpt");
  std::string out;
  const Outcome o = RunCamrlStdout({"eval", "--checkpoint", path, "--data", TinyData(), "--persons-train", "1-3",
                                    "--episodes", "5"}, &out);
  EXPECT_EQ(o.exit_code, 0) << out;
  EXPECT_NE(out.find("env dcs  agent dqn"), std::string::npos) << out;
}

TEST_F(BadCheckpointTest, AnExportedModelKnowsItsEnvAndOnlyOnnxTakesIt) {
  const std::string model = dir_ + "/ccs.onnx";
  ASSERT_EQ(RunCamrl({"export", "--checkpoint", SaveDdqn(7, "ccs.ckpt"), "--out", model}).exit_code, 0);
  ExpectOneClearLine(RunCamrl({"eval", "--model", model, "--env", "dcs", "--data", TinyData(), "--persons-train",
                               "1-3", "--episodes", "5"}),
                     {model, "holds a ccs agent"});
  ExpectOneClearLine(RunCamrl({"eval", "--agent", "stay", "--model", model, "--data", TinyData(), "--persons-train",
                               "1-3", "--episodes", "5"}),
                     {"--model", "'stay'"});
}

TEST_F(BadCheckpointTest, ACheckpointIsNeverSilentlyLeftUnused) {
  const std::string dcs = SaveDdqn(5, "dcs.ckpt");
  const std::string ccs = SaveDdqn(7, "ccs.ckpt");
  const std::vector<std::string> data = {"--data", TinyData(), "--persons-train", "1-3", "--episodes", "5"};
  auto eval = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "eval");
    args.insert(args.end(), data.begin(), data.end());
    return RunCamrl(args);
  };
  ExpectOneClearLine(eval({"--agent", "stay", "--checkpoint", dcs}), {"'stay' reads no checkpoint", dcs});
  ExpectOneClearLine(eval({"--agent", "oracle", "--checkpoint", dcs}), {"'oracle' reads no checkpoint"});
  ExpectOneClearLine(eval({"--checkpoint", ccs, "--env", "dcs"}), {ccs, "holds a ccs agent", "--env dcs"});
  ExpectOneClearLine(RunCamrl({"render", "--checkpoint", ccs, "--env", "dcs", "--data", TinyData(), "--out",
                               dir_ + "/render"}),
                     {ccs, "holds a ccs agent"});
  ExpectOneClearLine(RunCamrl({"render", "--agent", "stay", "--checkpoint", dcs, "--data", TinyData(), "--out",
                               dir_ + "/render"}),
                     {"'stay' reads no checkpoint"});
  ExpectOneClearLine(RunCamrl({"control", "--checkpoint", ccs, "--env", "ccs", "--video", dir_ + "/v.avi", "--out",
                               dir_ + "/o.avi"}),
                     {"--env goes with --agent stay"});
}

TEST_F(BadInputTest, EvalRefusesOptionsThatHaveNoEffect) {
  const std::vector<std::string> base = {"eval", "--data", TinyData(), "--episodes", "5"};
  auto eval = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCamrl(args);
  };
  ExpectOneClearLine(eval({"--persons-test", "4"}), {"--persons-test has no effect with --split train"});
  ExpectOneClearLine(eval({"--split", "test", "--persons-train", "1"}), {"--persons-train has no effect"});
  ExpectOneClearLine(eval({"--face-centre", "code"}), {"--face-centre", "dcs has none"});
  ExpectOneClearLine(eval({"--reward", "clipped", "--a-r", "0.3"}), {"--a-p and --a-r", "clipped"});
}

// --split val takes its persons from --persons-val only, and holds them apart from the
// other splits as data.val_persons does; the data must have every one of them.
TEST_F(BadInputTest, EvalSplitValChecksItsPersons) {
  const std::vector<std::string> base = {"eval", "--data", TinyData(), "--episodes", "5"};  // persons 01-04
  auto eval = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCamrl(args);
  };
  ExpectOneClearLine(eval({"--split", "val"}), {"--split val needs --persons-val"});
  ExpectOneClearLine(eval({"--split", "val", "--persons-val", "3,12"}), {"--persons-val: persons 12", "--persons-test"});
  ExpectOneClearLine(eval({"--split", "val", "--persons-val", "2-3", "--persons-train", "1-2"}),
                     {"--persons-val: persons 02", "--persons-train"});
  ExpectOneClearLine(eval({"--split", "val", "--persons-val", "16"}), {"--persons-val", "16"});
  ExpectOneClearLine(eval({"--split", "val", "--persons-val", "3-5"}), {"val split: persons 05 not found"});
  ExpectOneClearLine(eval({"--persons-val", "2"}), {"--persons-val has no effect with --split train"});
  std::string out;
  const Outcome ok = RunCamrlStdout({"eval", "--data", TinyData(), "--episodes", "20", "--split", "val",
                                     "--persons-val", "2-3", "--persons-train", "1,4", "--json"},
                                    &out);
  ASSERT_EQ(ok.exit_code, 0) << out;
  EXPECT_NE(out.find("split val (persons 02-03)"), std::string::npos) << out;
  EXPECT_NE(out.find("\"split\":\"val\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"per_person\":{\"02\":"), std::string::npos) << out;
  EXPECT_EQ(out.find("\"01\":"), std::string::npos) << out;
}

// CLI11 refuses these itself: the message line, then its "Run with --help" hint.
TEST_F(BadInputTest, OptionsThatOnlyQualifyAnotherNeedIt) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"monitor", "--experiment", "x", "--once", "--refresh", "2"}, "--refresh excludes --once"},
      {{"monitor", "--experiment", "x", "--once", "--exit-when-done"}, "--once excludes --exit-when-done"},
      {{"monitor", "--experiment", "x", "--settle", "1"}, "--settle requires --once"},
      {{"monitor", "--experiment", "x", "--record-every", "5"}, "--record-every requires --record"},
      {{"monitor", "--experiment", "x", "--json", "--plain"}, "--json excludes --plain"},
      {{"plot", dir_, "--out", dir_ + "/p.png", "--keys", "replay/size"}, "--keys requires --services"},
      {{"reproduce", "table4", "--list", "--jobs", "2"}, "--jobs excludes --list"},
      {{"reproduce", "table4", "--report-only", "--threads", "2"}, "--threads excludes --report-only"},
      {{"render", "--agent", "stay", "--data", TinyData(), "--out", dir_ + "/r", "--split", "test", "--persons", "1"},
       "--split excludes --persons"},
  };
  for (const auto& [args, needle] : cases) {
    SCOPED_TRACE(needle);
    const Outcome o = RunCamrl(args);
    EXPECT_NE(o.exit_code, 0) << Joined(o);
    ASSERT_GE(o.stderr_lines.size(), 1u) << Joined(o);
    EXPECT_LE(o.stderr_lines.size(), 2u) << Joined(o);
    EXPECT_NE(o.stderr_lines[0].find(needle), std::string::npos) << Joined(o);
  }
  ExpectOneClearLine(RunCamrl({"bench", "transport", "--parts", "weights", "--writers", "2"}),
                     {"--writers shapes the ingest part"});
  ExpectOneClearLine(RunCamrl({"bench", "transport", "--parts", "ingest", "--weights-bytes", "1000"}),
                     {"--weights-bytes shapes the weights part"});
}

}  // namespace
}  // namespace camrl::tests
