// The entry point of the transport: one DDS participant per process, bound to a domain id
// and to an experiment. Every channel created from it (chunk_channel.h, weights_channel.h,
// sample_channel.h, stats_channel.h, control_channel.h) puts its topic in the DDS
// partition named after the experiment, so two experiments on one domain never see each
// other's data. Nothing here exposes DDS types.
//
// Cyclone configuration: on the first Create, if CYCLONEDDS_URI is unset, the transport
// points it at camrl's tuned deploy/cyclonedds.xml (see dds_config.h for the search order
// and for CAMRL_DDS_RCVBUF, the socket receive buffer sized to the host's rmem_max).
// DDS Security: when CAMRL_DDS_SECURITY_DIR is set (dds_config.h: DdsSecurityInEffect),
// the participant authenticates with its role's certificate, enforces the signed
// governance/permissions documents and encrypts; Create fails with a one-line status when
// a file is missing.
//
// Thread safety: a Participant is a cheap, copyable handle; channels may be created and
// used from any thread. The DDS participant is deleted when the last handle and the last
// channel created from it are gone.
#ifndef CAMRL_COMMON_TRANSPORT_PARTICIPANT_H_
#define CAMRL_COMMON_TRANSPORT_PARTICIPANT_H_

#include <cstdint>
#include <memory>
#include <string>

#include "common/status.h"

namespace camrl::transport {

class Participant {
 public:
  // Joins DDS domain `domain_id` (0..230) for experiment `experiment` (the partition name:
  // non-empty, letters, digits, '_', '-', '.'). Fails with a one-line status when the
  // name is bad or Cyclone cannot start (e.g. a bad CYCLONEDDS_URI, no free participant
  // index on loopback).
  static StatusOr<Participant> Create(std::uint32_t domain_id, const std::string& experiment);

  std::uint32_t domain_id() const;
  const std::string& experiment() const;

  // Implementation detail shared with the channel classes; opaque to clients.
  struct Impl;
  const std::shared_ptr<Impl>& impl() const { return impl_; }

 private:
  explicit Participant(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_PARTICIPANT_H_
