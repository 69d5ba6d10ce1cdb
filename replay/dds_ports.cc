#include "replay/dds_ports.h"

#include <mutex>
#include <string>
#include <utility>

#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/flow_channel.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"
#include "common/messages/stats_schema.h"

namespace camrl::replay {
namespace {

class DdsChunkSource final : public ChunkSource {
 public:
  explicit DdsChunkSource(const transport::Participant& p) : participant_(p) {}
  Status Start(Handler handler) override {
    transport::ChunkReaderOptions ro;
    ro.max_queued_chunks = 64;
    CAMRL_ASSIGN_OR_RETURN(auto reader, transport::ChunkReader::Create(participant_, ro, std::move(handler)));
    std::lock_guard<std::mutex> lock(mu_);
    reader_ = std::move(reader);
    return Status::Ok();
  }
  void Stop() override {
    std::unique_ptr<transport::ChunkReader> reader;
    {
      std::lock_guard<std::mutex> lock(mu_);
      reader = std::move(reader_);
    }
    reader.reset();  // joins the reader's thread, outside mu_
  }
  int connected_writers() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return reader_ ? reader_->matched_writers() : 0;
  }

 private:
  transport::Participant participant_;
  mutable std::mutex mu_;
  std::unique_ptr<transport::ChunkReader> reader_;  // guarded by mu_
};

class DdsSampleService final : public SampleService {
 public:
  explicit DdsSampleService(const transport::Participant& p) : participant_(p) {}
  Status Start(Handler handler) override {
    transport::SampleServerOptions so;
    so.max_batch = 4096;
    CAMRL_ASSIGN_OR_RETURN(auto server, transport::SampleServer::Create(participant_, so, std::move(handler)));
    std::lock_guard<std::mutex> lock(mu_);
    server_ = std::move(server);
    return Status::Ok();
  }
  void Stop() override {
    std::unique_ptr<transport::SampleServer> server;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (server_) last_ = server_->counters();
      server = std::move(server_);
    }
    server.reset();
  }
  StatValues Counters() const override {
    std::lock_guard<std::mutex> lock(mu_);
    const transport::SampleServer::Counters c = server_ ? server_->counters() : last_;
    return {{stats::replay::kSampleRequests.name, double(c.requests)},
            {stats::replay::kSampleRequestsRejected.name, double(c.rejected)},
            {stats::replay::kSampleRequestsDuplicate.name, double(c.duplicates)},
            {stats::replay::kSampleReplies.name, double(c.replies)}};
  }

 private:
  transport::Participant participant_;
  mutable std::mutex mu_;
  std::unique_ptr<transport::SampleServer> server_;  // guarded by mu_
  transport::SampleServer::Counters last_;           // at Stop; guarded by mu_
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
