#include "actor/actor.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <deque>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "actor/chunk_builder.h"
#include "actor/exploration.h"
#include "actor/policy.h"
#include "common/config/trunk_options.h"
#include "common/env/env_config.h"
#include "common/env/vec_env.h"
#include "common/frame.h"
#include "common/messages/stats_schema.h"

namespace camrl::actor {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Means over the last kWindow finished episodes.
class EpisodeWindow {
 public:
  void Add(double final_error, double reward) {
    items_.emplace_back(final_error, reward);
    if (items_.size() > kWindow) items_.pop_front();
  }
  double mean_final_error() const { return Mean(true); }
  double mean_reward() const { return Mean(false); }
  bool empty() const { return items_.empty(); }

 private:
  static constexpr std::size_t kWindow = 100;
  double Mean(bool error) const {
    if (items_.empty()) return 0;
    double s = 0;
    for (const auto& [e, r] : items_) s += error ? e : r;
    return s / static_cast<double>(items_.size());
  }
  std::deque<std::pair<double, double>> items_;
};

// Sets `cancel` when the stop token says stop or *external becomes true, so a Write
// blocked on back-pressure is released too.
class StopWatcher {
 public:
  StopWatcher(const StopToken* control, const std::atomic<bool>* external, std::atomic<bool>* cancel)
      : thread_([=] {
          while (!done_.load()) {
            if ((external != nullptr && external->load()) || control->stop_requested()) {
              cancel->store(true);
              return;
            }
            control->WaitForStop(std::chrono::milliseconds(50));
          }
        }) {}
  ~StopWatcher() {
    done_.store(true);
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// The actor's half of the chunk accounting, in a file mapping that outlives a SIGKILL (the
// pages belong to the kernel's page cache). Text, fixed width, one 64-byte slot per
// incarnation after a 64-byte header; tools/run/run_accounting.cc reads it:
//   "camrl-actor-ledger 1 actor <id>"
//   "incarnation <n> published <20 digits> state <r|c|f>"
// published = chunks handed to ChunkSink::Write (counted before the call, uncounted when
// it is cancelled); state r = running or died, c = stopped after a successful flush,
// f = stopped with a failure.
class LedgerFile {
 public:
  static constexpr int kSlot = 64;
  static constexpr int kSlots = 255;
  static constexpr std::size_t kSize = kSlot * (kSlots + 1);

  static StatusOr<std::unique_ptr<LedgerFile>> Open(const std::string& path, std::uint32_t actor_id) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd < 0) return InvalidArgumentError("actor ledger " + path + ": cannot open: " + std::strerror(errno));
    if (::ftruncate(fd, kSize) != 0) {
      ::close(fd);
      return InternalError("actor ledger " + path + ": cannot size: " + std::strerror(errno));
    }
    void* p = ::mmap(nullptr, kSize, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    ::close(fd);
    if (p == MAP_FAILED) return InternalError("actor ledger " + path + ": mmap failed: " + std::strerror(errno));
    std::unique_ptr<LedgerFile> f(new LedgerFile(static_cast<char*>(p)));
    char head[kSlot];
    std::snprintf(head, sizeof head, "camrl-actor-ledger 1 actor %u", actor_id);
    if (std::strncmp(f->base_, head, std::strlen(head)) != 0) {  // new (or foreign) file
      std::memset(f->base_, ' ', kSize);
      f->Line(0, head);
    }
    int slot = 1;
    while (slot < kSlots && std::strncmp(f->base_ + slot * kSlot, "incarnation", 11) == 0) ++slot;
    f->slot_ = slot;  // the last slot is reused when full (documented limit: 254 restarts)
    f->Update('r');
    return f;
  }
  ~LedgerFile() { ::munmap(base_, kSize); }

  void Published(std::int64_t delta) {
    published_ = static_cast<std::uint64_t>(static_cast<std::int64_t>(published_) + delta);
    Update(state_);
  }
  void Finish(bool clean) { Update(clean ? 'c' : 'f'); }

 private:
  explicit LedgerFile(char* base) : base_(base) {}
  void Line(int slot, const char* text) {
    char* dst = base_ + slot * kSlot;
    const std::size_t n = std::min<std::size_t>(std::strlen(text), kSlot - 1);
    std::memcpy(dst, text, n);
    std::memset(dst + n, ' ', kSlot - 1 - n);
    dst[kSlot - 1] = '\n';
  }
  void Update(char state) {
    state_ = state;
    char line[kSlot];
    std::snprintf(line, sizeof line, "incarnation %d published %020llu state %c", slot_ - 1,
                  static_cast<unsigned long long>(published_), state);
    Line(slot_, line);
  }
  char* base_;
  int slot_ = 1;
  std::uint64_t published_ = 0;
  char state_ = 'r';
};

// run.lockstep: waits until the policy holds weights newer than `acted_with`, the version
// the previous step used, taking them with `poll` (which loads and counts rejects). False
// on timeout or cancel. Adds the time spent to *waited_s.
template <typename Poll>
bool WaitForLockstepWeights(const ActorOptions& o, std::uint64_t acted_with, const std::atomic<bool>* cancel,
                            const Poll& poll, const WeightsSource& weights,
                            const ActorPolicy& policy, double* waited_s) {
  const auto start = Clock::now();
  bool ok = false;
  for (;;) {
    poll();
    if (policy.version() > acted_with) {
      ok = true;
      break;
    }
    if (cancel->load() || Seconds(Clock::now() - start) >= o.lockstep_timeout_s) break;
    weights.WaitForNewer(policy.version(), std::chrono::milliseconds(50));
  }
  *waited_s += Seconds(Clock::now() - start);
  return ok;
}

}  // namespace

StatusOr<ActorOptions> ActorOptionsFromConfig(const ExperimentConfig& config, std::uint32_t id,
                                              int num_actors, int num_envs_override) {
  ActorOptions o;
  o.id = id;
  o.num_actors = num_actors >= 1 ? num_actors : static_cast<int>(config.run().actors());
  if (o.num_actors < 1) o.num_actors = 1;
  if (id >= static_cast<std::uint32_t>(o.num_actors)) {
    return InvalidArgumentError("--id " + std::to_string(id) + " is not below the number of actors " +
                                std::to_string(o.num_actors) + " (pass --actors N)");
  }
  o.num_envs = num_envs_override > 0 ? num_envs_override : static_cast<int>(config.actor().num_envs());
  if (o.num_envs < 1) return InvalidArgumentError("actor.num_envs: must be at least 1");
  CAMRL_ASSIGN_OR_RETURN(o.kind, env::ParseEnvKind(config.env().kind()));
  CAMRL_ASSIGN_OR_RETURN(o.env, env::EnvOptionsFromConfig(config));
  o.chunk_length = static_cast<int>(config.replay().chunk_length());
  if (o.chunk_length < 1) return InvalidArgumentError("replay.chunk_length: must be at least 1");
  CAMRL_ASSIGN_OR_RETURN(o.trunk, config::TrunkOptionsFromConfig(config.learner()));
  o.exploration = config.actor();
  o.lockstep = config.run().lockstep();
  o.flow_counts_staged = config.replay().flow_counts_staged();
  o.lockstep_warmup = config.replay().min_size_to_sample();
  o.lockstep_timeout_s = config.actor().lockstep_timeout_s();
  return o;
}

StatusOr<std::uint64_t> ArchitectureHash(const ActorOptions& o) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<ActorPolicy> policy, ActorPolicy::Create(o.kind, o.trunk, 0));
  return policy->architecture_hash();
}

Status RunActor(const ActorOptions& o, std::shared_ptr<const env::EnvData> data, const ActorPorts& ports,
                const std::atomic<bool>* stop, ActorSummary* summary) {
  if (ports.chunks == nullptr || ports.weights == nullptr || ports.flow == nullptr || ports.stats == nullptr ||
      ports.stop == nullptr) {
    return InvalidArgumentError("actor " + std::to_string(o.id) + ": every port must be wired");
  }
  const int n = o.num_envs;
  const ActorConfig& x = o.exploration;
  const bool continuous = env::IsContinuous(o.kind);
  const int action_dim = env::ContinuousActionDims(o.kind);
  const std::uint64_t env_seed = x.seed() + 1000ull * o.id;

  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<env::VecEnv> vec,
                         env::VecEnv::Create(o.kind, data, o.env, n, env_seed));
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<ActorPolicy> policy,
                         ActorPolicy::Create(o.kind, o.trunk, env_seed + 777));
  policy->set_noisy_action_bound(o.env.max_continuous_action);

  ChunkSink* writer = ports.chunks;
  FlowGate* flow = ports.flow;
  const WeightsSource* weights = ports.weights;
  StatsPort* stats = ports.stats;
  const auto subscribed_at = Clock::now();
  double first_weights_s = -1;  // start to first weights loaded (late-joiner check)

  std::unique_ptr<LedgerFile> ledger;
  if (!o.ledger_path.empty()) {
    CAMRL_ASSIGN_OR_RETURN(ledger, LedgerFile::Open(o.ledger_path, o.id));
  }

  std::atomic<bool> cancel{false};
  StopWatcher watcher(ports.stop, stop, &cancel);

  // Buffers, allocated once.
  std::vector<std::uint8_t> frames(std::size_t(n) * kFrameBytes);
  std::vector<std::uint8_t> final_frames(std::size_t(n) * kFrameBytes);
  std::vector<env::Action> actions(n);
  std::vector<env::StepResult> results(n);
  std::vector<ChunkBuilder> builders;
  std::vector<std::uint64_t> episode_ids(n, 0);
  std::vector<double> episode_reward(n, 0.0);
  builders.reserve(n);
  for (int i = 0; i < n; ++i) builders.emplace_back(i, o.chunk_length, action_dim);
  transport::TrajectoryChunk chunk;

  vec->Reset({frames.data(), nullptr, nullptr});
  for (int i = 0; i < n; ++i) builders[i].BeginEpisode(episode_ids[i]++, &frames[i * kFrameBytes]);

  std::uint64_t rejected_loads = 0;
  auto poll_weights = [&] {
    auto w = weights->PollNewer(policy->version());
    if (!w) return;
    Status ls = policy->Load(*w);
    if (!ls.ok()) {
      ++rejected_loads;
      std::fprintf(stderr, "actor %u: ignored weights: %s\n", o.id, ls.ToString().c_str());
    } else if (first_weights_s < 0) {
      first_weights_s = Seconds(Clock::now() - subscribed_at);
      if (!o.quiet) {
        std::printf("actor %u: first weights v%llu after %.3f s\n", o.id,
                    (unsigned long long)policy->version(), first_weights_s);
        std::fflush(stdout);
      }
    }
  };

  // Chunks written before the replay has matched would be lost: wait for it (taking
  // weights meanwhile).
  auto wait_start = Clock::now();
  while (!cancel.load() && !writer->WaitForReader(std::chrono::milliseconds(50))) {
    poll_weights();
    if (!o.quiet && Seconds(Clock::now() - wait_start) >= 5.0) {
      std::printf("actor %u: waiting for the replay service...\n", o.id);
      std::fflush(stdout);
      wait_start = Clock::now();
    }
  }

  GlobalStepEstimator global(o.num_actors);
  // The global step: the replay's inserted count, or the learner's env steps (which
  // survive in its checkpoint), whichever is larger; the estimator never goes back.
  auto read_global = [&](std::uint64_t own) {
    bool any = false;
    for (const auto& r : stats->Latest()) {
      if (r.role == "replay") {
        global.OnReplayInserted(std::uint64_t(r.Get(camrl::stats::replay::kTransitionsInserted)), own);
        any = true;
      } else if (r.role == "learner") {
        global.OnReplayInserted(std::uint64_t(r.Get(camrl::stats::learner::kEnvSteps)), own);
        any = true;
      }
    }
    return any;
  };
  // A restarted actor must continue the exploration schedule, not restart it at
  // epsilon_start: wait (briefly) for the first report of the global step.
  {
    const auto until = Clock::now() + std::chrono::milliseconds(static_cast<long>(o.wait_for_global_step_s * 1000));
    while (!cancel.load() && !read_global(0) && Clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!o.quiet && global.has_replay_report()) {
      std::printf("actor %u: global step %llu at start\n", o.id, (unsigned long long)global.Estimate(0));
      std::fflush(stdout);
    }
  }
  // Lockstep counts its schedule from here on its own steps: the replay's reports arrive
  // whenever they do, and a schedule read from them would differ between two runs.
  const std::uint64_t lockstep_offset = o.lockstep ? global.Estimate(0) : 0;
  bool lockstep = o.lockstep;     // until leave_lockstep
  std::uint64_t acted_with = 0;  // weights version of the previous step
  double lockstep_wait_s = 0;
  const double apex_eps = ApexEpsilon(x.apex_base(), x.apex_alpha(), static_cast<int>(o.id), o.num_actors);
  const double apex_sigma =
      continuous && x.apex_noise()
          ? ApexNoise(x.apex_noise_max(), x.noise_end(), static_cast<int>(o.id), o.num_actors)
          : 0.0;
  if (continuous && x.apex_noise() && !o.quiet) {
    std::printf("actor %u: Ape-X noise sigma %.4g (actor %u of %u)\n", o.id, apex_sigma, o.id, o.num_actors);
    std::fflush(stdout);
  }
  EpisodeWindow window;
  ActorSummary s;
  auto leave_lockstep = [&](const std::string& why) {
    ++s.lockstep_exits;
    lockstep = false;
    std::fprintf(stderr, "actor %u: warning: %s; leaving lock-step: this run is no longer a function of its seeds\n",
                 o.id, why.c_str());
  };
  std::uint64_t batch_steps = 0;
  double exploration = continuous ? (x.apex_noise() ? apex_sigma : x.noise_start()) : x.epsilon_start();
  const auto start = Clock::now();
  auto last_stats = start, last_print = start, last_replay_poll = start;
  std::uint64_t steps_at_last_stats = 0;
  double steps_per_s = 0;
  Status failure;

  auto publish = [&](bool final) {
    const auto now = Clock::now();
    const double dt = Seconds(now - last_stats);
    if (dt > 0) steps_per_s = static_cast<double>(s.env_steps - steps_at_last_stats) / dt;
    steps_at_last_stats = s.env_steps;
    last_stats = now;
    const auto wc = writer->counters();
    const auto rc = weights->counters();
    const auto fc = flow->counters();
    s.chunks_written = wc.chunks_written;
    s.weights_version = policy->version();
    s.weights_rejected = rc.rejected + rejected_loads;
    Status st = stats->Publish({
        {stats::actor::kEnvSteps.name, double(s.env_steps)},
        {stats::actor::kEpisodes.name, double(s.episodes)},
        {stats::actor::kMeanFinalError.name, window.mean_final_error()},
        {stats::actor::kMeanEpisodeReward.name, window.mean_reward()},
        {stats::actor::kStepsPerS.name, steps_per_s},
        {stats::actor::kWeightsVersion.name, double(policy->version())},
        {stats::actor::kWeightsReceived.name, double(rc.received)},
        {stats::actor::kWeightsRejected.name, double(s.weights_rejected)},
        {continuous ? stats::actor::kNoiseSigma.name : stats::actor::kEpsilon.name, exploration},
        {stats::actor::kGlobalSteps.name, double(global.Estimate(s.env_steps))},
        {stats::actor::kChunksWritten.name, double(wc.chunks_written)},
        {stats::actor::kWriteTimeouts.name, double(wc.write_timeouts)},
        {stats::actor::kFlowBlockedS.name, fc.blocked_ns * 1e-9},
        {stats::actor::kFlowBypassed.name, static_cast<double>(fc.bypassed)},
        {stats::actor::kFirstWeightsS.name, first_weights_s},
        {stats::actor::kLockstepWaitS.name, lockstep_wait_s},
        {stats::actor::kLockstepExits.name, double(s.lockstep_exits)},
        {stats::actor::kFinal.name, final ? 1.0 : 0.0},
    });
    if (!st.ok() && !o.quiet) std::fprintf(stderr, "actor %u: stats: %s\n", o.id, st.ToString().c_str());
  };

  while (!cancel.load()) {
    if (x.weights_poll_every() <= 1 || batch_steps % x.weights_poll_every() == 0) poll_weights();
    if (!policy->has_weights() && !x.act_before_weights()) {
      weights->WaitForNewer(0, std::chrono::milliseconds(100));
      continue;
    }
    if (lockstep && s.env_steps >= o.lockstep_warmup && !WaitForLockstepWeights(o, acted_with, &cancel, poll_weights,
                                                                                *weights, *policy, &lockstep_wait_s)) {
      if (cancel.load()) break;
      // A replay restarted without its snapshot needs min_size_to_sample inserts before the
      // learner can update again: waiting on every step would stall the run, so this actor
      // leaves lock-step for the rest of its life (the replay's rate limiter still paces it).
      leave_lockstep("no weights newer than v" + std::to_string(acted_with) + " within " +
                     std::to_string(static_cast<int>(o.lockstep_timeout_s)) + " s (actor.lockstep_timeout_s)");
    }
    // Weights from a restarted learner (those the wait above took, or the poll): it has lost
    // the batch it was waiting for (the replay served it to the dead process), so it needs
    // one more insert than lock-step would make. Leave lock-step now, not after a timeout.
    if (lockstep && acted_with != 0 &&
        (policy->version() >> transport::kWeightsLifeShift) != (acted_with >> transport::kWeightsLifeShift)) {
      leave_lockstep("the learner restarted (weights v" + std::to_string(policy->version()) + " after v" +
                     std::to_string(acted_with) + ")");
    }
    auto now = Clock::now();
    if (Seconds(now - last_replay_poll) >= 0.25) {
      last_replay_poll = now;
      read_global(s.env_steps);
    }
    const std::uint64_t g = lockstep ? lockstep_offset + s.env_steps : global.Estimate(s.env_steps);
    if (continuous && x.apex_noise()) {
      exploration = apex_sigma;
    } else if (continuous) {
      exploration = LinearSchedule(x.noise_start(), x.noise_end(), x.noise_steps(), g);
    } else if (x.apex_epsilon()) {
      exploration = apex_eps;
    } else {
      exploration = LinearSchedule(x.epsilon_start(), x.epsilon_end(), x.epsilon_steps(), g);
    }

    policy->Act(frames.data(), n, exploration, actions.data());
    acted_with = policy->version();
    vec->Step(actions.data(), {frames.data(), nullptr, nullptr},
              {results.data(), nullptr, final_frames.data()});
    ++batch_steps;
    s.env_steps += n;

    for (int i = 0; i < n && failure.ok(); ++i) {
      const env::StepResult& r = results[i];
      ChunkStep step;
      step.discrete_action = actions[i].discrete;
      step.continuous_action = actions[i].continuous.data();
      step.reward = r.reward;
      step.error = r.error;
      step.episode_end = r.done;
      step.policy_version = policy->version();
      builders[i].AddStep(step, r.done ? &final_frames[i * kFrameBytes] : &frames[i * kFrameBytes]);
      episode_reward[i] += r.reward;
      if (builders[i].ready()) {
        builders[i].TakeChunk(&chunk);
        // replay.flow_counts_staged: the flow state counts what the replay has staged, not
        // what is still on the wire, so first wait until the previous chunk is acknowledged.
        while (o.flow_counts_staged && !cancel.load() && !writer->Flush(std::chrono::milliseconds(50)).ok()) {
        }
        // Credit from the replay (flow_channel.h); short waits so a stop is honoured.
        while (!cancel.load() && !flow->WaitUntilAccepting(std::chrono::milliseconds(50))) {
        }
        // No replay (it died and is being restarted): wait rather than write into the void.
        while (!cancel.load() && !writer->WaitForReader(std::chrono::milliseconds(50))) {
        }
        if (cancel.load()) break;
        if (ledger) ledger->Published(+1);
        Status ws = writer->Write(&chunk, &cancel);
        if (ws.code() == StatusCode::kCancelled) {
          if (ledger) ledger->Published(-1);
          break;
        }
        if (!ws.ok()) failure = ws.WithContext("publishing a chunk");
      }
      if (r.done) {
        window.Add(r.error, episode_reward[i]);
        ++s.episodes;
        episode_reward[i] = 0;
        builders[i].BeginEpisode(episode_ids[i]++, &frames[i * kFrameBytes]);
      }
    }
    if (!failure.ok()) break;

    now = Clock::now();
    if (Seconds(now - last_stats) >= o.stats_every_s) publish(false);
    if (!o.quiet && Seconds(now - last_print) >= o.print_every_s) {
      last_print = now;
      std::printf("actor %u: steps %llu  episodes %llu  final error %.4f  episode reward %.2f  "
                  "%.0f steps/s  weights v%llu  %s %.3f\n",
                  o.id, (unsigned long long)s.env_steps, (unsigned long long)s.episodes,
                  window.mean_final_error(), window.mean_reward(), steps_per_s,
                  (unsigned long long)policy->version(), continuous ? "sigma" : "epsilon",
                  exploration);
      std::fflush(stdout);
    }
  }

  // Hand everything already written to the replay before going away.
  Status fs = writer->Flush(std::chrono::milliseconds(2000));
  if (!fs.ok()) std::fprintf(stderr, "actor %u: flushing chunks: %s\n", o.id, fs.ToString().c_str());
  if (ledger) ledger->Finish(fs.ok() && failure.ok());
  publish(true);
  const FlowGate::Counters fc = flow->counters();
  std::printf("actor %u final: env_steps=%llu episodes=%llu chunks_written=%llu "
              "weights_version=%llu weights_rejected=%llu flow_blocked_s=%.1f flow_bypassed=%llu%s\n",
              o.id, (unsigned long long)s.env_steps, (unsigned long long)s.episodes,
              (unsigned long long)s.chunks_written, (unsigned long long)s.weights_version,
              (unsigned long long)s.weights_rejected, fc.blocked_ns * 1e-9, (unsigned long long)fc.bypassed,
              o.lockstep ? (" lockstep_wait_s=" + std::to_string(lockstep_wait_s) +
                            " lockstep_exits=" + std::to_string(s.lockstep_exits)).c_str()
                         : "");
  std::fflush(stdout);
  if (summary != nullptr) *summary = s;
  return failure;
}

}  // namespace camrl::actor
