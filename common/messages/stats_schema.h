#ifndef CAMRL_COMMON_MESSAGES_STATS_SCHEMA_H_
#define CAMRL_COMMON_MESSAGES_STATS_SCHEMA_H_

// What each role publishes on the stats topic, declared once: the name a value goes by on
// the wire, in services.csv and in TensorBoard, its unit, and what it counts. The publishers
// fill RoleStats through these constants and every reader (camrl run's progress line, the
// monitor, the services record, camrl plot) asks for them by the same constants, so a
// renamed or mistyped stat is a compile error rather than a silent zero.

#include <cstddef>

namespace camrl::stats {

struct Stat {
  const char* name;
  const char* unit;  // "1" for a count or a flag
  const char* help;
};

// Every role: this process's CPU use since its previous stats message (100 = one core).
inline constexpr Stat kCpuPercent{"cpu_percent", "%", "CPU use of the process (100 = one core)"};

// The roles' stats, one row each: X(role, constant, name, unit, what it counts). The
// constants stats::<role>::<constant> are spelled from this table, and so is kAll below.
#define CAMRL_ROLE_STATS(X) \
  X(learner, kUpdates, "updates", "1", "gradient updates done") \
  X(learner, kUpdatesPerS, "updates_per_s", "1/s", "updates per second over the last interval") \
  X(learner, kLoss, "loss", "1", "TD (or critic) loss of the last batch") \
  X(learner, kMeanQ, "mean_q", "1", "mean Q of the last batch") \
  X(learner, kWeightsVersion, "weights_version", "1", "version of the newest weights published") \
  X(learner, kReplaySize, "replay_size", "transitions", "replay size the last batch reported") \
  X(learner, kEnvSteps, "env_steps", "steps", "env steps inserted into the replay, as the last batch reported") \
  X(learner, kTotalUpdates, "total_updates", "1", "the run's update budget") \
  X(learner, kRejectedBatches, "rejected_batches", "1", "sample batches refused as malformed") \
  X(learner, kBestScore, "best_score", "1", "selection score of best.ckpt (-1: none yet)") \
  X(learner, kBestUpdate, "best_update", "1", "update of best.ckpt (-1: none yet)") \
  X(learner, kEvalUpdate, "eval_update", "1", "update of the newest greedy evaluation") \
  X(learner, kEvalTiltDeg, "eval_tilt_deg", "deg", "newest evaluation: mean final |tilt| (dcs)") \
  X(learner, kEvalPanDeg, "eval_pan_deg", "deg", "newest evaluation: mean final |pan| (dcs)") \
  X(learner, kEvalPositionPx, "eval_position_px", "px", "newest evaluation: mean final position error (ccs)") \
  X(learner, kEvalZoomPx, "eval_zoom_px", "px", "newest evaluation: mean final zoom error (ccs)") \
  X(learner, kEvalFinalError, "eval_final_error", "1", "newest evaluation: mean final error") \
  /* The batch source's counters (DDS sample requests, or the in-process queue). */ \
  X(learner, kWaitNs, "wait_ns", "ns", "time spent waiting for sample batches") \
  X(learner, kRequestsSent, "requests_sent", "1", "sample requests sent") \
  X(learner, kRequestsResent, "requests_resent", "1", "sample requests sent again after a timeout") \
  X(learner, kRepliesReceived, "replies_received", "1", "sample replies received") \
  X(learner, kRepliesRejected, "replies_rejected", "1", "sample replies refused (malformed or an unknown request id)") \
  X(replay, kChunksReceived, "chunks_received", "1", "trajectory chunks received") \
  X(replay, kChunksStored, "chunks_stored", "1", "chunks inserted into the table") \
  X(replay, kChunksRejected, "chunks_rejected", "1", "chunks refused as malformed") \
  X(replay, kChunksMissing, "chunks_missing", "1", "chunks missing from the actors' sequence numbers") \
  X(replay, kTransitionsInserted, "transitions_inserted", "transitions", "transitions inserted") \
  X(replay, kTransitionsEvicted, "transitions_evicted", "transitions", "transitions evicted (FIFO)") \
  X(replay, kTransitionsSampled, "transitions_sampled", "transitions", "transitions sampled") \
  X(replay, kSize, "size", "transitions", "transitions in the table") \
  X(replay, kCapacity, "capacity", "transitions", "the table's capacity") \
  X(replay, kInsertWaits, "insert_waits", "1", "inserts held by the rate limiter") \
  X(replay, kSampleWaits, "sample_waits", "1", "samples held by the rate limiter") \
  X(replay, kInsertBlockedS, "insert_blocked_s", "s", "time inserts were held") \
  X(replay, kSampleBlockedS, "sample_blocked_s", "s", "time samples were held") \
  X(replay, kChunksStaged, "chunks_staged", "1", "chunks received, waiting for the inserter") \
  X(replay, kMaxStaged, "max_staged", "1", "most chunks staged at once") \
  X(replay, kStagingCapacity, "staging_capacity", "1", "staging queue's capacity") \
  X(replay, kStagingFullWaits, "staging_full_waits", "1", "receives held by a full staging queue") \
  X(replay, kStagingFullBlockedS, "staging_full_blocked_s", "s", "time receives were held by a full staging queue") \
  X(replay, kChunksDiscardedAtStop, "chunks_discarded_at_stop", "1", "staged chunks dropped at a stop") \
  X(replay, kFlowAccepting, "flow_accepting", "1", "1 while the replay admits chunks") \
  X(replay, kFlowPublished, "flow_published", "1", "flow-state messages published") \
  X(replay, kFlowMaxGapMs, "flow_max_gap_ms", "ms", "longest gap between flow-state messages") \
  X(replay, kSnapshotsWritten, "snapshots_written", "1", "ledger snapshots written") \
  X(replay, kSnapshotFailures, "snapshot_failures", "1", "ledger snapshots that failed") \
  X(replay, kLedgerNumbered, "ledger_numbered", "1", "ledger: highest chunk sequence seen + 1, per incarnation") \
  X(replay, kLedgerStored, "ledger_stored", "1", "ledger: chunks stored") \
  X(replay, kLedgerRejected, "ledger_rejected", "1", "ledger: chunks rejected") \
  X(replay, kLedgerDiscarded, "ledger_discarded", "1", "ledger: chunks discarded at a stop") \
  X(replay, kChunksLostSinceSnapshot, "chunks_lost_since_snapshot", "1", "chunks lost since the last snapshot (after a crash)") \
  X(replay, kSnapshotRestores, "snapshot_restores", "1", "ledger snapshots restored") \
  /* The sample service's counters. */ \
  X(replay, kSampleRequests, "sample_requests", "1", "sample requests received") \
  X(replay, kSampleRequestsRejected, "sample_requests_rejected", "1", "sample requests refused as malformed") \
  X(replay, kSampleRequestsDuplicate, "sample_requests_duplicate", "1", "sample requests seen before (answered again)") \
  X(replay, kSampleReplies, "sample_replies", "1", "sample replies sent") \
  X(actor, kEnvSteps, "env_steps", "steps", "env steps taken") \
  X(actor, kEpisodes, "episodes", "1", "episodes finished") \
  X(actor, kMeanFinalError, "mean_final_error", "1", "mean final error of the recent episodes") \
  X(actor, kMeanEpisodeReward, "mean_episode_reward", "1", "mean reward of the recent episodes") \
  X(actor, kStepsPerS, "steps_per_s", "1/s", "env steps per second over the last interval") \
  X(actor, kEpsilon, "epsilon", "1", "epsilon-greedy exploration (dcs, ccs)") \
  X(actor, kNoiseSigma, "noise_sigma", "1", "exploration noise sigma (ccs-cont)") \
  X(actor, kWeightsVersion, "weights_version", "1", "version of the weights acting") \
  X(actor, kWeightsReceived, "weights_received", "1", "weights messages received") \
  X(actor, kWeightsRejected, "weights_rejected", "1", "weights messages refused") \
  X(actor, kGlobalSteps, "global_steps", "steps", "estimate of all actors' env steps (schedules)") \
  X(actor, kChunksWritten, "chunks_written", "1", "trajectory chunks written") \
  X(actor, kWriteTimeouts, "write_timeouts", "1", "chunk writes that timed out and were retried") \
  X(actor, kFlowBlockedS, "flow_blocked_s", "s", "time held by the replay's flow control") \
  X(actor, kFlowBypassed, "flow_bypassed", "1", "chunks written while the replay said it was not accepting") \
  X(actor, kFirstWeightsS, "first_weights_s", "s", "time to the first weights") \
  X(actor, kLockstepWaitS, "lockstep_wait_s", "s", "time waiting for the learner in lock-step") \
  X(actor, kLockstepExits, "lockstep_exits", "1", "1 once lock-step was left (a wait timed out, the learner restarted)") \
  X(actor, kFinal, "final", "1", "1 in the actor's last stats message")

#define CAMRL_DECLARE_STAT(role, constant, name, unit, help) \
  namespace role {                                            \
  inline constexpr Stat constant{name, unit, help};           \
  }
CAMRL_ROLE_STATS(CAMRL_DECLARE_STAT)
#undef CAMRL_DECLARE_STAT

// Every row of the table with its role ("learner", "replay", "actor").
struct RoleStat {
  const char* role;
  Stat stat;
};
#define CAMRL_LIST_STAT(role, constant, name, unit, help) RoleStat{#role, role::constant},
inline constexpr RoleStat kAll[] = {CAMRL_ROLE_STATS(CAMRL_LIST_STAT)};
#undef CAMRL_LIST_STAT

constexpr bool SameText(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) ++a, ++b;
  return *a == *b;
}

// True when no two stats of one role share a name (two would overwrite each other's value
// on the wire).
template <std::size_t N>
constexpr bool NamesUniquePerRole(const RoleStat (&all)[N]) {
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = i + 1; j < N; ++j)
      if (SameText(all[i].role, all[j].role) && SameText(all[i].stat.name, all[j].stat.name)) return false;
  return true;
}
static_assert(NamesUniquePerRole(kAll), "two stats of one role share a name");

}  // namespace camrl::stats

#endif  // CAMRL_COMMON_MESSAGES_STATS_SCHEMA_H_
