// INTERNAL: what a Participant handle shares with the channels created from it.
#ifndef CAMRL_COMMON_TRANSPORT_PARTICIPANT_IMPL_H_
#define CAMRL_COMMON_TRANSPORT_PARTICIPANT_IMPL_H_

#include <map>
#include <mutex>
#include <string>

#include "common/transport/dds_entity.h"
#include "common/transport/participant.h"

namespace camrl::transport {

struct Participant::Impl {
  std::uint32_t domain_id = 0;
  std::string experiment;
  // Declaration order = reverse deletion order: topics, then publisher/subscriber, then
  // the participant (which would also delete its children recursively).
  Entity participant;
  Entity publisher;   // partition = experiment
  Entity subscriber;  // partition = experiment
  std::mutex mu;
  std::map<std::string, Entity> topics;  // guarded by mu

  // The topic `name` of type `desc`, created on first use (default topic QoS: the
  // endpoints carry the QoS that matters).
  StatusOr<dds_entity_t> Topic(const dds_topic_descriptor_t* desc, const std::string& name);

  // Writer / reader in the experiment's partition.
  StatusOr<Entity> CreateWriter(const dds_topic_descriptor_t* desc, const std::string& topic,
                                const dds_qos_t* qos);
  StatusOr<Entity> CreateReader(const dds_topic_descriptor_t* desc, const std::string& topic,
                                const dds_qos_t* qos);

  ~Impl();
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_PARTICIPANT_IMPL_H_
