#include "common/transport/control_channel.h"

#include <condition_variable>
#include <cstdio>
#include <mutex>

#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/messages/validate.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {
constexpr const char* kTopic = "camrl_control";
}

struct ControlChannel::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Entity writer;
  Entity reader;
  ReaderLoop loop;
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  bool stop = false;     // guarded by mu
  std::string reason;    // guarded by mu
  std::uint64_t rejected = 0;  // guarded by mu
  std::vector<ControlMessage> taken;  // reader thread only

  void OnData() {
    taken.clear();
    TakeInto<camrl_wire_Control>(
        reader.get(), 16, [](const camrl_wire_Control& w, ControlMessage* m) { FromWire(w, m); }, &taken);
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& m : taken) {
      const Status st = ValidateControl(m);
      if (!st.ok()) {
        if (rejected++ == 0) {
          std::fprintf(stderr, "camrl: ignoring a control message from a peer: %s (further ones are counted)\n",
                       st.message().c_str());
        }
        continue;
      }
      if (m.command == ControlCommand::kStop && !stop) {
        stop = true;
        reason = m.reason;
      }
    }
    cv.notify_all();
  }
};

ControlChannel::ControlChannel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ControlChannel::~ControlChannel() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<ControlChannel>> ControlChannel::Create(const Participant& participant) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  CAMRL_ASSIGN_OR_RETURN(impl->writer, impl->participant->CreateWriter(&camrl_wire_Control_desc, kTopic, qos.get()));
  CAMRL_ASSIGN_OR_RETURN(impl->reader, impl->participant->CreateReader(&camrl_wire_Control_desc, kTopic, qos.get()));
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(
      impl->loop.Start(impl->participant->participant.get(), impl->reader.get(), [raw] { raw->OnData(); }));
  return std::unique_ptr<ControlChannel>(new ControlChannel(std::move(impl)));
}

Status ControlChannel::RequestStop(const std::string& reason) {
  ControlMessage m;
  m.command = ControlCommand::kStop;
  m.reason = reason;
  m.issued_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
  camrl_wire_Control wire;
  ToWire(m, &wire);
  return DdsStatus(dds_write(impl_->writer.get(), &wire), "publish stop");
}

bool ControlChannel::stop_requested() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->stop;
}

bool ControlChannel::WaitForStop(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mu);
  return impl_->cv.wait_for(lock, timeout, [&] { return impl_->stop; });
}

std::string ControlChannel::stop_reason() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->reason;
}

std::uint64_t ControlChannel::rejected() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->rejected;
}

}  // namespace camrl::transport
