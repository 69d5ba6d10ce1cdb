#include "actor/inproc_ports.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <utility>

#include "common/messages/validate.h"

namespace camrl::actor {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::uint64_t NanosSince(Clock::time_point t0) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}

class InprocChunkSink final : public ChunkSink {
 public:
  InprocChunkSink(transport::InprocHub* hub, std::uint32_t actor_id) : hub_(hub), actor_id_(actor_id) {
    hub_->AttachWriter();
  }
  ~InprocChunkSink() override { hub_->DetachWriter(); }

  bool WaitForReader(milliseconds timeout) override { return hub_->WaitForReplay(timeout); }

  Status Write(transport::TrajectoryChunk* chunk, const std::atomic<bool>* cancel) override {
    chunk->actor_id = actor_id_;
    chunk->sequence = next_sequence_;
    // A full queue is the replay pushing back: retried in slices, each counted as the DDS
    // writer counts a timed-out write, so a stop is honoured while it lasts.
    while (!hub_->chunks().PushFor(chunk, milliseconds(50))) {
      if (hub_->chunks().closed()) return UnavailableError("the in-process replay is gone");
      write_timeouts_.fetch_add(1);
      if (cancel != nullptr && cancel->load()) return CancelledError("chunk write cancelled");
    }
    ++next_sequence_;
    chunks_written_.fetch_add(1);
    return Status::Ok();
  }

  Status Flush(milliseconds timeout) override {
    if (hub_->WaitTaken(actor_id_, next_sequence_, timeout)) return Status::Ok();
    return DeadlineExceededError("the replay has not taken every chunk of actor " + std::to_string(actor_id_));
  }

  Counters counters() const override { return {chunks_written_.load(), write_timeouts_.load()}; }

 private:
  transport::InprocHub* hub_;
  std::uint32_t actor_id_;
  std::uint64_t next_sequence_ = 0;  // the loop thread's only
  std::atomic<std::uint64_t> chunks_written_{0}, write_timeouts_{0};
};

// Validates each new version once, as the DDS subscriber does on receipt.
class InprocWeightsSource final : public WeightsSource {
 public:
  InprocWeightsSource(transport::InprocHub* hub, std::uint64_t hash) : hub_(hub), hash_(hash) {}

  std::shared_ptr<const transport::Weights> PollNewer(std::uint64_t have) const override {
    return Checked(hub_->NewestWeights(), have);
  }
  std::shared_ptr<const transport::Weights> WaitForNewer(std::uint64_t have, milliseconds timeout) const override {
    if (auto w = PollNewer(have)) return w;
    // Past versions already refused, too.
    return Checked(hub_->WaitForWeights(std::max(have, VersionSeen()), timeout), have);
  }
  Counters counters() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return counters_;
  }

 private:
  std::uint64_t VersionSeen() const {
    std::lock_guard<std::mutex> lock(mu_);
    return seen_version_;
  }
  std::shared_ptr<const transport::Weights> Checked(std::shared_ptr<const transport::Weights> w,
                                                    std::uint64_t have) const {
    std::lock_guard<std::mutex> lock(mu_);
    if (w != nullptr && w->version > seen_version_) {
      seen_version_ = w->version;
      Status v = transport::ValidateWeights(*w, hash_, std::size_t{256} << 20);
      if (v.ok()) {
        ++counters_.received;
        good_ = w;
      } else {
        ++counters_.rejected;
      }
    }
    if (good_ != nullptr && good_->version > have) return good_;
    return nullptr;
  }

  transport::InprocHub* hub_;
  std::uint64_t hash_;
  mutable std::mutex mu_;
  mutable std::uint64_t seen_version_ = 0;                 // guarded by mu_
  mutable std::shared_ptr<const transport::Weights> good_;  // guarded by mu_: newest valid
  mutable Counters counters_;                               // guarded by mu_
};

class InprocFlowGate final : public FlowGate {
 public:
  explicit InprocFlowGate(transport::InprocHub* hub) : hub_(hub) {}
  bool WaitUntilAccepting(milliseconds timeout) override {
    const auto t0 = Clock::now();
    const transport::InprocHub::FlowWait w = hub_->WaitUntilAccepting(timeout);
    blocked_ns_.fetch_add(NanosSince(t0));
    if (w == transport::InprocHub::FlowWait::kHeld) return false;
    if (w == transport::InprocHub::FlowWait::kNoReplay && hub_->NewestFlow().has_value()) bypassed_.fetch_add(1);
    return true;
  }
  Counters counters() const override { return {blocked_ns_.load(), bypassed_.load()}; }

 private:
  transport::InprocHub* hub_;
  std::atomic<std::uint64_t> blocked_ns_{0}, bypassed_{0};
};

class InprocStatsPort final : public StatsPort {
 public:
  InprocStatsPort(transport::InprocHub* hub, std::uint32_t id) : hub_(hub), id_(id) {}
  Status Publish(const std::vector<std::pair<std::string, double>>& values) override {
    hub_->PublishStats("actor", id_, values);
    return Status::Ok();
  }
  std::vector<transport::RoleStats> Latest() const override { return hub_->LatestStats(); }

 private:
  transport::InprocHub* hub_;
  std::uint32_t id_;
};

class InprocStopToken final : public StopToken {
 public:
  explicit InprocStopToken(transport::InprocHub* hub) : hub_(hub) {}
  bool stop_requested() const override { return hub_->stop_requested(); }
  bool WaitForStop(milliseconds timeout) const override { return hub_->WaitForStop(timeout); }

 private:
  transport::InprocHub* hub_;
};

}  // namespace

struct InprocActorPorts::Impl {
  Impl(transport::InprocHub* hub, std::uint32_t id, std::uint64_t hash)
      : chunks(hub, id), weights(hub, hash), flow(hub), stats(hub, id), stop(hub) {}
  InprocChunkSink chunks;
  InprocWeightsSource weights;
  InprocFlowGate flow;
  InprocStatsPort stats;
  InprocStopToken stop;
};

InprocActorPorts::InprocActorPorts(transport::InprocHub* hub, std::uint32_t actor_id, std::uint64_t hash)
    : impl_(std::make_unique<Impl>(hub, actor_id, hash)) {}
InprocActorPorts::~InprocActorPorts() = default;

ActorPorts InprocActorPorts::ports() {
  return ActorPorts{&impl_->chunks, &impl_->weights, &impl_->flow, &impl_->stats, &impl_->stop};
}

}  // namespace camrl::actor
