#include "replay/replay_service.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "common/config/config.h"
#include "common/env/env.h"  // NoisyActionBound (constexpr; nothing to link)
#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/flow_channel.h"
#include "common/transport/participant.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"
#include "common/messages/validate.h"
#include "replay/chunk_ledger.h"
#include "replay/rate_limiter.h"
#include "replay/replay_table.h"

namespace camrl::replay {

using std::chrono::milliseconds;
using transport::ChunkRejectReason;

namespace {
constexpr milliseconds kWaitSlice{200};  // limiter and staging waits are sliced so stop is noticed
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

struct ReplayService::Impl {
  ExperimentConfig config;
  ReplayServiceOptions options;
  std::size_t staging_capacity = 0;
  std::size_t low_watermark = 0;
  bool counts_staged = false;  // replay.flow_counts_staged
  transport::ChunkLimits limits;
  std::unique_ptr<ReplayTable> table;
  std::unique_ptr<RateLimiter> limiter;
  std::unique_ptr<transport::Participant> participant;
  std::unique_ptr<transport::StatsPublisher> stats;
  std::unique_ptr<transport::ControlChannel> control;
  std::unique_ptr<transport::FlowPublisher> flow;

  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> chunks_received{0}, chunks_stored{0}, chunks_rejected{0};
  std::atomic<std::uint64_t> rejected_by_reason[static_cast<int>(ChunkRejectReason::kCount)] = {};
  std::atomic<std::uint64_t> chunks_missing{0};  // sequence gaps per actor (should stay 0)
  std::unordered_map<std::uint32_t, std::uint64_t> next_sequence;  // reader thread only
  // Where every chunk went (chunk_ledger.h). The inserter holds ledger_mu across a table
  // insert and its ledger entry, so a snapshot (taken under ledger_mu) sees both or neither.
  mutable std::mutex ledger_mu;
  ChunkLedger ledger;  // guarded by ledger_mu
  std::atomic<bool> draining{false};  // stopping: chunks still arriving are discarded, counted
  std::atomic<std::uint64_t> snapshots_written{0}, snapshot_failures{0};
  bool restored = false;
  mutable std::mutex log_mu;
  std::string last_rejection;  // guarded by log_mu

  // Staging queue: the reader thread pushes, the inserter reads the front in place and
  // pops it once inserted (deque push_back keeps references to elements valid).
  std::mutex staging_mu;
  std::condition_variable chunk_cv;  // inserter: a chunk was staged, or stopping
  std::condition_variable space_cv;  // reader: a slot was freed, or stopping
  // A rejected chunk stays in the queue as a tombstone (frames dropped) so that the ledger
  // sees each actor's chunks in arrival order.
  struct Staged {
    transport::TrajectoryChunk chunk;
    bool rejected = false;
  };
  std::deque<Staged> staging;  // guarded by staging_mu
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
  // Threads last: destroyed (joined) first.
  std::unique_ptr<transport::SampleServer> server;
  std::unique_ptr<transport::ChunkReader> reader;

  ~Impl() { Shutdown(); }

  // Stops every thread (idempotent); staged chunks left over are counted as discarded.
  void Shutdown() {
    stopping = true;
    if (limiter) limiter->Cancel();
    { std::lock_guard<std::mutex> lock(staging_mu); }
    chunk_cv.notify_all();
    space_cv.notify_all();
    PokeFlow();
    reader.reset();
    server.reset();
    if (inserter_thread.joinable()) inserter_thread.join();
    if (flow_thread.joinable()) flow_thread.join();
    // Chunks still staged (waiting for the rate limiter) go into the table anyway, so the
    // final snapshot keeps them; only a chunk the table refuses is discarded.
    std::lock_guard<std::mutex> lock(staging_mu);
    std::lock_guard<std::mutex> ledger_lock(ledger_mu);
    for (const Staged& st : staging) {
      ChunkFate fate = ChunkFate::kRejected;
      if (!st.rejected) {
        fate = table && table->Insert(st.chunk).ok() ? ChunkFate::kStored : ChunkFate::kDiscarded;
        if (fate == ChunkFate::kStored) {
          limiter->RecordInsert(st.chunk.num_steps());
          chunks_stored.fetch_add(1);
        } else {
          chunks_discarded.fetch_add(1);
        }
      }
      ledger.Account(st.chunk.actor_id, st.chunk.sequence, fate);
    }
    staging.clear();
    staged = 0;
  }

  void PokeFlow() {
    {
      std::lock_guard<std::mutex> lock(flow_mu);
      flow_dirty = true;
    }
    flow_cv.notify_one();
  }

  // Reader thread: validate, then stage. Blocks only while the staging queue is full.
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
    if (draining.load()) {  // stopping: no more waiting for the rate limiter
      std::lock_guard<std::mutex> lock(staging_mu);
      // Staged behind the rest; Shutdown inserts them all, in arrival order.
      staging.push_back({std::move(chunk), rejected});
      staged = staging.size();
      return;
    }
    {
      std::unique_lock<std::mutex> lock(staging_mu);
      if (staging.size() >= staging_capacity) {  // actors ignored the flow state: last resort
        staging_full_waits.fetch_add(1);
        const auto t0 = Clock::now();
        while (staging.size() >= staging_capacity && !stopping.load()) space_cv.wait_for(lock, kWaitSlice);
        staging_full_blocked_ns.fetch_add(NanosSince(t0));
      }
      staging.push_back({std::move(chunk), rejected});
      staged = staging.size();
      if (staging.size() > max_staged.load()) max_staged = staging.size();
      if (staging.size() > window_max_staged.load()) window_max_staged = staging.size();
    }
    chunk_cv.notify_one();
    PokeFlow();
  }

  // Inserter thread: the front chunk waits for the limiter, is inserted, then popped.
  void InserterLoop() {
    for (;;) {
      const Staged* item = nullptr;
      {
        std::unique_lock<std::mutex> lock(staging_mu);
        chunk_cv.wait(lock, [&] { return stopping.load() || draining.load() || !staging.empty(); });
        if (stopping.load() || draining.load()) return;
        item = &staging.front();
      }
      const transport::TrajectoryChunk* chunk = &item->chunk;
      if (item->rejected) {
        std::lock_guard<std::mutex> ledger_lock(ledger_mu);
        ledger.Account(chunk->actor_id, chunk->sequence, ChunkFate::kRejected);
      } else {
        const int n = chunk->num_steps();
        for (;;) {
          Status w = limiter->AwaitCanInsert(n, kWaitSlice);
          if (w.ok()) break;
          if (w.code() == StatusCode::kCancelled || stopping.load() || draining.load()) return;  // left staged: discarded
        }
        std::lock_guard<std::mutex> ledger_lock(ledger_mu);
        if (table->Insert(*chunk).ok()) {
          limiter->RecordInsert(n);
          chunks_stored.fetch_add(1);
          ledger.Account(chunk->actor_id, chunk->sequence, ChunkFate::kStored);
        } else {  // cannot happen after ValidateChunk; counted anyway
          Reject(ChunkRejectReason::kFieldSize, "table refused a validated chunk");
          ledger.Account(chunk->actor_id, chunk->sequence, ChunkFate::kRejected);
        }
      }
      {
        std::lock_guard<std::mutex> lock(staging_mu);
        staging.pop_front();
        staged = staging.size();
      }
      space_cv.notify_one();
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
        Status ps = flow->Publish(f);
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

ReplayService::ReplayService(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ReplayService::~ReplayService() { impl_->Shutdown(); }

StatusOr<std::unique_ptr<ReplayService>> ReplayService::Create(const ExperimentConfig& config,
                                                               const ReplayServiceOptions& options) {
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false));
  if (options.staging_chunks < 1) return InvalidArgumentError("replay service: staging_chunks must be at least 1");
  if (options.low_watermark < 0 || options.low_watermark > options.staging_chunks) {
    return InvalidArgumentError("replay service: low_watermark must be in [0, staging_chunks]");
  }
  if (options.flow_heartbeat.count() <= 0) return InvalidArgumentError("replay service: flow_heartbeat must be positive");
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->options = options;
  impl->staging_capacity = static_cast<std::size_t>(options.staging_chunks);
  impl->low_watermark = options.low_watermark > 0 ? static_cast<std::size_t>(options.low_watermark)
                                                  : std::max<std::size_t>(1, impl->staging_capacity / 4);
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

  CAMRL_ASSIGN_OR_RETURN(transport::Participant p, transport::Participant::Create(config.domain_id(), config.name()));
  impl->participant = std::make_unique<transport::Participant>(p);
  CAMRL_ASSIGN_OR_RETURN(impl->stats, transport::StatsPublisher::Create(p, "replay", 0));
  CAMRL_ASSIGN_OR_RETURN(impl->control, transport::ControlChannel::Create(p));
  CAMRL_ASSIGN_OR_RETURN(impl->flow, transport::FlowPublisher::Create(p));
  Impl* raw = impl.get();
  impl->inserter_thread = std::thread([raw] { raw->InserterLoop(); });
  impl->flow_thread = std::thread([raw] { raw->FlowLoop(); });
  transport::SampleServerOptions so;
  so.max_batch = 4096;
  CAMRL_ASSIGN_OR_RETURN(impl->server,
                         transport::SampleServer::Create(p, so, [raw](const transport::SampleRequest& r,
                                                                      transport::SampleBatch* out) {
                           return raw->OnSampleRequest(r, out);
                         }));
  transport::ChunkReaderOptions ro;
  ro.max_queued_chunks = 64;
  CAMRL_ASSIGN_OR_RETURN(impl->reader, transport::ChunkReader::Create(p, ro, [raw](transport::TrajectoryChunk&& c) {
                           raw->OnChunk(std::move(c));
                         }));
  return std::unique_ptr<ReplayService>(new ReplayService(std::move(impl)));
}

std::vector<std::pair<std::string, double>> ReplayService::Stats() const {
  const Impl& s = *impl_;
  const auto lc = s.limiter->counters();
  const auto tc = s.table->counters();
  std::vector<std::pair<std::string, double>> v = {
      {"chunks_received", double(s.chunks_received.load())},
      {"chunks_stored", double(s.chunks_stored.load())},
      {"chunks_rejected", double(s.chunks_rejected.load())},
      {"chunks_missing", double(s.chunks_missing.load())},
      {"transitions_inserted", double(tc.inserted)},
      {"transitions_evicted", double(tc.evicted)},
      {"transitions_sampled", double(tc.sampled)},
      {"size", double(s.table->size())},
      {"capacity", double(s.table->capacity())},
      {"insert_waits", double(lc.insert_waits)},
      {"sample_waits", double(lc.sample_waits)},
      {"insert_blocked_s", lc.insert_blocked_ns * 1e-9},
      {"sample_blocked_s", lc.sample_blocked_ns * 1e-9},
      {"chunks_staged", double(s.staged.load())},
      {"max_staged", double(s.max_staged.load())},
      {"staging_capacity", double(s.staging_capacity)},
      {"staging_full_waits", double(s.staging_full_waits.load())},
      {"staging_full_blocked_s", s.staging_full_blocked_ns.load() * 1e-9},
      {"chunks_discarded_at_stop", double(s.chunks_discarded.load())},
      {"flow_accepting", s.flow_accepting.load() ? 1.0 : 0.0},
      {"flow_published", double(s.flow ? s.flow->published() : 0)},
      {"flow_max_gap_ms", double(s.flow_max_gap_ms.load())},
      {"snapshots_written", double(s.snapshots_written.load())},
      {"snapshot_failures", double(s.snapshot_failures.load())},
  };
  {
    std::lock_guard<std::mutex> ledger_lock(s.ledger_mu);
    const IncarnationLedger t = s.ledger.Totals();
    v.push_back({"ledger_numbered", double(t.numbered)});
    v.push_back({"ledger_stored", double(t.stored)});
    v.push_back({"ledger_rejected", double(t.rejected)});
    v.push_back({"ledger_discarded", double(t.discarded)});
    v.push_back({"chunks_lost_since_snapshot", double(t.lost)});
    v.push_back({"snapshot_restores", double(s.ledger.restores())});
  }
  if (s.server) {
    const auto sc = s.server->counters();
    v.push_back({"sample_requests", double(sc.requests)});
    v.push_back({"sample_requests_rejected", double(sc.rejected)});
    v.push_back({"sample_requests_duplicate", double(sc.duplicates)});
    v.push_back({"sample_replies", double(sc.replies)});
  }
  for (int r = 1; r < static_cast<int>(ChunkRejectReason::kCount); ++r) {
    v.push_back({std::string("rejected_") + transport::ChunkRejectReasonName(static_cast<ChunkRejectReason>(r)),
                 double(s.rejected_by_reason[r].load())});
  }
  return v;
}

Status ReplayService::Run(const std::atomic<bool>* stop) {
  Impl& s = *impl_;
  std::printf("camrl replay: serving experiment '%s' on DDS domain %u (capacity %u, min size %u, "
              "samples/insert %g)\n",
              s.config.name().c_str(), s.config.domain_id(), s.config.replay().capacity(),
              s.config.replay().min_size_to_sample(), s.config.replay().samples_per_insert());
  std::fflush(stdout);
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
    if (s.control->stop_requested()) {
      why = "control topic: " + s.control->stop_reason();
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= next) {
      Status ps = s.stats->Publish(Stats());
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
  s.chunk_cv.notify_all();
  s.limiter->Cancel();
  s.PokeFlow();
  const auto drain_until = std::chrono::steady_clock::now() + s.options.drain_timeout;
  while (s.reader && s.reader->matched_writers() > 0 && std::chrono::steady_clock::now() < drain_until) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  s.Shutdown();
  (void)s.stats->Publish(Stats());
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
