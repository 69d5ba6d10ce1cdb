#include "common/transport/stats_channel.h"

#include <map>
#include <mutex>

#include "common/messages/stats_schema.h"
#include "common/process_cpu.h"
#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/messages/validate.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {
constexpr const char* kTopic = "camrl_stats";
}

struct StatsPublisher::Impl {
  std::shared_ptr<Participant::Impl> participant;
  std::string role;
  std::uint32_t id = 0;
  Entity writer;
  std::mutex cpu_mu;
  ProcessCpuMeter cpu;  // guarded by cpu_mu
};

StatsPublisher::StatsPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StatsPublisher::~StatsPublisher() = default;

StatusOr<std::unique_ptr<StatsPublisher>> StatsPublisher::Create(const Participant& participant,
                                                                 const std::string& role, std::uint32_t id) {
  if (role.empty()) return InvalidArgumentError("stats publisher: empty role");
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->role = role;
  impl->id = id;
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/false);
  CAMRL_ASSIGN_OR_RETURN(impl->writer, impl->participant->CreateWriter(&camrl_wire_RoleStats_desc, kTopic, qos.get()));
  return std::unique_ptr<StatsPublisher>(new StatsPublisher(std::move(impl)));
}

Status StatsPublisher::Publish(const std::vector<std::pair<std::string, double>>& values) {
  RoleStats stats;
  stats.role = impl_->role;
  stats.id = impl_->id;
  stats.time_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
  stats.values = values;
  {
    std::lock_guard<std::mutex> lock(impl_->cpu_mu);
    stats.values.emplace_back(camrl::stats::kCpuPercent.name, impl_->cpu.Sample());
  }
  std::vector<camrl_wire_StatValue> wire_values;
  camrl_wire_RoleStats wire;
  ToWire(stats, &wire_values, &wire);
  return DdsStatus(dds_write(impl_->writer.get(), &wire), "publish " + impl_->role + " stats");
}

struct StatsSubscriber::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Entity reader;
  ReaderLoop loop;
  mutable std::mutex mu;
  std::map<std::pair<std::string, std::uint32_t>, RoleStats> latest;  // guarded by mu
  std::vector<RoleStats> taken;                                       // reader thread only

  void OnData() {
    taken.clear();
    TakeInto<camrl_wire_RoleStats>(
        reader.get(), 16, [](const camrl_wire_RoleStats& w, RoleStats* s) { FromWire(w, s); }, &taken);
    std::lock_guard<std::mutex> lock(mu);
    for (auto& s : taken) {
      if (!ValidateRoleStats(s).ok()) continue;
      auto key = std::make_pair(s.role, s.id);
      latest[key] = std::move(s);
    }
  }
};

StatsSubscriber::StatsSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StatsSubscriber::~StatsSubscriber() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<StatsSubscriber>> StatsSubscriber::Create(const Participant& participant) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/false);
  CAMRL_ASSIGN_OR_RETURN(impl->reader, impl->participant->CreateReader(&camrl_wire_RoleStats_desc, kTopic, qos.get()));
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(
      impl->loop.Start(impl->participant->participant.get(), impl->reader.get(), [raw] { raw->OnData(); }));
  return std::unique_ptr<StatsSubscriber>(new StatsSubscriber(std::move(impl)));
}

std::vector<RoleStats> StatsSubscriber::Latest() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  std::vector<RoleStats> out;
  for (const auto& [key, s] : impl_->latest) out.push_back(s);
  return out;
}

std::optional<RoleStats> StatsSubscriber::Latest(const std::string& role, std::uint32_t id) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  auto it = impl_->latest.find({role, id});
  if (it == impl_->latest.end()) return std::nullopt;
  return it->second;
}

}  // namespace camrl::transport
