// The exporter against OpenCV DNN: the exported graph computes camrl's own inference on
// real env frames (the synthetic data set, written once per run), `camrl eval --agent onnx`
// reproduces `--agent dqn|ddpg`, and bad files and arguments get one-line errors.
#include "learner/onnx_export.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/env/env_data.h"
#include "common/env/evaluate.h"
#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/onnx/onnx_agent.h"
#include "learner/network_agents.h"
#include "learner/onnx_test_networks.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;
using nn::Activation;
using nn::Regularization;

// Removed when the test program ends.
const std::string& TempDir() {
  static const std::string dir = [] {
    const fs::path d = fs::temp_directory_path() / ("camrl_onnx_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

// Persons 1-2 of the built-in synthetic data set (what a fresh machine trains on).
const std::string& SynthDir() {
  static const std::string dir = [] {
    const std::string d = TempDir() + "/synth";
    data::SynthOptions o;
    o.persons = 2;
    o.threads = 2;
    const Status s = data::WriteSyntheticHpid(d, o);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return d;
  }();
  return dir;
}

std::shared_ptr<const env::EnvData> SynthEnvData() {
  static const std::shared_ptr<const env::EnvData> data = [] {
    env::EnvDataOptions prep;  // dcs and ccs
    auto dataset = data::LoadHpid(SynthDir(), {1, 2}, env::LoadOptionsFor(prep));
    EXPECT_TRUE(dataset.ok()) << dataset.status().ToString();
    auto d = env::PrepareEnvData(*dataset, prep);
    EXPECT_TRUE(d.ok()) << d.status().ToString();
    return *d;
  }();
  return data;
}

// Keeps the frames an agent was shown (up to `limit`), passing the call on.
class RecordingAgent final : public env::Agent {
 public:
  RecordingAgent(env::Agent* inner, std::size_t limit) : inner_(inner), limit_(limit) {}
  std::string name() const override { return inner_->name(); }
  Status Act(const env::AgentInput& in, env::Action* actions) override {
    for (int i = 0; i < in.n && frames.size() < limit_ * kFrameBytes; ++i) {
      frames.insert(frames.end(), in.frames + i * kFrameBytes, in.frames + (i + 1) * kFrameBytes);
    }
    return inner_->Act(in, actions);
  }
  int count() const { return static_cast<int>(frames.size() / kFrameBytes); }
  std::vector<std::uint8_t> frames;

 private:
  env::Agent* inner_;
  std::size_t limit_;
};

// `n` frames of the evaluation protocol of `kind` as `agent` plays it.
std::vector<std::uint8_t> EvalFrames(env::EnvKind kind, env::Agent* agent, int n) {
  RecordingAgent rec(agent, static_cast<std::size_t>(n));
  env::EvalOptions o;
  o.episodes = (n + env::DefaultEpisodeLength(kind) - 1) / env::DefaultEpisodeLength(kind);
  o.batch = 1;  // one episode after another: the first n frames are whole episodes
  auto r = env::Evaluate(kind, SynthEnvData(), rec, o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(rec.count(), n);
  return rec.frames;
}

std::vector<std::uint8_t> OracleFrames(env::EnvKind kind, int n) {
  std::unique_ptr<env::Agent> oracle = env::MakeOracleAgent();
  return EvalFrames(kind, oracle.get(), n);
}

struct Comparison {
  double max_abs_diff = 0;
  double scale = 0;  // max |camrl output|
};

// camrl's inference outputs (row-major [n x k]) against OpenCV DNN's on the same frames.
Comparison Compare(const std::vector<float>& mine, const std::string& model, const std::vector<std::uint8_t>& frames,
                   int k) {
  auto net = onnx_model::OpenCvOnnxNet::Load(model);
  EXPECT_TRUE(net.ok()) << net.status().ToString();
  Comparison c;
  if (!net.ok()) return c;
  const int n = static_cast<int>(frames.size() / kFrameBytes);
  std::vector<float> theirs;
  const Status s = (*net)->Forward(frames.data(), n, &theirs);
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ((*net)->outputs(), k);
  EXPECT_EQ(theirs.size(), mine.size());
  if (theirs.size() != mine.size()) return c;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    c.max_abs_diff = std::max(c.max_abs_diff, std::fabs(double(mine[i]) - double(theirs[i])));
    c.scale = std::max(c.scale, std::fabs(double(mine[i])));
  }
  return c;
}

void ReportAndCheck(const std::string& what, const Comparison& c, int frames) {
  std::printf("%s: %d eval frames, max |camrl - OpenCV DNN| = %.3g, output scale (max |camrl|) %.3g, "
              "relative %.3g\n",
              what.c_str(), frames, c.max_abs_diff, c.scale, c.scale > 0 ? c.max_abs_diff / c.scale : 0.0);
  EXPECT_GT(c.scale, 0.05) << what << ": outputs too close to zero to tell anything";
  EXPECT_LE(c.max_abs_diff, 1e-4 * c.scale) << what;
}

constexpr int kFrames = 500;

struct QCase {
  const char* name;
  env::EnvKind kind;
  bool dueling;
  Activation act;
  Regularization reg;
};

void PrintTo(const QCase& c, std::ostream* os) { *os << c.name; }

class QNetworkExport : public ::testing::TestWithParam<QCase> {};

TEST_P(QNetworkExport, OpenCvDnnComputesCamrlsQValuesOnEvalFrames) {
  const QCase& c = GetParam();
  const int k = env::NumDiscreteActions(c.kind);
  const std::vector<std::uint8_t> stats = OracleFrames(c.kind, 64);
  std::unique_ptr<nn::QNetwork> net = testing::RandomQNetwork(k, c.dueling, c.act, c.reg, 21, stats.data(), 64);
  auto model = BuildQNetworkModel(*net);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const std::string path = TempDir() + "/" + c.name + ".onnx";
  ASSERT_TRUE((*model)->WriteFile(path).ok());

  QNetworkAgent agent(net.get(), "dqn");
  const std::vector<std::uint8_t> frames = EvalFrames(c.kind, &agent, kFrames);
  std::vector<float> q(std::size_t(kFrames) * k);
  net->Predict(nn::Observations::Frames(frames.data(), kFrames), q.data());
  ReportAndCheck(c.name, Compare(q, path, frames, k), kFrames);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, QNetworkExport,
    ::testing::Values(QCase{"dqn_dcs_elu_bn", env::EnvKind::kDcs, false, Activation::kElu, Regularization::kBatchNorm},
                      QCase{"dueling_ccs_elu_bn", env::EnvKind::kCcs, true, Activation::kElu,
                            Regularization::kBatchNorm},
                      QCase{"dqn_dcs_relu_bn_dropout", env::EnvKind::kDcs, false, Activation::kRelu,
                            Regularization::kBatchNormDropout},
                      QCase{"dqn_ccs_relu_dropout", env::EnvKind::kCcs, false, Activation::kRelu,
                            Regularization::kDropout}),
    [](const ::testing::TestParamInfo<QCase>& i) { return std::string(i.param.name); });

TEST(ActorExport, OpenCvDnnComputesCamrlsActionsOnEvalFrames) {
  const env::EnvKind kind = env::EnvKind::kCcsCont;
  const std::vector<std::uint8_t> stats = OracleFrames(kind, 64);
  std::unique_ptr<nn::ActorCritic> net =
      testing::RandomActorCritic(Activation::kElu, Regularization::kBatchNorm, 22, stats.data(), 64);
  auto model = BuildActorModel(*net);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const std::string path = TempDir() + "/ddpg.onnx";
  ASSERT_TRUE((*model)->WriteFile(path).ok());

  ActorCriticAgent agent(net.get(), "ddpg");
  const std::vector<std::uint8_t> frames = EvalFrames(kind, &agent, kFrames);
  std::vector<float> a(std::size_t(kFrames) * 3);
  net->Act(nn::Observations::Frames(frames.data(), kFrames), a.data());
  ReportAndCheck("ddpg_ccs_cont_elu_bn", Compare(a, path, frames, 3), kFrames);
}

// ---- the evaluation protocol through both agents ----

std::string SaveCheckpoint(const nn::Network& net, const std::string& algorithm, const std::string& name) {
  nn::LearnerState state;
  state.algorithm = algorithm;
  state.learner_step = 1234;
  state.networks.push_back(nn::CaptureWeights(net, "online"));
  state.extra["last_eval_update"] = "1000";
  state.extra["last_eval_a"] = "1.5";
  state.extra["last_eval_b"] = "2.5";
  const std::string path = TempDir() + "/" + name + ".ckpt";
  EXPECT_TRUE(checkpoint::SaveCheckpointFile(path, state).ok());
  return path;
}

void ExpectSameEvaluation(env::EnvKind kind, env::Agent& a, env::Agent& b) {
  env::EvalOptions o;
  o.episodes = 20;
  o.batch = 10;
  auto ra = env::Evaluate(kind, SynthEnvData(), a, o);
  auto rb = env::Evaluate(kind, SynthEnvData(), b, o);
  ASSERT_TRUE(ra.ok() && rb.ok());
  ASSERT_EQ(ra->final_states.size(), rb->final_states.size());
  int same = 0;
  for (std::size_t i = 0; i < ra->final_states.size(); ++i) {
    const env::EnvState &x = ra->final_states[i], &y = rb->final_states[i];
    same += x.tilt == y.tilt && x.pan == y.pan && x.cx == y.cx && x.cy == y.cy && x.z == y.z;
  }
  EXPECT_EQ(same, o.episodes);
  EXPECT_DOUBLE_EQ(ra->tilt_error_deg, rb->tilt_error_deg);
  EXPECT_DOUBLE_EQ(ra->pan_error_deg, rb->pan_error_deg);
  EXPECT_DOUBLE_EQ(ra->position_error_px, rb->position_error_px);
  EXPECT_DOUBLE_EQ(ra->zoom_error_px, rb->zoom_error_px);
  EXPECT_DOUBLE_EQ(ra->mean_error, rb->mean_error);
}

TEST(OnnxAgent, EvaluatesLikeTheCheckpointAgent) {
  {
    const std::vector<std::uint8_t> stats = OracleFrames(env::EnvKind::kDcs, 64);
    auto net = testing::RandomQNetwork(5, false, Activation::kElu, Regularization::kBatchNorm, 31, stats.data(), 64);
    const std::string ckpt = SaveCheckpoint(*net, "ddqn", "eval_dqn");
    const std::string model = TempDir() + "/eval_dqn.onnx";
    auto summary = ExportCheckpointToOnnx(ckpt, "", model);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_EQ(summary->metadata.at("eval_tilt_error_deg"), "1.5");
    EXPECT_EQ(summary->metadata.at("learner_step"), "1234");
    auto dqn = LoadDqnAgent(ckpt, env::EnvKind::kDcs);
    auto onnx = onnx_model::LoadOnnxAgent(model, env::EnvKind::kDcs);
    ASSERT_TRUE(dqn.ok() && onnx.ok()) << onnx.status().ToString();
    ExpectSameEvaluation(env::EnvKind::kDcs, **dqn, **onnx);
  }
  {
    const std::vector<std::uint8_t> stats = OracleFrames(env::EnvKind::kCcs, 64);
    auto net = testing::RandomQNetwork(7, true, Activation::kElu, Regularization::kBatchNorm, 32, stats.data(), 64);
    const std::string ckpt = SaveCheckpoint(*net, "ddqn", "eval_dueling");
    const std::string model = TempDir() + "/eval_dueling.onnx";
    ASSERT_TRUE(ExportCheckpointToOnnx(ckpt, "online", model).ok());
    auto dqn = LoadDqnAgent(ckpt, env::EnvKind::kCcs);
    auto onnx = onnx_model::LoadOnnxAgent(model, env::EnvKind::kCcs);
    ASSERT_TRUE(dqn.ok() && onnx.ok());
    ExpectSameEvaluation(env::EnvKind::kCcs, **dqn, **onnx);
  }
  {
    const std::vector<std::uint8_t> stats = OracleFrames(env::EnvKind::kCcsCont, 64);
    auto net = testing::RandomActorCritic(Activation::kElu, Regularization::kBatchNorm, 33, stats.data(), 64);
    const std::string ckpt = SaveCheckpoint(*net, "ddpg", "eval_ddpg");
    const std::string model = TempDir() + "/eval_ddpg.onnx";
    ASSERT_TRUE(ExportCheckpointToOnnx(ckpt, "", model).ok());
    auto ddpg = LoadDdpgAgent(ckpt, env::EnvKind::kCcsCont);
    auto onnx = onnx_model::LoadOnnxAgent(model, env::EnvKind::kCcsCont);
    ASSERT_TRUE(ddpg.ok() && onnx.ok());
    ExpectSameEvaluation(env::EnvKind::kCcsCont, **ddpg, **onnx);
  }
}

// ---- through bin/camrl ----

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

CommandResult RunCamrl(const std::string& args) {
  static int calls = 0;
  const std::string out = TempDir() + "/cmd" + std::to_string(++calls);
  const std::string command = "timeout 120 '" + std::string(CAMRL_ONNX_TEST_BIN) + "' " + args + " > '" + out +
                              ".out' 2> '" + out + ".err'";
  const int status = std::system(command.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto read = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  r.out = read(out + ".out");
  r.err = read(out + ".err");
  return r;
}

// The table `camrl eval` prints on stdout, its "agent NAME" blanked.
std::string TableOf(const std::string& out, const std::string& agent) {
  std::string table = out;
  const std::string name = "agent " + agent + " ";
  for (std::size_t at; (at = table.find(name)) != std::string::npos;) table.replace(at, name.size(), "agent - ");
  return table;
}

void ExpectOneLineError(const CommandResult& r, const std::string& command, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("camrl " + command + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(OnnxCommands, EvalOfTheExportedModelPrintsTheCheckpointsTable) {
  const std::string data = " --data '" + SynthDir() + "' --persons-train 1-2 --episodes 20";
  // DQN on dcs: a random network's checkpoint.
  const std::vector<std::uint8_t> stats = OracleFrames(env::EnvKind::kDcs, 64);
  auto net = testing::RandomQNetwork(5, false, Activation::kElu, Regularization::kBatchNorm, 41, stats.data(), 64);
  const std::string ckpt = SaveCheckpoint(*net, "ddqn", "cli_dqn");
  const std::string model = TempDir() + "/cli_dqn.onnx";
  CommandResult e = RunCamrl("export --checkpoint '" + ckpt + "' --out '" + model + "'");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("env: dcs"), std::string::npos) << e.out;
  CommandResult dqn = RunCamrl("eval --env dcs --agent dqn --checkpoint '" + ckpt + "'" + data);
  CommandResult onnx = RunCamrl("eval --env dcs --agent onnx --model '" + model + "'" + data);
  ASSERT_EQ(dqn.exit_code, 0) << dqn.err;
  ASSERT_EQ(onnx.exit_code, 0) << onnx.err;
  EXPECT_FALSE(TableOf(dqn.out, "dqn").empty());
  EXPECT_EQ(TableOf(dqn.out, "dqn"), TableOf(onnx.out, "onnx")) << dqn.out << onnx.out;

  // DDPG on ccs-cont: the committed trained checkpoint.
  const std::string ddpg = std::string(CAMRL_ONNX_TEST_SOURCE_DIR) + "/tests/data/ccs_cont_hint_g01_synth.ckpt";
  const std::string ddpg_model = TempDir() + "/cli_ddpg.onnx";
  ASSERT_EQ(RunCamrl("export --checkpoint '" + ddpg + "' --out '" + ddpg_model + "'").exit_code, 0);
  CommandResult a = RunCamrl("eval --env ccs-cont --agent ddpg --checkpoint '" + ddpg + "'" + data);
  CommandResult b = RunCamrl("eval --env ccs-cont --agent onnx --model '" + ddpg_model + "'" + data);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(TableOf(a.out, "ddpg"), TableOf(b.out, "onnx")) << a.out << b.out;

  // The model's env decides: a ccs-cont model refuses --env ccs; --model is onnx's alone.
  ExpectOneLineError(RunCamrl("eval --env ccs --agent onnx --model '" + ddpg_model + "'" + data), "eval",
                     "give --env ccs-cont");
  ExpectOneLineError(RunCamrl("eval --env dcs --agent dqn --checkpoint '" + ckpt + "' --model '" + model + "'" + data),
                     "eval", "--model");
  ExpectOneLineError(RunCamrl("eval --env dcs --agent stay --model '" + model + "'" + data), "eval", "--model");
  ExpectOneLineError(RunCamrl("eval --env dcs --agent onnx --model '" + model + "' --checkpoint '" + ckpt + "'" + data),
                     "eval", "--checkpoint");
  ExpectOneLineError(RunCamrl("eval --env dcs --agent onnx" + data), "eval", "--model");
}

TEST(OnnxCommands, BadFilesGetOneLineErrors) {
  const std::string data = " --data '" + SynthDir() + "' --persons-train 1-2 --episodes 2";
  const std::string garbage = TempDir() + "/garbage.onnx";
  {
    std::ofstream out(garbage, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>((i * 7919 + 13) % 251));
  }
  // A real model cut in half.
  const std::vector<std::uint8_t> stats = OracleFrames(env::EnvKind::kDcs, 16);
  auto net = testing::RandomQNetwork(5, false, Activation::kElu, Regularization::kBatchNorm, 51, stats.data(), 16);
  auto model = BuildQNetworkModel(*net);
  ASSERT_TRUE(model.ok());
  const std::string bytes = (*model)->Serialize();
  const std::string truncated = TempDir() + "/truncated.onnx";
  {
    std::ofstream out(truncated, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  const std::string empty = TempDir() + "/empty.onnx";
  { std::ofstream out(empty, std::ios::binary); }
  for (const std::string& f : {garbage, truncated, empty}) {
    auto agent = onnx_model::LoadOnnxAgent(f, env::EnvKind::kDcs);
    ASSERT_FALSE(agent.ok()) << f;
    EXPECT_EQ(agent.status().message().find('\n'), std::string::npos) << agent.status().message();
    ExpectOneLineError(RunCamrl("eval --env dcs --agent onnx --model '" + f + "'" + data), "eval", "not an ONNX model");
    ExpectOneLineError(RunCamrl("control --model '" + f + "' --video none.avi --out x.avi"), "control",
                       "not an ONNX model");
  }
  ExpectOneLineError(RunCamrl("eval --env dcs --agent onnx --model '" + TempDir() + "/missing.onnx'" + data), "eval",
                     "cannot open");

  // export: a checkpoint with no greedy policy, a missing one, an output that cannot be written.
  nn::LearnerState pose;
  pose.algorithm = "pose";
  pose.networks.push_back(nn::CaptureWeights(*net, "online"));
  const std::string pose_ckpt = TempDir() + "/pose.ckpt";
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(pose_ckpt, pose).ok());
  ExpectOneLineError(RunCamrl("export --checkpoint '" + pose_ckpt + "' --out '" + TempDir() + "/p.onnx'"), "export",
                     "no greedy policy");
  ExpectOneLineError(RunCamrl("export --checkpoint '" + TempDir() + "/none.ckpt' --out x.onnx"), "export",
                     "cannot open");
  const std::string ckpt = SaveCheckpoint(*net, "ddqn", "bad_out");
  ExpectOneLineError(RunCamrl("export --checkpoint '" + ckpt + "' --out '" + TempDir() + "/no/such/dir/m.onnx'"),
                     "export", "cannot write");
  ExpectOneLineError(RunCamrl("export --checkpoint '" + ckpt + "' --network target --out '" + TempDir() + "/t.onnx'"),
                     "export", "no 'target' network");
  // A drone (dcs) model is no camera agent.
  const std::string dcs_model = TempDir() + "/dcs.onnx";
  ASSERT_TRUE((*model)->WriteFile(dcs_model).ok());
  ExpectOneLineError(RunCamrl("control --model '" + dcs_model + "' --video none.avi --out x.avi"), "control", "dcs");
}

class RemoveTempDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(TempDir()); }
};
const ::testing::Environment* const kRemoveTempDir = ::testing::AddGlobalTestEnvironment(new RemoveTempDir);

}  // namespace
}  // namespace camrl::learner
