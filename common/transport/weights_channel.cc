#include "common/transport/weights_channel.h"

#include <condition_variable>
#include <mutex>

#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/messages/validate.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {
constexpr const char* kTopic = "camrl_weights";
}

// ---- WeightsPublisher ----

struct WeightsPublisher::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Entity writer;
};

WeightsPublisher::WeightsPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WeightsPublisher::~WeightsPublisher() = default;

StatusOr<std::unique_ptr<WeightsPublisher>> WeightsPublisher::Create(const Participant& participant) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  CAMRL_ASSIGN_OR_RETURN(impl->writer, impl->participant->CreateWriter(&camrl_wire_Weights_desc, kTopic, qos.get()));
  return std::unique_ptr<WeightsPublisher>(new WeightsPublisher(std::move(impl)));
}

Status WeightsPublisher::Publish(Weights* weights) {
  weights->checksum = PayloadChecksum(weights->payload.data(), weights->payload.size());
  camrl_wire_Weights wire;
  ToWire(*weights, &wire);
  return DdsStatus(dds_write(impl_->writer.get(), &wire), "publish weights version " + std::to_string(weights->version));
}

int WeightsPublisher::matched_subscribers() const { return MatchedReaders(impl_->writer.get()); }

// ---- WeightsSubscriber ----

struct WeightsSubscriber::Impl {
  std::shared_ptr<Participant::Impl> participant;
  WeightsSubscriberOptions options;
  Entity reader;
  ReaderLoop loop;
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  std::shared_ptr<const Weights> latest;  // guarded by mu
  Counters counters;                      // guarded by mu
  std::string last_rejection;             // guarded by mu
  std::vector<Weights> taken;             // reader thread only

  void OnData() {
    taken.clear();
    TakeInto<camrl_wire_Weights>(
        reader.get(), 4, [](const camrl_wire_Weights& w, Weights* out) { FromWire(w, out); }, &taken);
    for (auto& w : taken) {
      Status s = ValidateWeights(w, options.expected_architecture_hash, options.max_payload_bytes);
      std::lock_guard<std::mutex> lock(mu);
      if (!s.ok()) {
        ++counters.rejected;
        last_rejection = s.message();
        continue;
      }
      if (latest && w.version <= latest->version) {
        ++counters.stale;
        continue;
      }
      ++counters.received;
      latest = std::make_shared<const Weights>(std::move(w));
      cv.notify_all();
      if (options.on_new_version) options.on_new_version(*latest);
    }
  }
};

WeightsSubscriber::WeightsSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WeightsSubscriber::~WeightsSubscriber() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<WeightsSubscriber>> WeightsSubscriber::Create(
    const Participant& participant, const WeightsSubscriberOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->options = options;
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  CAMRL_ASSIGN_OR_RETURN(impl->reader, impl->participant->CreateReader(&camrl_wire_Weights_desc, kTopic, qos.get()));
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(
      impl->loop.Start(impl->participant->participant.get(), impl->reader.get(), [raw] { raw->OnData(); }));
  return std::unique_ptr<WeightsSubscriber>(new WeightsSubscriber(std::move(impl)));
}

std::shared_ptr<const Weights> WeightsSubscriber::PollNewer(std::uint64_t have_version) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  if (impl_->latest && impl_->latest->version > have_version) return impl_->latest;
  return nullptr;
}

std::shared_ptr<const Weights> WeightsSubscriber::WaitForNewer(std::uint64_t have_version,
                                                               std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mu);
  impl_->cv.wait_for(lock, timeout,
                     [&] { return impl_->latest && impl_->latest->version > have_version; });
  if (impl_->latest && impl_->latest->version > have_version) return impl_->latest;
  return nullptr;
}

WeightsSubscriber::Counters WeightsSubscriber::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->counters;
}

std::string WeightsSubscriber::last_rejection() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->last_rejection;
}

}  // namespace camrl::transport
