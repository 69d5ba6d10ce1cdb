// camrl_initial_actor_probe --data DIR [--seeds N] [--states N]: the untrained DDPG actor's
// commands on CCS-cont start states of the train split, per learner seed, as the learner
// builds it (authors'-code settings: ReLU, batch norm, N(0, 0.001) last layers). A
// diagnostic for docs/notes/results-history.md ("When the zoom pins"), not a test.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/env/env.h"
#include "common/frame.h"
#include "common/nn/network.h"
#include "tests/probe_env.h"

namespace {

int Usage(const char* why) {
  if (why != nullptr) std::fprintf(stderr, "camrl_initial_actor_probe: %s\n", why);
  std::fprintf(why ? stderr : stdout,
               "Usage: camrl_initial_actor_probe --data DIR [--seeds N (default 6)] [--states N (default 200)]\n"
               "Prints, for learner seeds 1..N, the mean and range of the untrained actor's (dx, dy, dz)\n"
               "over the start states Reset(1000 + i), i < states, of persons 01-10 on ccs-cont.\n");
  return why ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace camrl;
  std::string dir;
  int seeds = 6, states = 200;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return Usage(nullptr);
    if (i + 1 >= argc) return Usage(("missing value after " + a).c_str());
    if (a == "--data") {
      dir = argv[++i];
    } else if (a == "--seeds") {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--states") {
      states = std::atoi(argv[++i]);
    } else {
      return Usage(("unknown option " + a).c_str());
    }
  }
  if (dir.empty()) return Usage("--data is required");
  if (seeds < 1 || seeds > 1000 || states < 1 || states > 10000) return Usage("--seeds 1..1000, --states 1..10000");
  auto e = probe::TrainSplitEnv(dir, env::EnvKind::kCcsCont);
  if (!e.ok()) return std::fprintf(stderr, "%s\n", e.status().ToString().c_str()), 1;
  std::vector<std::uint8_t> frames(static_cast<std::size_t>(states) * kFrameBytes);
  for (int i = 0; i < states; ++i) {
    (*e)->Reset(1000 + static_cast<std::uint64_t>(i));
    (*e)->Observe(&frames[static_cast<std::size_t>(i) * kFrameBytes], nullptr);
  }
  for (int seed = 1; seed <= seeds; ++seed) {
    nn::ActorCriticOptions o;
    o.trunk.activation = nn::Activation::kRelu;
    nn::ActorCritic ac(o, static_cast<std::uint64_t>(seed));
    std::vector<float> a(static_cast<std::size_t>(states) * 3);
    ac.Act(nn::Observations::Frames(frames.data(), states), a.data());
    double mean[3] = {0, 0, 0}, lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (int i = 0; i < states; ++i) {
      for (int d = 0; d < 3; ++d) {
        const double v = a[static_cast<std::size_t>(i) * 3 + d];
        mean[d] += v / states;
        lo[d] = v < lo[d] ? v : lo[d];
        hi[d] = v > hi[d] ? v : hi[d];
      }
    }
    std::printf("seed %d: mean (dx, dy, dz) = (%+.3f, %+.3f, %+.3f); dz in [%+.3f, %+.3f]\n", seed, mean[0],
                mean[1], mean[2], lo[2], hi[2]);
  }
  return 0;
}
