// `camrl bench nn`: updates and inferences per second of the NN engine on this machine,
// beside the FLOP roof of the same update (only the convolution GEMMs, timed with plain
// Eigen at the shapes the engine uses), so the figure has a comparison.
#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/frame.h"
#include "common/nn/augment.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/kernels.h"
#include "common/nn/layers.h"

namespace camrl::cli {
namespace {

using Clock = std::chrono::steady_clock;

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Calls per wall-clock second and per second of CPU this thread actually got: on a shared
// machine (other processes on the same cores) the second is what the code achieves, the
// first what this run saw.
struct Rates {
  double wall = 0, cpu = 0;
  Rates operator*(double k) const { return {wall * k, cpu * k}; }
};

// Runs fn repeatedly for at least `seconds` of CPU (after one warm-up call).
Rates Rate(double seconds, const std::function<void()>& fn) {
  fn();
  int calls = 0;
  const auto start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  double cpu = 0;
  do {
    fn();
    ++calls;
    cpu = ThreadCpuSeconds() - cpu_start;
  } while (cpu < seconds);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  return {calls / wall, calls / cpu};
}

// The GEMMs of one DDQN update at batch 32: three forward passes (s train, s' online,
// s' target), the weight gradients of all three convolutions, and the input gradients
// of conv2 and conv3 -- one sample's shapes at a time, as the engine runs them.
// (Single-threaded, whatever --threads says.)
Rates GemmRoofUpdatesPerSecond(double seconds) {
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
        const Shape& s = shapes[l];
        for (int pass = 0; pass < 3; ++pass)
          nn::kernels::Gemm(false, false, s.cout, s.pix, s.patch, 1.f, w[l].data(), s.cout,
                            cols[l].data(), s.patch, 0.f, y[l].data(), s.cout);
        nn::kernels::Gemm(false, true, s.cout, s.patch, s.pix, 1e-9f, y[l].data(), s.cout,
                          cols[l].data(), s.patch, 1.f, w[l].data(), s.cout);
        if (s.dx)
          nn::kernels::Gemm(true, false, s.patch, s.pix, s.cout, 1.f, w[l].data(), s.cout,
                            y[l].data(), s.cout, 0.f, dcols[l].data(), s.patch);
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
  std::vector<int> threads = {1};  // the full table at the first; DDQN and DDPG at each
  bool json = false;
  double seconds = 2.0;
};

// Updates per wall second of the plain DDQN and DDPG updates with `threads` threads.
struct Scaling {
  int threads = 1;
  double ddqn = 0, ddpg = 0;
};

Status Run(const Options& opts) {
  struct {
    int threads;
    double seconds;
  } o{opts.threads.front(), opts.seconds};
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
  dq.network.trunk.threads = o.threads;
  nn::DdqnLearner ddqn(dq);
  nn::DdqnBatch db{obs.data(), actions.data(), rewards.data(), next.data(), discounts.data(),
                   batch};
  // Ten measurements of about o.seconds of CPU each: progress counts them.
  ProgressOptions progress;
  progress.unit = "parts";
  ProgressBar bar("bench nn", 10, progress);
  bar.Update(0, "DDQN updates");
  const Rates ddqn_rate = Rate(o.seconds, [&] { ddqn.Update(db); });
  bar.Update(1, "DDQN dueling");

  // Improvements beyond the paper, each beside the plain DDQN figure above: the dueling
  // head, and the learner's random-shift augmentation of s and s' (pad 4) + the update.
  nn::DdqnOptions duel = dq;
  duel.network.dueling = true;
  nn::DdqnLearner ddqn_dueling(duel);
  const Rates dueling_rate = Rate(o.seconds, [&] { ddqn_dueling.Update(db); });
  std::vector<std::uint8_t> aug_obs(obs.size()), aug_next(next.size());
  std::int64_t aug_step = 0;
  auto shift_batch = [&] {
    nn::Rng r(nn::AugmentSeed(1, aug_step++));
    nn::RandomShiftFrames(obs.data(), batch, 4, &r, aug_obs.data());
    nn::RandomShiftFrames(next.data(), batch, 4, &r, aug_next.data());
  };
  nn::DdqnLearner ddqn_aug(dq);
  nn::DdqnBatch ab{aug_obs.data(), actions.data(), rewards.data(), aug_next.data(),
                   discounts.data(), batch};
  bar.Update(2, "DDQN + shift augment");
  const Rates augment_rate = Rate(o.seconds, [&] {
    shift_batch();
    ddqn_aug.Update(ab);
  });
  bar.Update(3, "shift alone");
  const Rates shift_rate = Rate(o.seconds / 4, shift_batch);

  nn::DdpgOptions dp;
  dp.network.trunk.threads = o.threads;
  nn::DdpgLearner ddpg(dp);
  nn::DdpgBatch pb{obs.data(), cont.data(), rewards.data(), next.data(), discounts.data(),
                   batch};
  bar.Update(4, "DDPG updates");
  const Rates ddpg_rate = Rate(o.seconds, [&] { ddpg.Update(pb); });
  // The authors'-code update, in two steps: the actor also trains the trunk (a policy
  // gradient back through the conv blocks); then keras-rl's order on top (the critic steps
  // first, and a second training-mode trunk pass feeds the policy gradient).
  nn::DdpgOptions trunk_opts = dp;
  trunk_opts.actor_trains_trunk = true;
  nn::DdpgLearner ddpg_trunk(trunk_opts);
  bar.Update(5, "DDPG updates, actor trains trunk");
  const Rates trunk_rate = Rate(o.seconds, [&] { ddpg_trunk.Update(pb); });
  nn::DdpgOptions keras = trunk_opts;
  keras.critic_steps_first = true;
  nn::DdpgLearner ddpg_keras(keras);
  bar.Update(6, "DDPG updates, + critic steps first");
  const Rates keras_rate = Rate(o.seconds, [&] { ddpg_keras.Update(pb); });

  std::vector<float> q(batch * 7);
  nn::QNetwork& net = ddqn.online();
  bar.Update(7, "inferences, batch 1");
  const Rates infer1 =
      Rate(o.seconds, [&] { net.Predict(nn::Observations::Frames(obs.data(), 1), q.data()); });
  bar.Update(8, "inferences, batch 32");
  const Rates infer32 = Rate(o.seconds, [&] {
    net.Predict(nn::Observations::Frames(obs.data(), batch), q.data());
  }) * batch;
  bar.Update(9, "GEMM roof");
  const Rates roof = GemmRoofUpdatesPerSecond(o.seconds);
  bar.set_done(10);
  bar.Finish();

  // The plain DDQN and DDPG updates at every thread count of the list, timed by the wall
  // clock (the calling thread's CPU time does not count the workers'), in three rounds that
  // take the counts in turn, so a load that comes and goes meets all of them alike; the
  // median round counts.
  std::vector<Scaling> scaling;
  if (opts.threads.size() > 1) {
    std::vector<std::unique_ptr<nn::DdqnLearner>> dq_by;
    std::vector<std::unique_ptr<nn::DdpgLearner>> dp_by;
    for (int t : opts.threads) {
      nn::DdqnOptions dqt = dq;
      dqt.network.trunk.threads = t;
      dq_by.push_back(std::make_unique<nn::DdqnLearner>(dqt));
      nn::DdpgOptions dpt = dp;
      dpt.network.trunk.threads = t;
      dp_by.push_back(std::make_unique<nn::DdpgLearner>(dpt));
    }
    const int rounds = 3;
    std::vector<std::vector<double>> dq_rates(opts.threads.size()), dp_rates(opts.threads.size());
    ProgressBar sbar("bench nn threads", rounds * int(opts.threads.size()), progress);
    for (int r = 0; r < rounds; ++r)
      for (std::size_t i = 0; i < opts.threads.size(); ++i) {
        sbar.Update(r * int(opts.threads.size()) + int(i),
                    std::to_string(opts.threads[i]) + " thread(s)");
        nn::DdqnLearner& a = *dq_by[i];
        nn::DdpgLearner& b = *dp_by[i];
        dq_rates[i].push_back(Rate(o.seconds / 2, [&] { a.Update(db); }).wall);
        dp_rates[i].push_back(Rate(o.seconds / 2, [&] { b.Update(pb); }).wall);
      }
    sbar.set_done(rounds * int(opts.threads.size()));
    sbar.Finish();
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    for (std::size_t i = 0; i < opts.threads.size(); ++i)
      scaling.push_back({opts.threads[i], median(dq_rates[i]), median(dp_rates[i])});
  }
  double load = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }

  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_mb = ru.ru_maxrss / 1024.0;

  std::printf("camrl bench nn: %d thread(s), batch %d, Q net 7 actions, %s kernels (load average %.2f)\n",
              o.threads, batch, nn::kernels::Active().isa, load);
  std::printf("                          per wall s   per CPU s%s\n",
              o.threads > 1 ? " (of the calling thread only)" : "");
  std::printf("  DDQN updates            %10.1f  %10.1f\n", ddqn_rate.wall, ddqn_rate.cpu);
  std::printf("  DDQN dueling updates    %10.1f  %10.1f   (%+.1f%% vs DDQN per CPU s)\n",
              dueling_rate.wall, dueling_rate.cpu, 100.0 * (dueling_rate.cpu / ddqn_rate.cpu - 1));
  std::printf("  DDQN + shift augment    %10.1f  %10.1f   (%+.1f%% vs DDQN per CPU s)\n",
              augment_rate.wall, augment_rate.cpu, 100.0 * (augment_rate.cpu / ddqn_rate.cpu - 1));
  std::printf("  shift of s + s' alone   %10.0f  %10.0f   batches/s\n", shift_rate.wall,
              shift_rate.cpu);
  std::printf("  DDPG updates            %10.1f  %10.1f\n", ddpg_rate.wall, ddpg_rate.cpu);
  std::printf("  DDPG, actor trains trunk%10.1f  %10.1f   (%+.1f%% vs DDPG per CPU s)\n",
              trunk_rate.wall, trunk_rate.cpu, 100.0 * (trunk_rate.cpu / ddpg_rate.cpu - 1));
  std::printf("   + critic steps first   %10.1f  %10.1f   (%+.1f%% vs DDPG per CPU s; the "
              "authors' update)\n",
              keras_rate.wall, keras_rate.cpu, 100.0 * (keras_rate.cpu / ddpg_rate.cpu - 1));
  std::printf("  inferences, batch 1     %10.0f  %10.0f\n", infer1.wall, infer1.cpu);
  std::printf("  inferences, batch 32    %10.0f  %10.0f\n", infer32.wall, infer32.cpu);
  std::printf("  baseline: conv GEMMs alone of one DDQN update (the kernels' GEMM, same shapes)\n");
  std::printf("  DDQN GEMM roof          %10.1f  %10.1f   (engine reaches %.0f%% of it)\n",
              roof.wall, roof.cpu, 100.0 * ddqn_rate.cpu / roof.cpu);
  std::printf("  PyTorch 1.13, 1 thread, this machine: 28 DDQN/s, 10-13 DDPG/s, 3,400 inf/s\n");
  std::printf("  peak RSS %.1f MB\n", rss_mb);
  if (!scaling.empty()) {
    std::printf("  threads scaling (updates per wall s; speed-up against %d thread%s)\n",
                scaling[0].threads, scaling[0].threads == 1 ? "" : "s");
    for (const Scaling& sc : scaling)
      std::printf("  %3d thread%s  DDQN %7.1f (%.2fx)   DDPG %7.1f (%.2fx)\n", sc.threads,
                  sc.threads == 1 ? " " : "s", sc.ddqn, sc.ddqn / scaling[0].ddqn, sc.ddpg,
                  sc.ddpg / scaling[0].ddpg);
  }
  if (opts.json) {
    std::string scaling_json = "[";
    if (scaling.empty()) scaling.push_back({o.threads, ddqn_rate.wall, ddpg_rate.wall});
    for (const Scaling& sc : scaling) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "%s{\"threads\": %d, \"ddqn_updates_per_s\": %.2f, \"ddpg_updates_per_s\": %.2f, "
                    "\"ddqn_speedup\": %.3f, \"ddpg_speedup\": %.3f}",
                    scaling_json.size() > 1 ? ", " : "", sc.threads, sc.ddqn, sc.ddpg,
                    sc.ddqn / scaling[0].ddqn, sc.ddpg / scaling[0].ddpg);
      scaling_json += buf;
    }
    scaling_json += "]";
    std::printf("{\"ddqn_updates_per_s\": %.2f, \"ddpg_updates_per_s\": %.2f, "
                "\"infer1_per_s\": %.1f, \"infer32_per_s\": %.1f, \"peak_rss_mb\": %.1f, "
                "\"ddqn_updates_per_cpu_s\": %.2f, \"ddpg_updates_per_cpu_s\": %.2f, "
                "\"infer1_per_cpu_s\": %.1f, \"infer32_per_cpu_s\": %.1f, "
                "\"gemm_roof_ddqn_updates_per_cpu_s\": %.2f, \"load_average\": %.2f, "
                "\"ddqn_dueling_updates_per_cpu_s\": %.2f, "
                "\"ddqn_augment_updates_per_cpu_s\": %.2f, \"shift_batches_per_cpu_s\": %.0f, "
                "\"ddpg_actor_trunk_updates_per_cpu_s\": %.2f, "
                "\"ddpg_authors_updates_per_cpu_s\": %.2f, \"threads\": %d, \"isa\": \"%s\", "
                "\"scaling\": %s}\n",
                ddqn_rate.wall, ddpg_rate.wall, infer1.wall, infer32.wall, rss_mb, ddqn_rate.cpu,
                ddpg_rate.cpu, infer1.cpu, infer32.cpu, roof.cpu, load, dueling_rate.cpu,
                augment_rate.cpu, shift_rate.cpu, trunk_rate.cpu, keras_rate.cpu, o.threads,
                nn::kernels::Active().isa,
                scaling_json.c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddBenchNnCommand(CLI::App& app) {
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "nn", "NN engine speed: DDQN/DDPG updates/s (batch 32), inferences/s (batch 1, 32)");
  cmd->add_option("--threads", opts->threads,
                  "threads of the update, or a list such as 1,2,4: the full table at the first "
                  "count, then DDQN and DDPG updates/s and the speed-up at each (1)")
      ->delimiter(',')
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--json", opts->json, "also print one JSON line (last line of stdout)");
  cmd->add_option("--seconds", opts->seconds, "CPU seconds per measurement (2.0)")
      ->check(CLI::Range(0.05, 600.0));
  cmd->callback([opts] {
    if (opts->threads.empty()) opts->threads = {1};
    ExitOnError("bench nn", Run(*opts));
  });
}

}  // namespace camrl::cli
