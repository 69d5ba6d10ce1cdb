// camrl_pin_probe --checkpoint FILE --data DIR [--episodes N]: what holds a DDPG agent's
// zoom at a clamp. It plays the greedy actor of a ccs-cont learner checkpoint on the
// evaluation's first N train-split episodes and, at the state after the last step, asks
// three things of each episode:
//   - the actor: its zoom command a_z and the pre-tanh value atanh(a_z) (|a_z| near 1 is a
//     saturated tanh, whose gradient 1 - a_z^2 is near 0);
//   - the critic: Q(s, a) with a_z swept over [-1, 1] and the other two commands kept, and
//     the slope dQ/da_z at the actor's own command (central difference, +-0.02);
//   - the simulator: the error after one step with that sweep, which says which a_z the
//     critic ought to prefer.
// It prints these for the episodes that end at the zoom-in clamp (z = 64) and for the rest.
// With --replay RUN/replay.snapshot (and the run's --chunk-length) it also draws 20,000
// transitions from the run's final replay and reports the zoom commands stored there: how
// many are at or above 0.05, the least that moves the zoom off the clamp.
// A diagnostic for docs/notes/results-history.md ("What holds the pin"), not a test.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/env/env.h"
#include "common/env/evaluate.h"
#include "common/frame.h"
#include "common/nn/network.h"
#include "learner/network_agents.h"
#include "replay/replay_table.h"
#include "tests/probe_env.h"

namespace {

using namespace camrl;

constexpr int kSweep = 9;  // a_z = -1, -0.75, ..., +1
float SweepValue(int k) { return -1.f + 0.25f * static_cast<float>(k); }

struct Group {
  int n = 0;
  double a_z = 0, pre_tanh = 0, saturated = 0, slope = 0;
  double q_gain[kSweep] = {};    // Q(a_z = sweep) - Q(actor's a)
  double err_gain[kSweep] = {};  // error(actor's a) - error(a_z = sweep): > 0 is better
  double critic_prefers_out = 0; // argmax over the sweep is above the actor's a_z + 0.1
  double env_prefers_out = 0;    // the same for the simulator's error

  void Print(const char* label) const {
    if (n == 0) {
      std::printf("%s: no episodes\n", label);
      return;
    }
    std::printf("%s: %d episodes\n", label, n);
    std::printf("  actor: mean a_z %+.3f, mean atanh(a_z) %+.2f, |a_z| > 0.95 in %.0f%%\n", a_z / n,
                pre_tanh / n, 100 * saturated / n);
    std::printf("  critic: mean dQ/da_z at the actor's command %+.4f; sweep's best a_z above the actor's in %.0f%%\n",
                slope / n, 100 * critic_prefers_out / n);
    std::printf("  simulator: the sweep's best a_z (lowest error after the step) above the actor's in %.0f%%\n",
                100 * env_prefers_out / n);
    std::printf("  %-8s %14s %22s\n", "a_z", "Q - Q(actor)", "error(actor) - error");
    for (int k = 0; k < kSweep; ++k) {
      std::printf("  %+-8.2f %+14.4f %+22.5f\n", SweepValue(k), q_gain[k] / n, err_gain[k] / n);
    }
  }
};

// The zoom commands in a run's final replay (capacity 10,000, as every DDPG row), from
// 20,000 uniform draws with replacement.
int PrintReplayZoom(const std::string& path, int chunk_length) {
  replay::ReplayTableOptions o;
  o.max_chunk_steps = chunk_length;
  o.action_dim = 3;
  auto table = replay::ReplayTable::Create(o);
  if (!table.ok()) return std::fprintf(stderr, "%s\n", table.status().ToString().c_str()), 1;
  const Status restored = (*table)->RestoreSnapshot(path);
  if (!restored.ok()) return std::fprintf(stderr, "%s\n", restored.ToString().c_str()), 1;
  constexpr int kDraws = 20000, kBatch = 500;
  transport::SampleBatch batch;
  std::vector<float> a_z;
  for (int d = 0; d < kDraws; d += kBatch) {
    const Status s = (*table)->Sample(kBatch, &batch);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
    for (int i = 0; i < kBatch; ++i) a_z.push_back(batch.continuous_actions[static_cast<std::size_t>(3 * i + 2)]);
  }
  std::sort(a_z.begin(), a_z.end());
  const double moves_out =
      static_cast<double>(a_z.end() - std::lower_bound(a_z.begin(), a_z.end(), 0.05f)) / a_z.size();
  auto q = [&](double p) { return a_z[static_cast<std::size_t>(p * (a_z.size() - 1))]; };
  std::printf("replay %s: %llu transitions; stored a_z: 5%% %+.3f, median %+.3f, 95%% %+.3f; a_z >= 0.05 in %.2f%%\n",
              path.c_str(), static_cast<unsigned long long>((*table)->size()), q(0.05), q(0.5), q(0.95),
              100 * moves_out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint_path, dir, replay_path;
  int episodes = 200, chunk_length = 0;
  CLI::App app{
      "camrl_pin_probe: plays the greedy DDPG actor of a ccs-cont checkpoint on the evaluation's first\n"
      "episodes of persons 01-10 and reports, at each final state, the actor's zoom command, the critic's\n"
      "Q along a zoom sweep and the simulator's error after one step of that sweep, for the episodes that\n"
      "end at z = 64 and for the rest; with --replay, also the zoom commands of 20,000 transitions drawn\n"
      "from the run's replay"};
  app.add_option("--checkpoint", checkpoint_path, "a ccs-cont learner checkpoint: best.ckpt or ckpt-<step>.pb")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--data", dir, "the HPID directory (persons 01-10 are used)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--episodes", episodes, "evaluation episodes to play")->check(CLI::Range(1, 100000));
  CLI::Option* replay = app.add_option("--replay", replay_path, "the run's replay.snapshot")->check(CLI::ExistingFile);
  app.add_option("--chunk-length", chunk_length, "the run's replay.chunk_length (1 in lock-step, else 10)")
      ->check(CLI::Range(1, 1000))
      ->needs(replay);
  replay->needs(app.get_option("--chunk-length"));
  CLI11_PARSE(app, argc, argv);

  auto net = learner::LoadDdpgNetwork(checkpoint_path, env::EnvKind::kCcsCont);
  if (!net.ok()) return std::fprintf(stderr, "%s\n", net.status().ToString().c_str()), 1;

  auto e = probe::TrainSplitEnv(dir, env::EnvKind::kCcsCont);
  if (!e.ok()) return std::fprintf(stderr, "%s\n", e.status().ToString().c_str()), 1;
  env::Env& sim = **e;

  std::printf("camrl_pin_probe: %s (the network its evaluation used), %d train-split episodes\n",
              checkpoint_path.c_str(), episodes);
  Group pinned, free;
  std::vector<std::uint8_t> frame(kFrameBytes);
  float a[3];
  for (int ep = 0; ep < episodes; ++ep) {
    sim.Reset(env::EvalEpisodeSeed(env::kDefaultEvalSeed, ep));
    for (int t = 0; t < sim.episode_length(); ++t) {
      sim.Observe(frame.data(), nullptr);
      (*net)->Act(nn::Observations::Frames(frame.data(), 1), a);
      sim.Step(env::Action::Continuous(a[0], a[1], a[2]));
    }
    // The final state: what the actor would do next, and what the critic and the simulator
    // say of the alternatives.
    sim.Observe(frame.data(), nullptr);
    (*net)->Act(nn::Observations::Frames(frame.data(), 1), a);
    std::vector<float> actions(3 * (kSweep + 3));
    auto put = [&](int row, float az) {
      actions[3 * row] = a[0];
      actions[3 * row + 1] = a[1];
      actions[3 * row + 2] = az;
    };
    put(0, a[2]);
    put(1, std::min(1.f, a[2] + 0.02f));
    put(2, std::max(-1.f, a[2] - 0.02f));
    for (int k = 0; k < kSweep; ++k) put(3 + k, SweepValue(k));
    std::vector<std::uint8_t> frames(static_cast<std::size_t>(kSweep + 3) * kFrameBytes);
    for (int r = 0; r < kSweep + 3; ++r) std::copy(frame.begin(), frame.end(), frames.begin() + r * kFrameBytes);
    std::vector<float> q(kSweep + 3);
    (*net)->CriticValues(nn::Observations::Frames(frames.data(), kSweep + 3), actions.data(), q.data());

    auto error_after = [&](float az) {
      const env::Action act = env::Action::Continuous(a[0], a[1], az);
      return env::StateError(env::EnvKind::kCcsCont, env::NextState(env::EnvKind::kCcsCont, sim.state(), act));
    };
    const float own_error = error_after(a[2]);
    Group& g = sim.state().z == env::kCcsMinZoom ? pinned : free;
    ++g.n;
    g.a_z += a[2];
    g.pre_tanh += std::atanh(std::max(-0.999999f, std::min(0.999999f, a[2])));
    g.saturated += std::fabs(a[2]) > 0.95f;
    g.slope += (q[1] - q[2]) / (actions[5] - actions[8]);
    int best_q = 0, best_e = 0;
    float best_err = 1e9f;
    for (int k = 0; k < kSweep; ++k) {
      g.q_gain[k] += q[3 + k] - q[0];
      const float err = error_after(SweepValue(k));
      g.err_gain[k] += own_error - err;
      if (q[3 + k] > q[3 + best_q]) best_q = k;
      if (err < best_err) best_err = err, best_e = k;
    }
    g.critic_prefers_out += SweepValue(best_q) > a[2] + 0.1f;
    g.env_prefers_out += SweepValue(best_e) > a[2] + 0.1f;
  }
  pinned.Print("final z = 64 (the zoom-in clamp)");
  free.Print("final z > 64");
  return replay_path.empty() ? 0 : PrintReplayZoom(replay_path, chunk_length);
}
