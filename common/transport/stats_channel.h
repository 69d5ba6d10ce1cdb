// Per-role statistics (topic "camrl_stats"): RELIABLE + KEEP_LAST 1 per (role, id), so a
// monitor always sees each process's latest counters and gauges. Every message also carries
// "cpu_percent": the publishing process's CPU use since its previous message.
#ifndef CAMRL_COMMON_TRANSPORT_STATS_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_STATS_CHANNEL_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

class StatsPublisher {
 public:
  static StatusOr<std::unique_ptr<StatsPublisher>> Create(const Participant& participant,
                                                          const std::string& role,
                                                          std::uint32_t id);
  ~StatsPublisher();

  // Publishes `values` under this role and id, stamped with the steady clock, with
  // "cpu_percent" added: percent of one core the whole process used since the previous
  // Publish (or since Create), all threads, user + system (process_cpu.h); -1 unknown.
  // Roles publish once per stats interval, so that is the interval's CPU use. A process
  // with two publishers reports its whole CPU use in each.
  Status Publish(const std::vector<std::pair<std::string, double>>& values);

  struct Impl;

 private:
  explicit StatsPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Owns a thread that keeps the newest stats of every (role, id). Thread-safe.
class StatsSubscriber {
 public:
  static StatusOr<std::unique_ptr<StatsSubscriber>> Create(const Participant& participant);
  ~StatsSubscriber();

  // Newest stats of every publisher seen, ordered by (role, id).
  std::vector<RoleStats> Latest() const;
  std::optional<RoleStats> Latest(const std::string& role, std::uint32_t id) const;

  struct Impl;

 private:
  explicit StatsSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_STATS_CHANNEL_H_
