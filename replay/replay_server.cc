#include "replay/replay_server.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "common/config/config.h"
#include "common/env/env.h"  // NoisyActionBound (constexpr; nothing to link)
#include "common/messages/stats_schema.h"
#include "common/messages/validate.h"
#include "common/queue.h"
#include "replay/chunk_ledger.h"
#include "replay/rate_limiter.h"
#include "replay/replay_table.h"

namespace camrl::replay {

using std::chrono::milliseconds;
using transport::ChunkRejectReason;

namespace {
constexpr milliseconds kWaitSlice{200};  // limiter waits are sliced so stop is noticed
using Clock = std::chrono::steady_clock;

std::uint64_t NanosSince(Clock::time_point t0) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}
}  // namespace

bool FlowAdmits(const RateLimiter& limiter, std::size_t staged, std::size_t low_watermark, int max_steps,
                bool counts_staged) {
  if (staged >= low_watermark) return false;
  // Staged chunks are counted at their longest; a shorter one only makes this cautious.
  const int chunks = counts_staged ? static_cast<int>(staged) + 1 : 1;
  return limiter.CanInsert(max_steps * chunks);
}

struct ReplayServer::Impl {
  ExperimentConfig config;
  ReplayServerOptions options;
  ReplayPorts ports;
  std::size_t staging_capacity = 0;
  std::size_t low_watermark = 0;
  bool counts_staged = false;  // replay.flow_counts_staged
  transport::ChunkLimits limits;
  std::unique_ptr<ReplayTable> table;
  std::unique_ptr<RateLimiter> limiter;

  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> chunks_received{0}, chunks_stored{0}, chunks_rejected{0};
  std::atomic<std::uint64_t> rejected_by_reason[static_cast<int>(ChunkRejectReason::kCount)] = {};
  std::atomic<std::uint64_t> chunks_missing{0};  // sequence gaps per actor (should stay 0)
  std::unordered_map<std::uint32_t, std::uint64_t> next_sequence;  // chunk source's thread only
  // Where every chunk went (chunk_ledger.h). The inserter holds ledger_mu across a table
  // insert and its ledger entry, so a snapshot (taken under ledger_mu) sees both or neither.
  mutable std::mutex ledger_mu;
  ChunkLedger ledger;  // guarded by ledger_mu
  // Stopping: inserts no longer wait for the rate limiter; chunks still arriving are staged
  // and inserted behind the rest.
  std::atomic<bool> draining{false};
  std::atomic<std::uint64_t> snapshots_written{0}, snapshot_failures{0};
  bool restored = false;
  mutable std::mutex log_mu;
  std::string last_rejection;  // guarded by log_mu

  // Staging queue: the chunk source's thread pushes, the inserter pops. A rejected chunk is
  // staged as a tombstone (frames dropped) so that the ledger sees each actor's chunks in
  // arrival order.
  struct Staged {
    transport::TrajectoryChunk chunk;
    bool rejected = false;
  };
  std::unique_ptr<Queue<Staged>> staging;
  // Chunks pushed and not yet inserted: those queued and the one the inserter holds while
  // it awaits the limiter. This is what the flow state admits against.
  std::atomic<std::uint64_t> staged{0}, max_staged{0};
  std::atomic<std::uint64_t> window_max_staged{0};  // largest since the last status line
  std::atomic<std::uint64_t> staging_full_waits{0}, staging_full_blocked_ns{0}, chunks_discarded{0};

  // Flow thread wake-ups.
  std::mutex flow_mu;
  std::condition_variable flow_cv;
  bool flow_dirty = false;  // guarded by flow_mu
  std::atomic<bool> flow_accepting{false};
  // Longest interval between two flow publications (heartbeat flow_heartbeat): past the
  // actors' stale_after (3 s) they stop trusting "not accepting" and write anyway.
  std::atomic<std::uint64_t> flow_max_gap_ms{0};

  std::thread inserter_thread, flow_thread;
  bool ports_started = false;

  ~Impl() { Shutdown(); }

  // Stops every thread (idempotent): delivery stops, and everything staged is inserted
  // without waiting for the rate limiter, so the final snapshot keeps it; only a chunk the
  // table refuses is discarded.
  void Shutdown() {
    stopping = true;
    draining = true;
    if (limiter) limiter->Cancel();
    PokeFlow();
    // The inserter no longer waits, so a source thread blocked on a full staging queue is
    // released and its Stop returns.
    if (ports.chunks) ports.chunks->Stop();
    if (ports.samples) ports.samples->Stop();
    if (staging) staging->Close();
    if (inserter_thread.joinable()) inserter_thread.join();
    if (flow_thread.joinable()) flow_thread.join();
  }

  void PokeFlow() {
    {
      std::lock_guard<std::mutex> lock(flow_mu);
      flow_dirty = true;
    }
    flow_cv.notify_one();
  }

  // The chunk source's thread: validate, then stage. Blocks only while the staging queue is
  // full; a chunk counts as staged from here on, so the flow state never undercounts.
  void OnChunk(transport::TrajectoryChunk&& chunk) {
    chunks_received.fetch_add(1);
    auto [it, fresh] = next_sequence.try_emplace(chunk.actor_id, 0);
    if (chunk.sequence > it->second) chunks_missing.fetch_add(chunk.sequence - it->second);
    it->second = std::max(it->second, chunk.sequence + 1);

    ChunkRejectReason reason;
    Status s = transport::ValidateChunk(chunk, limits, &reason);
    const bool rejected = !s.ok();
    if (rejected) {
      Reject(reason, "actor " + std::to_string(chunk.actor_id) + " " + s.message());
      transport::TrajectoryChunk tombstone;
      tombstone.actor_id = chunk.actor_id;
      tombstone.sequence = chunk.sequence;
      chunk = std::move(tombstone);
    }
    Staged item{std::move(chunk), rejected};
    const std::uint64_t now_staged = staged.fetch_add(1) + 1;
    if (now_staged > max_staged.load()) max_staged = now_staged;
    if (now_staged > window_max_staged.load()) window_max_staged = now_staged;
    if (!staging->TryPush(&item)) {  // actors ignored the flow state: last resort
      staging_full_waits.fetch_add(1);
      const auto t0 = Clock::now();
      const bool pushed = staging->Push(&item);
      staging_full_blocked_ns.fetch_add(NanosSince(t0));
      if (!pushed) {  // closed: the server stopped while this chunk waited
        staged.fetch_sub(1);
        std::lock_guard<std::mutex> ledger_lock(ledger_mu);
        if (!item.rejected) chunks_discarded.fetch_add(1);
        ledger.Account(item.chunk.actor_id, item.chunk.sequence,
                       item.rejected ? ChunkFate::kRejected : ChunkFate::kDiscarded);
        return;
      }
    }
    PokeFlow();
  }

  // Inserter thread: each chunk waits for the limiter (not once draining), is inserted,
  // then stops counting as staged. Returns when the staging queue is closed and empty.
  void InserterLoop() {
    Staged item;
    while (staging->Pop(&item) == PopResult::kItem) {
      const transport::TrajectoryChunk& chunk = item.chunk;
      if (item.rejected) {
        std::lock_guard<std::mutex> ledger_lock(ledger_mu);
        ledger.Account(chunk.actor_id, chunk.sequence, ChunkFate::kRejected);
      } else {
        const int n = chunk.num_steps();
        while (!draining.load()) {
          Status w = limiter->AwaitCanInsert(n, kWaitSlice);
          if (w.ok() || w.code() == StatusCode::kCancelled) break;
        }
        std::lock_guard<std::mutex> ledger_lock(ledger_mu);
        if (table->Insert(chunk).ok()) {
          limiter->RecordInsert(n);
          chunks_stored.fetch_add(1);
          ledger.Account(chunk.actor_id, chunk.sequence, ChunkFate::kStored);
        } else if (draining.load()) {  // at a stop: counted as discarded
          chunks_discarded.fetch_add(1);
          ledger.Account(chunk.actor_id, chunk.sequence, ChunkFate::kDiscarded);
        } else {  // cannot happen after ValidateChunk; counted anyway
          Reject(ChunkRejectReason::kFieldSize, "table refused a validated chunk");
          ledger.Account(chunk.actor_id, chunk.sequence, ChunkFate::kRejected);
        }
      }
      staged.fetch_sub(1);
      PokeFlow();
    }
  }

  transport::FlowState CurrentFlow() const {
    transport::FlowState f;
    f.staged_chunks = static_cast<std::uint32_t>(staged.load());
    f.staging_capacity = static_cast<std::uint32_t>(staging_capacity);
    f.inserted_total = limiter->counters().inserted;
    f.accepting = !stopping.load() && !draining.load() &&
                  FlowAdmits(*limiter, f.staged_chunks, low_watermark, limits.max_steps, counts_staged);
    return f;
  }

  // Flow thread: publishes on every change of `accepting` and every flow_heartbeat.
  void FlowLoop() {
    bool published_any = false;
    Clock::time_point last_publish;
    std::string last_error;
    std::unique_lock<std::mutex> lock(flow_mu);
    for (;;) {
      flow_cv.wait_for(lock, options.flow_heartbeat, [&] { return flow_dirty; });
      flow_dirty = false;
      const bool final = stopping.load();
      lock.unlock();
      const transport::FlowState f = CurrentFlow();
      const auto now = Clock::now();
      if (final || !published_any || f.accepting != flow_accepting.load() ||
          now - last_publish >= options.flow_heartbeat) {
        Status ps = ports.link->PublishFlow(f);
        if (!ps.ok() && ps.message() != last_error) std::fprintf(stderr, "camrl replay: %s\n", ps.ToString().c_str());
        last_error = ps.ok() ? "" : ps.message();
        if (published_any) {
          const auto gap = static_cast<std::uint64_t>(
              std::chrono::duration_cast<std::chrono::milliseconds>(now - last_publish).count());
          if (gap > flow_max_gap_ms.load()) flow_max_gap_ms = gap;
        }
        flow_accepting = f.accepting;
        published_any = true;
        last_publish = now;
      }
      if (final) return;  // the last state says "not accepting"
      lock.lock();
    }
  }

  void Reject(ChunkRejectReason reason, const std::string& why) {
    chunks_rejected.fetch_add(1);
    rejected_by_reason[static_cast<int>(reason)].fetch_add(1);
    std::lock_guard<std::mutex> lock(log_mu);
    if (last_rejection != why) std::fprintf(stderr, "camrl replay: rejected chunk: %s\n", why.c_str());
    last_rejection = why;
  }

  Status OnSampleRequest(const transport::SampleRequest& request, transport::SampleBatch* reply) {
    for (;;) {
      Status s = limiter->AwaitSample(static_cast<int>(request.batch_size), kWaitSlice);
      if (s.ok()) break;
      if (s.code() == StatusCode::kCancelled) return s;
    }
    PokeFlow();  // the sample may have made room for an insert
    return table->Sample(request.batch_size, reply);
  }

  // Table + ledger at one instant, written atomically to `path`.
  Status Snapshot(const std::string& path) {
    std::string data;
    {
      std::lock_guard<std::mutex> ledger_lock(ledger_mu);
      data = table->EncodeSnapshot(ledger.Serialize());
    }
    Status s = ReplayTable::WriteSnapshotFile(path, data);
    (s.ok() ? snapshots_written : snapshot_failures).fetch_add(1);
    std::string().swap(data);
    // The heap keeps freed chunk buffers (tools/main.cc raises M_TRIM_THRESHOLD so that
    // ingest does not page-fault); give them back once per snapshot, so the replay's resident
    // size stays at table + snapshot + what is staged, not at its high-water mark.
    malloc_trim(0);
    return s;
  }

  std::string AccountingJson() {
    std::string ledger_json;
    IncarnationLedger t;
    {
      std::lock_guard<std::mutex> ledger_lock(ledger_mu);
      ledger_json = ledger.ToJson();
      t = ledger.Totals();
    }
    const auto lc = limiter->counters();
    char head[1024];
    std::snprintf(head, sizeof head,
                  "{\"insert_waits\": %llu, \"insert_blocked_s\": %.3f, \"sample_waits\": %llu, "
                  "\"sample_blocked_s\": %.3f, \"max_staged\": %llu, \"staging_capacity\": %llu, "
                  "\"flow_max_gap_ms\": %llu, "
                  "\"table_size\": %llu, \"table_capacity\": %u, \"frame_capacity\": %llu, "
                  "\"transitions_inserted\": %llu, \"transitions_sampled\": %llu, "
                  "\"chunks_received\": %llu, \"chunks_staged\": %llu, \"numbered\": %llu, \"stored\": %llu, "
                  "\"rejected\": %llu, \"discarded\": %llu, \"lost\": %llu, \"snapshots_written\": %llu, "
                  "\"restored_from_snapshot\": %s, \"ledger\": ",
                  (unsigned long long)lc.insert_waits, lc.insert_blocked_ns * 1e-9,
                  (unsigned long long)lc.sample_waits, lc.sample_blocked_ns * 1e-9,
                  (unsigned long long)max_staged.load(), (unsigned long long)staging_capacity,
                  (unsigned long long)flow_max_gap_ms.load(), (unsigned long long)table->size(), table->capacity(),
                  (unsigned long long)table->frame_capacity(), (unsigned long long)lc.inserted,
                  (unsigned long long)lc.sampled,
                  (unsigned long long)chunks_received.load(), (unsigned long long)staged.load(),
                  (unsigned long long)t.numbered, (unsigned long long)t.stored, (unsigned long long)t.rejected,
                  (unsigned long long)t.discarded, (unsigned long long)t.lost,
                  (unsigned long long)snapshots_written.load(), restored ? "true" : "false");
    return std::string(head) + ledger_json + "}\n";
  }

  void WriteAccounting() {
    if (options.accounting_path.empty()) return;
    const std::string tmp = options.accounting_path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (f == nullptr) return;
    const std::string json = AccountingJson();
    const bool ok = std::fwrite(json.data(), 1, json.size(), f) == json.size();
    if (std::fclose(f) == 0 && ok) std::rename(tmp.c_str(), options.accounting_path.c_str());
  }
};

ReplayServer::ReplayServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ReplayServer::~ReplayServer() { impl_->Shutdown(); }

StatusOr<std::unique_ptr<ReplayServer>> ReplayServer::Create(const ExperimentConfig& config,
                                                             const ReplayServerOptions& options, ReplayPorts ports) {
  if (ports.chunks == nullptr || ports.samples == nullptr || ports.link == nullptr) {
    return InvalidArgumentError("replay server: every port must be wired");
  }
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false));
  if (options.staging_chunks < 1) return InvalidArgumentError("replay service: staging_chunks must be at least 1");
  if (options.low_watermark < 0 || options.low_watermark > options.staging_chunks) {
    return InvalidArgumentError("replay service: low_watermark must be in [0, staging_chunks]");
  }
  if (options.flow_heartbeat.count() <= 0) return InvalidArgumentError("replay service: flow_heartbeat must be positive");
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->options = options;
  impl->ports = ports;
  impl->staging_capacity = static_cast<std::size_t>(options.staging_chunks);
  impl->low_watermark = options.low_watermark > 0 ? static_cast<std::size_t>(options.low_watermark)
                                                  : std::max<std::size_t>(1, impl->staging_capacity / 4);
  impl->staging = std::make_unique<Queue<Impl::Staged>>(impl->staging_capacity);
  const ReplayConfig& rc = config.replay();
  impl->limits.num_actions = config::NumActions(config);
  impl->limits.continuous_dim = 3;
  impl->limits.max_abs_action = env::NoisyActionBound(config.actor().clip_noisy_action());
  impl->limits.max_steps = static_cast<int>(rc.chunk_length());
  impl->counts_staged = rc.flow_counts_staged();

  ReplayTableOptions to;
  to.capacity = rc.capacity();
  to.max_chunk_steps = static_cast<int>(rc.chunk_length());
  to.action_dim = static_cast<std::uint32_t>(config::ActionDim(config));
  to.seed = rc.seed();
  CAMRL_ASSIGN_OR_RETURN(impl->table, ReplayTable::Create(to));

  RateLimiterOptions lo;
  lo.min_size_to_sample = rc.min_size_to_sample();
  lo.samples_per_insert = rc.samples_per_insert();
  lo.error_buffer = rc.error_buffer();
  lo.max_insert = static_cast<int>(rc.chunk_length());
  lo.max_sample = static_cast<int>(config.learner().batch());
  CAMRL_ASSIGN_OR_RETURN(impl->limiter, RateLimiter::Create(lo));
  if (!rc.snapshot_path().empty() && access(rc.snapshot_path().c_str(), F_OK) == 0) {
    std::string extra;
    CAMRL_RETURN_IF_ERROR(impl->table->RestoreSnapshot(rc.snapshot_path(), &extra));
    if (!extra.empty()) {
      StatusOr<ChunkLedger> ledger = ChunkLedger::Parse(extra);
      if (!ledger.ok()) return ledger.status().WithContext("replay snapshot " + rc.snapshot_path());
      impl->ledger = std::move(*ledger);
    }
    impl->ledger.CountRestore();
    impl->restored = true;
    const auto tc = impl->table->counters();
    impl->limiter->RestoreCounts(tc.inserted, tc.sampled);
    const IncarnationLedger t = impl->ledger.Totals();
    std::printf("camrl replay: restored %llu transitions from %s (inserted %llu, sampled %llu; chunks numbered=%llu "
                "stored %llu, rejected %llu, lost before %llu); sampling resumes at once\n",
                static_cast<unsigned long long>(impl->table->size()), rc.snapshot_path().c_str(),
                static_cast<unsigned long long>(tc.inserted), static_cast<unsigned long long>(tc.sampled),
                static_cast<unsigned long long>(t.numbered), static_cast<unsigned long long>(t.stored), static_cast<unsigned long long>(t.rejected),
                static_cast<unsigned long long>(t.lost));
    std::fflush(stdout);
  }

  Impl* raw = impl.get();
  impl->inserter_thread = std::thread([raw] { raw->InserterLoop(); });
  impl->flow_thread = std::thread([raw] { raw->FlowLoop(); });
  // From here a failure must stop the threads: the Impl's destructor does.
  CAMRL_RETURN_IF_ERROR(ports.samples->Start([raw](const transport::SampleRequest& r, transport::SampleBatch* out) {
    return raw->OnSampleRequest(r, out);
  }));
  CAMRL_RETURN_IF_ERROR(ports.chunks->Start([raw](transport::TrajectoryChunk&& c) { raw->OnChunk(std::move(c)); }));
  return std::unique_ptr<ReplayServer>(new ReplayServer(std::move(impl)));
}

StatValues ReplayServer::Stats() const {
  const Impl& s = *impl_;
  const auto lc = s.limiter->counters();
  const auto tc = s.table->counters();
  std::vector<std::pair<std::string, double>> v = {
      {stats::replay::kChunksReceived.name, double(s.chunks_received.load())},
      {stats::replay::kChunksStored.name, double(s.chunks_stored.load())},
      {stats::replay::kChunksRejected.name, double(s.chunks_rejected.load())},
      {stats::replay::kChunksMissing.name, double(s.chunks_missing.load())},
      {stats::replay::kTransitionsInserted.name, double(tc.inserted)},
      {stats::replay::kTransitionsEvicted.name, double(tc.evicted)},
      {stats::replay::kTransitionsSampled.name, double(tc.sampled)},
      {stats::replay::kSize.name, double(s.table->size())},
      {stats::replay::kCapacity.name, double(s.table->capacity())},
      {stats::replay::kInsertWaits.name, double(lc.insert_waits)},
      {stats::replay::kSampleWaits.name, double(lc.sample_waits)},
      {stats::replay::kInsertBlockedS.name, lc.insert_blocked_ns * 1e-9},
      {stats::replay::kSampleBlockedS.name, lc.sample_blocked_ns * 1e-9},
      {stats::replay::kChunksStaged.name, double(s.staged.load())},
      {stats::replay::kMaxStaged.name, double(s.max_staged.load())},
      {stats::replay::kStagingCapacity.name, double(s.staging_capacity)},
      {stats::replay::kStagingFullWaits.name, double(s.staging_full_waits.load())},
      {stats::replay::kStagingFullBlockedS.name, s.staging_full_blocked_ns.load() * 1e-9},
      {stats::replay::kChunksDiscardedAtStop.name, double(s.chunks_discarded.load())},
      {stats::replay::kFlowAccepting.name, s.flow_accepting.load() ? 1.0 : 0.0},
      {stats::replay::kFlowPublished.name, double(s.ports.link->flow_published())},
      {stats::replay::kFlowMaxGapMs.name, double(s.flow_max_gap_ms.load())},
      {stats::replay::kSnapshotsWritten.name, double(s.snapshots_written.load())},
      {stats::replay::kSnapshotFailures.name, double(s.snapshot_failures.load())},
  };
  {
    std::lock_guard<std::mutex> ledger_lock(s.ledger_mu);
    const IncarnationLedger t = s.ledger.Totals();
    v.push_back({stats::replay::kLedgerNumbered.name, double(t.numbered)});
    v.push_back({stats::replay::kLedgerStored.name, double(t.stored)});
    v.push_back({stats::replay::kLedgerRejected.name, double(t.rejected)});
    v.push_back({stats::replay::kLedgerDiscarded.name, double(t.discarded)});
    v.push_back({stats::replay::kChunksLostSinceSnapshot.name, double(t.lost)});
    v.push_back({stats::replay::kSnapshotRestores.name, double(s.ledger.restores())});
  }
  for (const auto& kv : s.ports.samples->Counters()) v.push_back(kv);
  for (int r = 1; r < static_cast<int>(ChunkRejectReason::kCount); ++r) {
    v.push_back({std::string("rejected_") + transport::ChunkRejectReasonName(static_cast<ChunkRejectReason>(r)),
                 double(s.rejected_by_reason[r].load())});
  }
  return v;
}

Status ReplayServer::Run(const std::atomic<bool>* stop) {
  Impl& s = *impl_;
  const auto period = std::chrono::duration_cast<milliseconds>(
      std::chrono::duration<double>(s.config.replay().stats_every_s()));
  auto next = std::chrono::steady_clock::now();
  const std::string& snapshot = s.config.replay().snapshot_path();
  const auto snapshot_period = std::chrono::seconds(s.config.replay().snapshot_every_s());
  auto next_snapshot = next + snapshot_period;
  auto next_accounting = next;
  const auto started = next;
  auto next_status = next + s.options.status_every;
  std::string why = "signal";
  for (;;) {
    if (stop && stop->load()) break;
    if (s.ports.link->stop_requested()) {
      why = s.ports.link->stop_reason();
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= next) {
      Status ps = s.ports.link->PublishStats(Stats());
      if (!ps.ok()) std::fprintf(stderr, "camrl replay: %s\n", ps.ToString().c_str());
      next = now + period;
    }
    if (!snapshot.empty() && snapshot_period.count() > 0 && now >= next_snapshot) {
      Status ss = s.Snapshot(snapshot);
      if (!ss.ok()) std::fprintf(stderr, "camrl replay: %s\n", ss.ToString().c_str());
      next_snapshot = std::chrono::steady_clock::now() + snapshot_period;
    }
    if (now >= next_accounting) {
      s.WriteAccounting();
      next_accounting = now + std::max(period, milliseconds(250));
    }
    if (s.options.status_every.count() > 0 && now >= next_status) {
      const ReplayTable::Counters tc = s.table->counters();
      const std::uint64_t staged_now = s.staged.load();
      std::printf("camrl replay: %.0f s: table %llu/%u, inserted %llu, sampled %llu, staged %llu "
                  "(at most %llu since the last line, %llu in the run), longest flow gap %llu ms\n",
                  std::chrono::duration<double>(now - started).count(),
                  static_cast<unsigned long long>(s.table->size()), s.table->capacity(),
                  static_cast<unsigned long long>(tc.inserted), static_cast<unsigned long long>(tc.sampled),
                  static_cast<unsigned long long>(staged_now),
                  static_cast<unsigned long long>(s.window_max_staged.exchange(staged_now)),
                  static_cast<unsigned long long>(s.max_staged.load()),
                  static_cast<unsigned long long>(s.flow_max_gap_ms.load()));
      std::fflush(stdout);
      next_status = now + s.options.status_every;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  // Stop waiting for the rate limiter, but keep taking what actors still send until they are
  // gone or options.drain_timeout passes; Shutdown inserts everything staged, so the final
  // snapshot holds it and no chunk goes unaccounted.
  s.draining = true;
  s.limiter->Cancel();
  s.PokeFlow();
  const auto drain_until = std::chrono::steady_clock::now() + s.options.drain_timeout;
  while (s.ports.chunks->connected_writers() > 0 && std::chrono::steady_clock::now() < drain_until) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  s.Shutdown();
  (void)s.ports.link->PublishStats(Stats());
  if (!snapshot.empty()) CAMRL_RETURN_IF_ERROR(s.Snapshot(snapshot));
  s.WriteAccounting();
  std::printf("camrl replay: stopped (%s): %llu chunks received, %llu stored, %llu rejected, %llu missing, "
              "%llu discarded at stop, %llu staging-full waits\n",
              why.c_str(), static_cast<unsigned long long>(s.chunks_received.load()),
              static_cast<unsigned long long>(s.chunks_stored.load()),
              static_cast<unsigned long long>(s.chunks_rejected.load()),
              static_cast<unsigned long long>(s.chunks_missing.load()),
              static_cast<unsigned long long>(s.chunks_discarded.load()),
              static_cast<unsigned long long>(s.staging_full_waits.load()));
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace camrl::replay
