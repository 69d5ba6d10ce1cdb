#include "common/transport/inproc_hub.h"

namespace camrl::transport {
namespace {

std::uint64_t SteadyNanos() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}

}  // namespace

InprocHub::InprocHub(const InprocHubOptions& o)
    : chunks_(o.chunk_queue), requests_(o.sample_queue), replies_(o.sample_queue) {}

void InprocHub::AttachWriter() {
  std::lock_guard<std::mutex> lock(mu_);
  ++writers_;
}

void InprocHub::DetachWriter() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    --writers_;
  }
  cv_.notify_all();
}

int InprocHub::writers() const {
  std::lock_guard<std::mutex> lock(mu_);
  return writers_;
}

void InprocHub::SetReplayUp(bool up) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    replay_up_ = up;
  }
  cv_.notify_all();
}

bool InprocHub::WaitForReplay(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, timeout, [&] { return replay_up_; });
}

void InprocHub::ChunkTaken(std::uint32_t actor_id) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++taken_[actor_id];
  }
  cv_.notify_all();
}

bool InprocHub::WaitTaken(std::uint32_t actor_id, std::uint64_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, timeout, [&] {
    auto it = taken_.find(actor_id);
    return (it == taken_.end() ? 0 : it->second) >= count;
  });
}

void InprocHub::PublishWeights(Weights* weights) {
  weights->checksum = PayloadChecksum(weights->payload.data(), weights->payload.size());
  auto copy = std::make_shared<const Weights>(*weights);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (weights_ == nullptr || copy->version > weights_->version) weights_ = std::move(copy);
  }
  cv_.notify_all();
}

std::shared_ptr<const Weights> InprocHub::NewestWeights() const {
  std::lock_guard<std::mutex> lock(mu_);
  return weights_;
}

std::shared_ptr<const Weights> InprocHub::WaitForWeights(std::uint64_t have, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  if (!cv_.wait_for(lock, timeout, [&] { return weights_ != nullptr && weights_->version > have; })) return nullptr;
  return weights_;
}

std::uint64_t InprocHub::PublishFlow(FlowState state) {
  std::uint64_t n;
  {
    std::lock_guard<std::mutex> lock(mu_);
    state.sequence = flow_published_;
    state.issued_ns = SteadyNanos();
    flow_ = state;
    n = ++flow_published_;
  }
  cv_.notify_all();
  return n;
}

std::optional<FlowState> InprocHub::NewestFlow() const {
  std::lock_guard<std::mutex> lock(mu_);
  return flow_;
}

InprocHub::FlowWait InprocHub::WaitUntilAccepting(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  auto open = [&] { return !flow_ || !replay_up_ || flow_->accepting; };
  cv_.wait_for(lock, timeout, open);
  if (!flow_ || !replay_up_) return FlowWait::kNoReplay;
  return flow_->accepting ? FlowWait::kAccepting : FlowWait::kHeld;
}

void InprocHub::PublishStats(const std::string& role, std::uint32_t id,
                             std::vector<std::pair<std::string, double>> values) {
  RoleStats r;
  r.role = role;
  r.id = id;
  r.time_ns = SteadyNanos();
  r.values = std::move(values);
  std::lock_guard<std::mutex> lock(mu_);
  stats_[{role, id}] = std::move(r);
}

std::vector<RoleStats> InprocHub::LatestStats() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<RoleStats> v;
  v.reserve(stats_.size());
  for (const auto& [key, r] : stats_) v.push_back(r);
  return v;
}

void InprocHub::RequestStop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stop_) stop_reason_ = reason;
    stop_ = true;
  }
  cv_.notify_all();
}

bool InprocHub::stop_requested() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stop_;
}

std::string InprocHub::stop_reason() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stop_reason_;
}

bool InprocHub::WaitForStop(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, timeout, [&] { return stop_; });
}

void InprocHub::Close() {
  chunks_.Close();
  requests_.Close();
  replies_.Close();
  cv_.notify_all();
}

}  // namespace camrl::transport
