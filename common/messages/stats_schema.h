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

namespace learner {
inline constexpr Stat kUpdates{"updates", "1", "gradient updates done"};
inline constexpr Stat kUpdatesPerS{"updates_per_s", "1/s", "updates per second over the last interval"};
inline constexpr Stat kLoss{"loss", "1", "TD (or critic) loss of the last batch"};
inline constexpr Stat kMeanQ{"mean_q", "1", "mean Q of the last batch"};
inline constexpr Stat kWeightsVersion{"weights_version", "1", "version of the newest weights published"};
inline constexpr Stat kReplaySize{"replay_size", "transitions", "replay size the last batch reported"};
inline constexpr Stat kEnvSteps{"env_steps", "steps", "env steps inserted into the replay, as the last batch reported"};
inline constexpr Stat kTotalUpdates{"total_updates", "1", "the run's update budget"};
inline constexpr Stat kRejectedBatches{"rejected_batches", "1", "sample batches refused as malformed"};
inline constexpr Stat kBestScore{"best_score", "1", "selection score of best.ckpt (-1: none yet)"};
inline constexpr Stat kBestUpdate{"best_update", "1", "update of best.ckpt (-1: none yet)"};
inline constexpr Stat kEvalUpdate{"eval_update", "1", "update of the newest greedy evaluation"};
inline constexpr Stat kEvalTiltDeg{"eval_tilt_deg", "deg", "newest evaluation: mean final |tilt| (dcs)"};
inline constexpr Stat kEvalPanDeg{"eval_pan_deg", "deg", "newest evaluation: mean final |pan| (dcs)"};
inline constexpr Stat kEvalPositionPx{"eval_position_px", "px", "newest evaluation: mean final position error (ccs)"};
inline constexpr Stat kEvalZoomPx{"eval_zoom_px", "px", "newest evaluation: mean final zoom error (ccs)"};
inline constexpr Stat kEvalFinalError{"eval_final_error", "1", "newest evaluation: mean final error"};
// The batch source's counters (DDS sample requests, or the in-process queue).
inline constexpr Stat kWaitNs{"wait_ns", "ns", "time spent waiting for sample batches"};
inline constexpr Stat kRequestsSent{"requests_sent", "1", "sample requests sent"};
inline constexpr Stat kRequestsResent{"requests_resent", "1", "sample requests sent again after a timeout"};
inline constexpr Stat kRepliesReceived{"replies_received", "1", "sample replies received"};
inline constexpr Stat kRepliesRejected{"replies_rejected", "1", "sample replies refused (malformed or an unknown request id)"};
}  // namespace learner

namespace replay {
inline constexpr Stat kChunksReceived{"chunks_received", "1", "trajectory chunks received"};
inline constexpr Stat kChunksStored{"chunks_stored", "1", "chunks inserted into the table"};
inline constexpr Stat kChunksRejected{"chunks_rejected", "1", "chunks refused as malformed"};
inline constexpr Stat kChunksMissing{"chunks_missing", "1", "chunks missing from the actors' sequence numbers"};
inline constexpr Stat kTransitionsInserted{"transitions_inserted", "transitions", "transitions inserted"};
inline constexpr Stat kTransitionsEvicted{"transitions_evicted", "transitions", "transitions evicted (FIFO)"};
inline constexpr Stat kTransitionsSampled{"transitions_sampled", "transitions", "transitions sampled"};
inline constexpr Stat kSize{"size", "transitions", "transitions in the table"};
inline constexpr Stat kCapacity{"capacity", "transitions", "the table's capacity"};
inline constexpr Stat kInsertWaits{"insert_waits", "1", "inserts held by the rate limiter"};
inline constexpr Stat kSampleWaits{"sample_waits", "1", "samples held by the rate limiter"};
inline constexpr Stat kInsertBlockedS{"insert_blocked_s", "s", "time inserts were held"};
inline constexpr Stat kSampleBlockedS{"sample_blocked_s", "s", "time samples were held"};
inline constexpr Stat kChunksStaged{"chunks_staged", "1", "chunks received, waiting for the inserter"};
inline constexpr Stat kMaxStaged{"max_staged", "1", "most chunks staged at once"};
inline constexpr Stat kStagingCapacity{"staging_capacity", "1", "staging queue's capacity"};
inline constexpr Stat kStagingFullWaits{"staging_full_waits", "1", "receives held by a full staging queue"};
inline constexpr Stat kStagingFullBlockedS{"staging_full_blocked_s", "s", "time receives were held by a full staging queue"};
inline constexpr Stat kChunksDiscardedAtStop{"chunks_discarded_at_stop", "1", "staged chunks dropped at a stop"};
inline constexpr Stat kFlowAccepting{"flow_accepting", "1", "1 while the replay admits chunks"};
inline constexpr Stat kFlowPublished{"flow_published", "1", "flow-state messages published"};
inline constexpr Stat kFlowMaxGapMs{"flow_max_gap_ms", "ms", "longest gap between flow-state messages"};
inline constexpr Stat kSnapshotsWritten{"snapshots_written", "1", "ledger snapshots written"};
inline constexpr Stat kSnapshotFailures{"snapshot_failures", "1", "ledger snapshots that failed"};
inline constexpr Stat kLedgerNumbered{"ledger_numbered", "1", "ledger: highest chunk sequence seen + 1, per incarnation"};
inline constexpr Stat kLedgerStored{"ledger_stored", "1", "ledger: chunks stored"};
inline constexpr Stat kLedgerRejected{"ledger_rejected", "1", "ledger: chunks rejected"};
inline constexpr Stat kLedgerDiscarded{"ledger_discarded", "1", "ledger: chunks discarded at a stop"};
inline constexpr Stat kChunksLostSinceSnapshot{"chunks_lost_since_snapshot", "1", "chunks lost since the last snapshot (after a crash)"};
inline constexpr Stat kSnapshotRestores{"snapshot_restores", "1", "ledger snapshots restored"};
// The sample service's counters.
inline constexpr Stat kSampleRequests{"sample_requests", "1", "sample requests received"};
inline constexpr Stat kSampleRequestsRejected{"sample_requests_rejected", "1", "sample requests refused as malformed"};
inline constexpr Stat kSampleRequestsDuplicate{"sample_requests_duplicate", "1", "sample requests seen before (answered again)"};
inline constexpr Stat kSampleReplies{"sample_replies", "1", "sample replies sent"};
}  // namespace replay

namespace actor {
inline constexpr Stat kEnvSteps{"env_steps", "steps", "env steps taken"};
inline constexpr Stat kEpisodes{"episodes", "1", "episodes finished"};
inline constexpr Stat kMeanFinalError{"mean_final_error", "1", "mean final error of the recent episodes"};
inline constexpr Stat kMeanEpisodeReward{"mean_episode_reward", "1", "mean reward of the recent episodes"};
inline constexpr Stat kStepsPerS{"steps_per_s", "1/s", "env steps per second over the last interval"};
inline constexpr Stat kEpsilon{"epsilon", "1", "epsilon-greedy exploration (dcs, ccs)"};
inline constexpr Stat kNoiseSigma{"noise_sigma", "1", "exploration noise sigma (ccs-cont)"};
inline constexpr Stat kWeightsVersion{"weights_version", "1", "version of the weights acting"};
inline constexpr Stat kWeightsReceived{"weights_received", "1", "weights messages received"};
inline constexpr Stat kWeightsRejected{"weights_rejected", "1", "weights messages refused"};
inline constexpr Stat kGlobalSteps{"global_steps", "steps", "estimate of all actors' env steps (schedules)"};
inline constexpr Stat kChunksWritten{"chunks_written", "1", "trajectory chunks written"};
inline constexpr Stat kWriteTimeouts{"write_timeouts", "1", "chunk writes that timed out and were retried"};
inline constexpr Stat kFlowBlockedS{"flow_blocked_s", "s", "time held by the replay's flow control"};
inline constexpr Stat kFlowBypassed{"flow_bypassed", "1", "chunks written while the replay said it was not accepting"};
inline constexpr Stat kFirstWeightsS{"first_weights_s", "s", "time to the first weights"};
inline constexpr Stat kLockstepWaitS{"lockstep_wait_s", "s", "time waiting for the learner in lock-step"};
inline constexpr Stat kLockstepExits{"lockstep_exits", "1", "1 once lock-step was left (a wait timed out, the learner restarted)"};
inline constexpr Stat kFinal{"final", "1", "1 in the actor's last stats message"};
}  // namespace actor

}  // namespace camrl::stats

#endif  // CAMRL_COMMON_MESSAGES_STATS_SCHEMA_H_
