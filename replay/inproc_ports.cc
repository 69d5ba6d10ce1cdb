#include "replay/inproc_ports.h"

#include <atomic>
#include <thread>
#include <utility>

#include "common/messages/stats_schema.h"

namespace camrl::replay {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kPollSlice{50};  // how soon a delivering thread notices Stop

// Takes chunks off the hub's queue, one at a time, on its own thread.
class InprocChunkSource final : public ChunkSource {
 public:
  explicit InprocChunkSource(transport::InprocHub* hub) : hub_(hub) {}
  ~InprocChunkSource() override { Stop(); }
  Status Start(Handler handler) override {
    hub_->SetReplayUp(true);
    thread_ = std::thread([this, h = std::move(handler)] {
      transport::TrajectoryChunk chunk;
      while (!stop_.load()) {
        if (hub_->chunks().PopFor(&chunk, kPollSlice) != PopResult::kItem) {
          if (hub_->chunks().closed()) return;
          continue;
        }
        const std::uint32_t actor = chunk.actor_id;
        h(std::move(chunk));
        hub_->ChunkTaken(actor);  // what an actor's Flush waits for
      }
    });
    return Status::Ok();
  }
  void Stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    hub_->SetReplayUp(false);
  }
  int connected_writers() const override { return hub_->writers(); }

 private:
  transport::InprocHub* hub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Answers the learner's requests in order, on its own thread.
class InprocSampleService final : public SampleService {
 public:
  explicit InprocSampleService(transport::InprocHub* hub) : hub_(hub) {}
  ~InprocSampleService() override { Stop(); }
  Status Start(Handler handler) override {
    thread_ = std::thread([this, h = std::move(handler)] {
      transport::SampleRequest request;
      while (!stop_.load()) {
        if (hub_->requests().PopFor(&request, kPollSlice) != PopResult::kItem) {
          if (hub_->requests().closed()) return;
          continue;
        }
        requests_.fetch_add(1);
        transport::SampleBatch reply;
        if (!h(request, &reply).ok()) continue;  // stopping: the learner is told by the stop
        reply.learner_id = request.learner_id;
        reply.request_id = request.request_id;
        // Bounded by the learner's requests in flight, so this does not block for long.
        while (!stop_.load() && !hub_->replies().PushFor(&reply, kPollSlice)) {
          if (hub_->replies().closed()) return;
        }
        replies_.fetch_add(1);
      }
    });
    return Status::Ok();
  }
  void Stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  StatValues Counters() const override {
    return {{stats::replay::kSampleRequests.name, double(requests_.load())},
            {stats::replay::kSampleRequestsRejected.name, 0.0},
            {stats::replay::kSampleRequestsDuplicate.name, 0.0},
            {stats::replay::kSampleReplies.name, double(replies_.load())}};
  }

 private:
  transport::InprocHub* hub_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> requests_{0}, replies_{0};
  std::thread thread_;
};

class InprocReplayLink final : public ReplayLink {
 public:
  explicit InprocReplayLink(transport::InprocHub* hub) : hub_(hub) {}
  Status PublishFlow(transport::FlowState state) override {
    published_ = hub_->PublishFlow(state);
    return Status::Ok();
  }
  std::uint64_t flow_published() const override { return published_.load(); }
  Status PublishStats(const StatValues& values) override {
    hub_->PublishStats("replay", 0, values);
    return Status::Ok();
  }
  bool stop_requested() const override { return hub_->stop_requested(); }
  std::string stop_reason() const override { return "stop: " + hub_->stop_reason(); }

 private:
  transport::InprocHub* hub_;
  std::atomic<std::uint64_t> published_{0};
};

}  // namespace

struct InprocReplayPorts::Impl {
  explicit Impl(transport::InprocHub* hub) : chunks(hub), samples(hub), link(hub) {}
  InprocChunkSource chunks;
  InprocSampleService samples;
  InprocReplayLink link;
};

InprocReplayPorts::InprocReplayPorts(transport::InprocHub* hub) : impl_(std::make_unique<Impl>(hub)) {}
InprocReplayPorts::~InprocReplayPorts() {
  impl_->chunks.Stop();
  impl_->samples.Stop();
}

ReplayPorts InprocReplayPorts::ports() { return ReplayPorts{&impl_->chunks, &impl_->samples, &impl_->link}; }

}  // namespace camrl::replay
