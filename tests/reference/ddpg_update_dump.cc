// camrl_ddpg_update_dump --config FILE --data DIR --out DIR [--updates N] [--seed N]:
// runs N updates of the learner that FILE's config builds (learner::LearnerCore, the very
// object the learner service trains) on batches of real simulator transitions and writes
// every input and every intermediate state to DIR, for tests/reference/update_crosscheck.py
// to replay in PyTorch. A diagnostic, not a test (it needs python3-torch to mean anything).
//
// DIR/manifest.json  tensors (role, kind, name, shape, offset) of one snapshot; the per-update
//                    critic loss and mean Q(s, a) the learner reported; the batch geometry
// DIR/snapshots.f32  N + 1 snapshots (before update 1, after each), each: for the online then
//                    the target network its parameters then its batch-norm statistics, then
//                    every optimizer's slots, all float32 in the manifest's order
// DIR/obs.u8, next_obs.u8, actions.f32, rewards.f32, terminals.u8   the N batches, in order
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/config.h"
#include "common/data/dataset.h"
#include "common/env/env.h"
#include "common/env/env_config.h"
#include "common/env/env_data.h"
#include "common/frame.h"
#include "learner/learner_core.h"

namespace {

using namespace camrl;

int Usage(const char* why) {
  if (why != nullptr) std::fprintf(stderr, "camrl_ddpg_update_dump: %s\n", why);
  std::fprintf(why ? stderr : stdout,
               "Usage: camrl_ddpg_update_dump --config FILE --data DIR --out DIR [--updates N (default 20)]\n"
               "                              [--seed N (default 1)]\n"
               "Runs N updates of the DDPG learner FILE's config builds on batches of 32 ccs-cont\n"
               "transitions of persons 01-10 (random unclipped actions, N(0, 0.6)) and writes the\n"
               "batches and the learner's state before and after every update to DIR, for\n"
               "tests/reference/update_crosscheck.py.\n");
  return why ? 2 : 0;
}

int Fail(const Status& s) {
  std::fprintf(stderr, "camrl_ddpg_update_dump: %s\n", s.ToString().c_str());
  return 1;
}

template <typename T>
bool WriteAll(const std::string& path, const std::vector<T>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  return static_cast<bool>(f);
}

// Appends the snapshot's floats to *out in the manifest's order and, unless `tensors` is
// null, describes each tensor there (role, kind, name, shape, offset, size).
void Flatten(const nn::LearnerState& s, nlohmann::json* tensors, std::vector<float>* out) {
  const std::size_t start = out->size();
  auto add = [&](const std::string& role, const char* kind, const std::string& name,
                 const std::vector<int>& shape, const std::vector<float>& data) {
    if (tensors != nullptr) {
      (*tensors).push_back({{"role", role}, {"kind", kind}, {"name", name}, {"shape", shape},
                            {"offset", out->size() - start}, {"size", data.size()}});
    }
    out->insert(out->end(), data.begin(), data.end());
  };
  for (const nn::NetworkWeights& w : s.networks) {
    for (const nn::TensorValue& t : w.params) add(w.role, "param", t.name, t.shape, t.data);
    for (const nn::TensorValue& t : w.buffers) add(w.role, "buffer", t.name, t.shape, t.data);
  }
  static const char* kOptimizers[] = {"actor", "critic", "actor_on_trunk"};
  for (std::size_t i = 0; i < s.optimizers.size(); ++i) {
    const nn::OptimizerState& o = s.optimizers[i];
    for (std::size_t k = 0; k < o.slots.size(); ++k) {
      add(i < 3 ? kOptimizers[i] : "optimizer" + std::to_string(i), "slot",
          o.kind + "/" + std::to_string(k), {static_cast<int>(o.slots[k].size())}, o.slots[k]);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, data_dir, out_dir;
  int updates = 20;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return Usage(nullptr);
    if (i + 1 >= argc) return Usage(("missing value after " + a).c_str());
    if (a == "--config") {
      config_path = argv[++i];
    } else if (a == "--data") {
      data_dir = argv[++i];
    } else if (a == "--out") {
      out_dir = argv[++i];
    } else if (a == "--updates") {
      updates = std::atoi(argv[++i]);
    } else if (a == "--seed") {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      return Usage(("unknown option " + a).c_str());
    }
  }
  if (config_path.empty() || data_dir.empty() || out_dir.empty()) {
    return Usage("--config, --data and --out are required");
  }
  if (updates < 1 || updates > 10000) return Usage("--updates is 1..10000");

  StatusOr<ExperimentConfig> config = config::LoadConfig(config_path);
  if (!config.ok()) return Fail(config.status());
  if (config->learner().algorithm() != "ddpg") {
    return Fail(InvalidArgumentError(config_path + ": learner.algorithm is '" +
                                     config->learner().algorithm() + "', not ddpg"));
  }
  StatusOr<env::EnvDataOptions> data_options = env::EnvDataOptionsFromConfig(*config);
  if (!data_options.ok()) return Fail(data_options.status());
  StatusOr<env::EnvOptions> env_options = env::EnvOptionsFromConfig(*config);
  if (!env_options.ok()) return Fail(env_options.status());
  StatusOr<data::Dataset> ds =
      data::LoadHpid(data_dir, data::DefaultTrainPersons(), env::LoadOptionsFor(*data_options));
  if (!ds.ok()) return Fail(ds.status());
  auto ed = env::PrepareEnvData(*ds, *data_options);
  if (!ed.ok()) return Fail(ed.status());
  auto e = env::MakeEnv(env::EnvKind::kCcsCont, *ed, *env_options);
  if (!e.ok()) return Fail(e.status());
  auto core = learner::LearnerCore::Create(*config);
  if (!core.ok()) return Fail(core.status());

  // A pool of 2,000 transitions (20 episodes), then uniform batches of 32 from it.
  const int kEpisodes = 20, kBatch = 32;
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.6f);
  std::vector<std::uint8_t> pool_obs, pool_next, pool_term;
  std::vector<float> pool_act, pool_rew;
  std::vector<std::uint8_t> frame(kFrameBytes);
  for (int ep = 0; ep < kEpisodes; ++ep) {
    (*e)->Reset(seed * 1000 + static_cast<std::uint64_t>(ep));
    (*e)->Observe(frame.data(), nullptr);
    for (bool done = false; !done;) {
      float a[3];
      for (float& v : a) v = std::clamp(noise(rng), -1.5f, 1.5f);
      pool_obs.insert(pool_obs.end(), frame.begin(), frame.end());
      const env::StepResult r = (*e)->Step(env::Action::Continuous(a[0], a[1], a[2]));
      (*e)->Observe(frame.data(), nullptr);
      pool_next.insert(pool_next.end(), frame.begin(), frame.end());
      pool_act.insert(pool_act.end(), a, a + 3);
      pool_rew.push_back(r.reward);
      pool_term.push_back(r.done ? 1 : 0);
      done = r.done;
    }
  }
  const std::size_t pool = pool_rew.size();

  std::vector<std::uint8_t> all_obs, all_next, all_term;
  std::vector<float> all_act, all_rew, snapshots;
  nlohmann::json tensors = nlohmann::json::array(), stats = nlohmann::json::array();
  Flatten((*core)->Snapshot(), &tensors, &snapshots);
  const std::size_t per_snapshot = snapshots.size();
  std::uniform_int_distribution<std::size_t> pick(0, pool - 1);
  for (int u = 0; u < updates; ++u) {
    transport::SampleBatch b;
    b.Resize(kBatch, 3);
    for (int i = 0; i < kBatch; ++i) {
      const std::size_t j = pick(rng);
      std::copy_n(&pool_obs[j * kFrameBytes], kFrameBytes, &b.obs[i * kFrameBytes]);
      std::copy_n(&pool_next[j * kFrameBytes], kFrameBytes, &b.next_obs[i * kFrameBytes]);
      std::copy_n(&pool_act[j * 3], 3, &b.continuous_actions[i * 3]);
      b.rewards[i] = pool_rew[j];
      b.terminals[i] = pool_term[j];
    }
    StatusOr<learner::UpdateStats> s = (*core)->Update(b);
    if (!s.ok()) return Fail(s.status());
    stats.push_back({{"critic_loss", s->loss}, {"mean_q", s->mean_q}});
    all_obs.insert(all_obs.end(), b.obs.begin(), b.obs.end());
    all_next.insert(all_next.end(), b.next_obs.begin(), b.next_obs.end());
    all_act.insert(all_act.end(), b.continuous_actions.begin(), b.continuous_actions.end());
    all_rew.insert(all_rew.end(), b.rewards.begin(), b.rewards.end());
    all_term.insert(all_term.end(), b.terminals.begin(), b.terminals.end());
    Flatten((*core)->Snapshot(), nullptr, &snapshots);
    if (snapshots.size() != per_snapshot * static_cast<std::size_t>(u + 2)) {
      return Fail(InternalError("the snapshot changed size"));
    }
  }

  const ExperimentConfig& c = *config;
  nlohmann::json manifest = {
      {"config", config_path},
      {"updates", updates},
      {"batch", kBatch},
      {"frame", {kFrameSide, kFrameSide, kFrameChannels}},
      {"gamma", c.learner().gamma()},
      {"tau", c.learner().tau()},
      {"actor_lr", c.learner().lr()},
      {"critic_lr", c.learner().critic_lr()},
      {"activation", c.learner().activation()},
      {"actor_trains_trunk", c.learner().actor_trains_trunk()},
      {"critic_steps_first", c.learner().critic_steps_first()},
      {"critic_half_mse", c.learner().critic_half_mse()},
      {"optimizer", c.learner().optimizer()},
      {"regularisation", c.learner().regularisation()},
      {"td3", c.learner().td3()},
      {"actor_preact_penalty", c.learner().actor_preact_penalty()},
      {"actor_warmup_updates", c.learner().actor_warmup_updates()},
      {"augment", c.learner().augment()},
      {"floats_per_snapshot", per_snapshot},
      {"tensors", tensors},
      {"stats", stats}};
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::ofstream(out_dir + "/manifest.json") << manifest.dump(1) << "\n";
  if (ec || !WriteAll(out_dir + "/snapshots.f32", snapshots) || !WriteAll(out_dir + "/obs.u8", all_obs) ||
      !WriteAll(out_dir + "/next_obs.u8", all_next) || !WriteAll(out_dir + "/actions.f32", all_act) ||
      !WriteAll(out_dir + "/rewards.f32", all_rew) || !WriteAll(out_dir + "/terminals.u8", all_term)) {
    return Fail(InternalError("cannot write under " + out_dir));
  }
  std::printf("%d updates of %s written to %s (%zu floats per snapshot)\n", updates,
              config_path.c_str(), out_dir.c_str(), per_snapshot);
  return 0;
}
