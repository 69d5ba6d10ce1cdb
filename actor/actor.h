// The actor loop (`camrl actor`, and each actor thread of `camrl run --in-process`): steps
// num_envs copies of the simulator on the train split, acts with the newest broadcast
// weights, and hands its experience to the replay as TrajectoryChunks. It runs over its
// ports (actor_ports.h); dds_ports.h wires them to DDS, inproc_ports.h to the in-process hub.
//
// Loop, per batch step: poll for newer weights (never waits once it has some), pick the
// exploration level on the global-step schedule (exploration.h), one batched inference
// over all copies (policy.h), step the VecEnv, append each copy's transition to its
// ChunkBuilder and write every chunk that is complete, once the flow gate says the replay
// is accepting: that is what paces the actors to the learner. ChunkSink::Write still
// blocks if the replay pushes back.
//
// Before each chunk write the actor also waits for a replay to be there, so chunks are
// never written into the void while the replay is down (a restarted replay is waited for).
//
// Stats (the stats port, role "actor", id, about once a second): env_steps, episodes,
// mean_final_error and mean_episode_reward (last 100 episodes), steps_per_s,
// weights_version, weights_received, weights_rejected, epsilon (or noise sigma),
// global_steps, chunks_written, write_timeouts, flow_blocked_s (time waiting for the
// replay's credit), first_weights_s (seconds from subscribing
// to the first weights loaded; -1 before), lockstep_wait_s and lockstep_exits (run.lockstep:
// time spent waiting for the learner's next weights, and 1 once lock-step was left), final
// (1 in the last publication).
#ifndef CAMRL_ACTOR_ACTOR_H_
#define CAMRL_ACTOR_ACTOR_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "common/env/env.h"
#include "common/env/env_data.h"
#include "common/nn/network.h"
#include "common/status.h"
#include "actor/actor_ports.h"
#include "idl/config.pb.h"

namespace camrl::actor {


struct ActorOptions {
  std::uint32_t id = 0;      // this actor's index, 0..num_actors-1
  int num_actors = 1;        // actors of the experiment (Ape-X epsilons, step fallback)
  int num_envs = 1;          // environment copies stepped together
  env::EnvKind kind = env::EnvKind::kDcs;
  env::EnvOptions env;       // reward
  int chunk_length = 10;     // K (replay.chunk_length)
  nn::TrunkOptions trunk;    // the learner's network architecture
  ActorConfig exploration;   // schedules, Ape-X, seed, act_before_weights, poll period
  bool quiet = false;        // no progress lines on stdout
  double stats_every_s = 1.0;
  double print_every_s = 5.0;
  // Ledger file (run_accounting.h): this process's count of chunks handed to DDS, kept in
  // a shared file mapping so it survives a SIGKILL; one slot per incarnation (start) of
  // this actor id. "" = none.
  std::string ledger_path;
  // At start, wait up to this long for the replay's (or learner's) step count, so that a
  // restarted actor continues the exploration schedule instead of restarting it.
  double wait_for_global_step_s = 3.0;
  // run.lockstep: once this actor has taken lockstep_warmup steps (the replay's
  // min_size_to_sample), every step waits, up to lockstep_timeout_s, for weights newer
  // than the previous step's; the exploration schedule then counts this actor's own steps
  // (plus the global step found at start) rather than the replay's periodic reports. The
  // first wait that times out, or weights from a restarted learner (a new life in the
  // version, transport::kWeightsLifeShift), end lock-step for this actor (counted, warned).
  bool lockstep = false;
  // replay.flow_counts_staged: before asking the flow for the next chunk, wait until the
  // replay has acknowledged the previous one, so the flow state sees every chunk sent.
  bool flow_counts_staged = false;
  std::uint64_t lockstep_warmup = 500;
  double lockstep_timeout_s = 300;
};

// Reads actor.*, env.*, replay.chunk_length and learner.{activation,regularisation}.
// num_envs_override > 0 replaces actor.num_envs; num_actors < 1 takes run.actors.
StatusOr<ActorOptions> ActorOptionsFromConfig(const ExperimentConfig& config, std::uint32_t id,
                                              int num_actors, int num_envs_override);

// What RunActor did (also printed as its final line).
struct ActorSummary {
  std::uint64_t env_steps = 0;
  std::uint64_t episodes = 0;
  std::uint64_t chunks_written = 0;
  std::uint64_t weights_version = 0;
  std::uint64_t weights_rejected = 0;
  std::uint64_t lockstep_exits = 0;  // 1 once lock-step was left (a wait timed out, the learner restarted)
};

// Runs until the stop token says stop or *stop becomes true (e.g. set by a signal
// handler). Returns OK on such a stop; an error status when a port or the environment
// fails. Every port must outlive the call.
Status RunActor(const ActorOptions& options, std::shared_ptr<const env::EnvData> data, const ActorPorts& ports,
                const std::atomic<bool>* stop, ActorSummary* summary);

// The architecture hash of the actor's network, which weights must carry.
StatusOr<std::uint64_t> ArchitectureHash(const ActorOptions& options);

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_ACTOR_H_
