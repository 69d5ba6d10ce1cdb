#include "replay/dds_ports.h"

#include <mutex>
#include <string>
#include <utility>

#include "common/messages/stats_schema.h"
#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/flow_channel.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"

namespace camrl::replay {
namespace {

// What both DDS ports share: the endpoint (reader or server) exists from Start to Stop, under
// a mutex because Stop and the readers of its counters run on other threads than Start.
template <typename Endpoint>
class PortEndpoint {
 public:
  Status Keep(StatusOr<std::unique_ptr<Endpoint>> created) {
    if (!created.ok()) return created.status();
    std::lock_guard<std::mutex> lock(mu_);
    endpoint_ = std::move(created).value();
    return Status::Ok();
  }
  // Calls last_look(endpoint), then destroys it (which joins its thread) outside mu_, so the
  // join does not hold up Read.
  template <typename Fn>
  void Stop(Fn last_look) {
    std::unique_ptr<Endpoint> endpoint;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (endpoint_) last_look(*endpoint_);
      endpoint = std::move(endpoint_);
    }
    endpoint.reset();
  }
  void Stop() { Stop([](const Endpoint&) {}); }
  // read(endpoint or nullptr after Stop), under mu_.
  template <typename Fn>
  auto Read(Fn read) const {
    std::lock_guard<std::mutex> lock(mu_);
    return read(endpoint_.get());
  }

 private:
  mutable std::mutex mu_;
  std::unique_ptr<Endpoint> endpoint_;  // guarded by mu_
};

class DdsChunkSource final : public ChunkSource {
 public:
  explicit DdsChunkSource(const transport::Participant& p) : participant_(p) {}
  Status Start(Handler handler) override {
    transport::ChunkReaderOptions ro;
    ro.max_queued_chunks = 64;
    return reader_.Keep(transport::ChunkReader::Create(participant_, ro, std::move(handler)));
  }
  void Stop() override { reader_.Stop(); }
  int connected_writers() const override {
    return reader_.Read([](const transport::ChunkReader* r) { return r ? r->matched_writers() : 0; });
  }

 private:
  transport::Participant participant_;
  PortEndpoint<transport::ChunkReader> reader_;
};

class DdsSampleService final : public SampleService {
 public:
  explicit DdsSampleService(const transport::Participant& p) : participant_(p) {}
  Status Start(Handler handler) override {
    transport::SampleServerOptions so;
    so.max_batch = 4096;
    return server_.Keep(transport::SampleServer::Create(participant_, so, std::move(handler)));
  }
  void Stop() override {
    server_.Stop([this](const transport::SampleServer& s) { last_ = s.counters(); });
  }
  StatValues Counters() const override {
    const transport::SampleServer::Counters c =
        server_.Read([this](const transport::SampleServer* s) { return s ? s->counters() : last_; });
    return {{stats::replay::kSampleRequests.name, double(c.requests)},
            {stats::replay::kSampleRequestsRejected.name, double(c.rejected)},
            {stats::replay::kSampleRequestsDuplicate.name, double(c.duplicates)},
            {stats::replay::kSampleReplies.name, double(c.replies)}};
  }

 private:
  transport::Participant participant_;
  PortEndpoint<transport::SampleServer> server_;
  transport::SampleServer::Counters last_;  // at Stop; written and read under server_'s mutex
};

class DdsReplayLink final : public ReplayLink {
 public:
  Status PublishFlow(transport::FlowState state) override { return flow->Publish(state); }
  std::uint64_t flow_published() const override { return flow->published(); }
  Status PublishStats(const StatValues& values) override { return stats->Publish(values); }
  bool stop_requested() const override { return control->stop_requested(); }
  std::string stop_reason() const override { return "control topic: " + control->stop_reason(); }

  std::unique_ptr<transport::StatsPublisher> stats;
  std::unique_ptr<transport::ControlChannel> control;
  std::unique_ptr<transport::FlowPublisher> flow;
};

}  // namespace

struct DdsReplayPorts::Impl {
  std::unique_ptr<DdsReplayLink> link;
  std::unique_ptr<DdsSampleService> samples;
  std::unique_ptr<DdsChunkSource> chunks;
};

DdsReplayPorts::DdsReplayPorts(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DdsReplayPorts::~DdsReplayPorts() {
  impl_->chunks->Stop();
  impl_->samples->Stop();
}

StatusOr<std::unique_ptr<DdsReplayPorts>> DdsReplayPorts::Create(const transport::Participant& p) {
  auto impl = std::make_unique<Impl>();
  impl->link = std::make_unique<DdsReplayLink>();
  CAMRL_ASSIGN_OR_RETURN(impl->link->stats, transport::StatsPublisher::Create(p, "replay", 0));
  CAMRL_ASSIGN_OR_RETURN(impl->link->control, transport::ControlChannel::Create(p));
  CAMRL_ASSIGN_OR_RETURN(impl->link->flow, transport::FlowPublisher::Create(p));
  impl->samples = std::make_unique<DdsSampleService>(p);
  impl->chunks = std::make_unique<DdsChunkSource>(p);
  return std::unique_ptr<DdsReplayPorts>(new DdsReplayPorts(std::move(impl)));
}

ReplayPorts DdsReplayPorts::ports() {
  return ReplayPorts{impl_->chunks.get(), impl_->samples.get(), impl_->link.get()};
}

}  // namespace camrl::replay
