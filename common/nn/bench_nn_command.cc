// `camrl bench nn`: updates and inferences per second of the NN engine on this machine,
// beside the FLOP roof of the same update (only the convolution GEMMs, timed with plain
// Eigen at the shapes the engine uses), so the figure has a comparison.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "common/cli/commands.h"
#include "common/frame.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/layers.h"

namespace camrl::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Runs fn repeatedly for at least `seconds` (after one warm-up call); returns calls/s.
double Rate(double seconds, const std::function<void()>& fn) {
  fn();
  int calls = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  do {
    fn();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return calls / elapsed;
}

// The GEMMs of one DDQN update at batch 32: three forward passes (s train, s' online,
// s' target), the weight gradients of all three convolutions, and the input gradients
// of conv2 and conv3 -- one sample's shapes at a time, as the engine runs them.
double GemmRoofUpdatesPerSecond(double seconds) {
  struct Shape { int cout, patch, pix; bool dx; };
  const Shape shapes[] = {{16, 75, 900, false}, {32, 144, 169, true}, {64, 288, 16, true}};
  std::vector<nn::Matrix> w, cols, y, dcols;
  for (const Shape& s : shapes) {
    w.push_back(nn::Matrix::Random(s.cout, s.patch));
    cols.push_back(nn::Matrix::Random(s.patch, s.pix));
    y.push_back(nn::Matrix::Zero(s.cout, s.pix));
    dcols.push_back(nn::Matrix::Zero(s.patch, s.pix));
  }
  return Rate(seconds, [&] {
    for (int l = 0; l < 3; ++l)
      for (int b = 0; b < 32; ++b) {
        for (int pass = 0; pass < 3; ++pass) y[l].noalias() = w[l] * cols[l];
        w[l].noalias() += 1e-9f * y[l] * cols[l].transpose();
        if (shapes[l].dx) dcols[l].noalias() = w[l].transpose() * y[l];
      }
  });
}

std::vector<std::uint8_t> RandomFrames(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

struct Options {
  int threads = 1;
  bool json = false;
  double seconds = 2.0;
};

Status Run(const Options& o) {
  if (o.threads != 1)
    return InvalidArgumentError("--threads: only 1 is supported (the engine is single-threaded; "
                                "run several learners or actors for more cores)");
  const int batch = 32;
  const auto obs = RandomFrames(batch, 1), next = RandomFrames(batch, 2);
  std::vector<std::int32_t> actions(batch);
  std::vector<float> rewards(batch), discounts(batch, 0.95f), cont(batch * 3);
  std::mt19937 rng(3);
  for (int i = 0; i < batch; ++i) {
    actions[i] = int(rng() % 7);
    rewards[i] = float(rng() % 1000) / 1000.f;
    for (int d = 0; d < 3; ++d) cont[i * 3 + d] = float(rng() % 2000) / 1000.f - 1.f;
  }

  nn::DdqnOptions dq;
  dq.network.outputs = 7;
  nn::DdqnLearner ddqn(dq);
  nn::DdqnBatch db{obs.data(), actions.data(), rewards.data(), next.data(), discounts.data(),
                   batch};
  const double ddqn_rate = Rate(o.seconds, [&] { ddqn.Update(db); });

  nn::DdpgLearner ddpg{nn::DdpgOptions{}};
  nn::DdpgBatch pb{obs.data(), cont.data(), rewards.data(), next.data(), discounts.data(),
                   batch};
  const double ddpg_rate = Rate(o.seconds, [&] { ddpg.Update(pb); });

  std::vector<float> q(batch * 7);
  nn::QNetwork& net = ddqn.online();
  const double infer1 =
      Rate(o.seconds, [&] { net.Predict(nn::Observations::Frames(obs.data(), 1), q.data()); });
  const double infer32 = batch * Rate(o.seconds, [&] {
    net.Predict(nn::Observations::Frames(obs.data(), batch), q.data());
  });
  const double roof = GemmRoofUpdatesPerSecond(o.seconds);

  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_mb = ru.ru_maxrss / 1024.0;

  std::printf("camrl bench nn (1 thread, batch %d, Q net with 7 actions)\n", batch);
  std::printf("  DDQN updates/s        %8.1f   (conv-GEMM roof of the same update: %.1f/s, %.0f%%)\n",
              ddqn_rate, roof, 100.0 * ddqn_rate / roof);
  std::printf("  DDPG updates/s        %8.1f\n", ddpg_rate);
  std::printf("  inference/s batch 1   %8.0f\n", infer1);
  std::printf("  inference/s batch 32  %8.0f\n", infer32);
  std::printf("  peak RSS              %8.1f MB\n", rss_mb);
  std::printf("  PyTorch 1.13 on this machine, 1 thread: 28 DDQN/s, 10-13 DDPG/s, 3,400 inf/s\n");
  if (o.json)
    std::printf("{\"ddqn_updates_per_s\": %.2f, \"ddpg_updates_per_s\": %.2f, "
                "\"infer1_per_s\": %.1f, \"infer32_per_s\": %.1f, \"peak_rss_mb\": %.1f, "
                "\"gemm_roof_ddqn_updates_per_s\": %.2f, \"threads\": %d}\n",
                ddqn_rate, ddpg_rate, infer1, infer32, rss_mb, roof, o.threads);
  return Status::Ok();
}

}  // namespace

void AddBenchNnCommand(CLI::App& app) {
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "nn", "NN engine speed: DDQN/DDPG updates/s (batch 32), inferences/s (batch 1, 32)");
  cmd->add_option("--threads", opts->threads, "worker threads (1)")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", opts->json, "also print one JSON line (last line of stdout)");
  cmd->add_option("--seconds", opts->seconds, "time per measurement (2.0)")
      ->check(CLI::Range(0.05, 600.0));
  cmd->callback([opts] { ExitOnError("bench nn", Run(*opts)); });
}

}  // namespace camrl::cli
