#include "actor/dds_ports.h"

#include <utility>

#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/flow_channel.h"
#include "common/transport/stats_channel.h"
#include "common/transport/weights_channel.h"

namespace camrl::actor {
namespace {

class DdsChunkSink final : public ChunkSink {
 public:
  explicit DdsChunkSink(std::unique_ptr<transport::ChunkWriter> w) : writer_(std::move(w)) {}
  bool WaitForReader(std::chrono::milliseconds timeout) override { return writer_->WaitForReader(timeout); }
  Status Write(transport::TrajectoryChunk* chunk, const std::atomic<bool>* cancel) override {
    return writer_->Write(chunk, cancel);
  }
  Status Flush(std::chrono::milliseconds timeout) override { return writer_->Flush(timeout); }
  Counters counters() const override {
    const auto c = writer_->counters();
    return {c.chunks_written, c.write_timeouts};
  }

 private:
  std::unique_ptr<transport::ChunkWriter> writer_;
};

class DdsWeightsSource final : public WeightsSource {
 public:
  explicit DdsWeightsSource(std::unique_ptr<transport::WeightsSubscriber> s) : sub_(std::move(s)) {}
  std::shared_ptr<const transport::Weights> PollNewer(std::uint64_t have) const override {
    return sub_->PollNewer(have);
  }
  std::shared_ptr<const transport::Weights> WaitForNewer(std::uint64_t have,
                                                         std::chrono::milliseconds timeout) const override {
    return sub_->WaitForNewer(have, timeout);
  }
  Counters counters() const override {
    const auto c = sub_->counters();
    return {c.received, c.rejected};
  }

 private:
  std::unique_ptr<transport::WeightsSubscriber> sub_;
};

class DdsFlowGate final : public FlowGate {
 public:
  explicit DdsFlowGate(std::unique_ptr<transport::FlowSubscriber> s) : sub_(std::move(s)) {}
  bool WaitUntilAccepting(std::chrono::milliseconds timeout) override { return sub_->WaitUntilAccepting(timeout); }
  Counters counters() const override {
    const auto c = sub_->counters();
    return {c.blocked_ns, c.bypassed};
  }

 private:
  std::unique_ptr<transport::FlowSubscriber> sub_;
};

class DdsStatsPort final : public StatsPort {
 public:
  Status Publish(const std::vector<std::pair<std::string, double>>& values) override { return out->Publish(values); }
  std::vector<transport::RoleStats> Latest() const override { return in->Latest(); }
  std::unique_ptr<transport::StatsPublisher> out;
  std::unique_ptr<transport::StatsSubscriber> in;
};

class DdsStopToken final : public StopToken {
 public:
  explicit DdsStopToken(std::unique_ptr<transport::ControlChannel> c) : control_(std::move(c)) {}
  bool stop_requested() const override { return control_->stop_requested(); }
  bool WaitForStop(std::chrono::milliseconds timeout) const override { return control_->WaitForStop(timeout); }

 private:
  std::unique_ptr<transport::ControlChannel> control_;
};

}  // namespace

struct DdsActorPorts::Impl {
  std::unique_ptr<DdsChunkSink> chunks;
  std::unique_ptr<DdsFlowGate> flow;
  std::unique_ptr<DdsWeightsSource> weights;
  std::unique_ptr<DdsStatsPort> stats;
  std::unique_ptr<DdsStopToken> stop;
};

DdsActorPorts::DdsActorPorts(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DdsActorPorts::~DdsActorPorts() = default;

StatusOr<std::unique_ptr<DdsActorPorts>> DdsActorPorts::Create(const transport::Participant& p,
                                                               std::uint32_t actor_id,
                                                               std::uint64_t architecture_hash) {
  auto impl = std::make_unique<Impl>();
  transport::ChunkWriterOptions wo;
  wo.actor_id = actor_id;
  CAMRL_ASSIGN_OR_RETURN(auto writer, transport::ChunkWriter::Create(p, wo));
  impl->chunks = std::make_unique<DdsChunkSink>(std::move(writer));
  CAMRL_ASSIGN_OR_RETURN(auto flow, transport::FlowSubscriber::Create(p));
  impl->flow = std::make_unique<DdsFlowGate>(std::move(flow));
  transport::WeightsSubscriberOptions so;
  so.expected_architecture_hash = architecture_hash;
  CAMRL_ASSIGN_OR_RETURN(auto weights, transport::WeightsSubscriber::Create(p, so));
  impl->weights = std::make_unique<DdsWeightsSource>(std::move(weights));
  impl->stats = std::make_unique<DdsStatsPort>();
  CAMRL_ASSIGN_OR_RETURN(impl->stats->out, transport::StatsPublisher::Create(p, "actor", actor_id));
  CAMRL_ASSIGN_OR_RETURN(impl->stats->in, transport::StatsSubscriber::Create(p));
  CAMRL_ASSIGN_OR_RETURN(auto control, transport::ControlChannel::Create(p));
  impl->stop = std::make_unique<DdsStopToken>(std::move(control));
  return std::unique_ptr<DdsActorPorts>(new DdsActorPorts(std::move(impl)));
}

ActorPorts DdsActorPorts::ports() {
  return ActorPorts{impl_->chunks.get(), impl_->weights.get(), impl_->flow.get(), impl_->stats.get(),
                    impl_->stop.get()};
}

}  // namespace camrl::actor
