#include "common/transport/participant.h"

#include <cctype>

#include "common/transport/dds_config.h"
#include "common/transport/participant_impl.h"

namespace camrl::transport {
namespace {

// The participant QoS properties of the OMG DDS Security builtin plugins, which Debian's
// libddsc 0.10 loads by their short library names.
void AddSecurityProperties(const DdsSecurity& s, dds_qos_t* qos) {
  const std::string file = "file:" + s.dir + "/";
  const std::pair<const char*, std::string> props[] = {
      {"dds.sec.auth.library.path", "dds_security_auth"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.crypto.library.path", "dds_security_crypto"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", "dds_security_ac"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.auth.identity_ca", file + "ca.pem"},
      {"dds.sec.auth.identity_certificate", file + s.role + "_cert.pem"},
      {"dds.sec.auth.private_key", file + s.role + "_key.pem"},
      {"dds.sec.access.permissions_ca", file + "ca.pem"},
      {"dds.sec.access.governance", file + "governance.p7s"},
      {"dds.sec.access.permissions", file + "permissions_" + s.role + ".p7s"},
  };
  for (const auto& [name, value] : props) dds_qset_prop(qos, name, value.c_str());
}

}  // namespace

Participant::Impl::~Impl() {
  topics.clear();
  subscriber.Reset();
  publisher.Reset();
  participant.Reset();
}

StatusOr<dds_entity_t> Participant::Impl::Topic(const dds_topic_descriptor_t* desc,
                                                const std::string& name) {
  std::lock_guard<std::mutex> lock(mu);
  auto it = topics.find(name);
  if (it != topics.end()) return it->second.get();
  CAMRL_ASSIGN_OR_RETURN(Entity topic, MakeEntity(dds_create_topic(participant.get(), desc, name.c_str(),
                                                                  nullptr, nullptr),
                                                 "create topic " + name));
  const dds_entity_t handle = topic.get();
  topics.emplace(name, std::move(topic));
  return handle;
}

StatusOr<Entity> Participant::Impl::CreateWriter(const dds_topic_descriptor_t* desc,
                                                 const std::string& topic, const dds_qos_t* qos) {
  CAMRL_ASSIGN_OR_RETURN(dds_entity_t t, Topic(desc, topic));
  return MakeEntity(dds_create_writer(publisher.get(), t, qos, nullptr), "create writer on " + topic);
}

StatusOr<Entity> Participant::Impl::CreateReader(const dds_topic_descriptor_t* desc,
                                                 const std::string& topic, const dds_qos_t* qos) {
  CAMRL_ASSIGN_OR_RETURN(dds_entity_t t, Topic(desc, topic));
  return MakeEntity(dds_create_reader(subscriber.get(), t, qos, nullptr), "create reader on " + topic);
}

StatusOr<Participant> Participant::Create(std::uint32_t domain_id, const std::string& experiment) {
  if (experiment.empty()) return InvalidArgumentError("experiment name is empty");
  for (char c : experiment) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') {
      return InvalidArgumentError("experiment name '" + experiment +
                                  "': only letters, digits, '_', '-', '.' are allowed");
    }
  }
  if (domain_id > 230) {
    return InvalidArgumentError("DDS domain id " + std::to_string(domain_id) + " is out of range 0..230");
  }
  const std::string uri = ConfigureDdsEnvironment();
  auto impl = std::make_shared<Impl>();
  impl->domain_id = domain_id;
  impl->experiment = experiment;
  const auto security = DdsSecurityInEffect();
  Qos participant_qos(dds_create_qos());
  if (security) {
    CAMRL_RETURN_IF_ERROR(CheckDdsSecurityFiles(*security, experiment));
    AddSecurityProperties(*security, participant_qos.get());
  }
  const dds_entity_t p = dds_create_participant(domain_id, participant_qos.get(), nullptr);
  if (p < 0) {
    return DdsStatus(p, "cannot create a DDS participant on domain " + std::to_string(domain_id) +
                            " (CYCLONEDDS_URI=" + (uri.empty() ? "<defaults>" : uri) +
                            (security ? "; DDS Security role " + security->role + " from " + security->dir : "") +
                            "; Cyclone's log above says why)");
  }
  impl->participant = Entity(p);
  Qos qos(dds_create_qos());
  dds_qset_partition1(qos.get(), experiment.c_str());
  CAMRL_ASSIGN_OR_RETURN(impl->publisher, MakeEntity(dds_create_publisher(p, qos.get(), nullptr), "create publisher"));
  CAMRL_ASSIGN_OR_RETURN(impl->subscriber,
                         MakeEntity(dds_create_subscriber(p, qos.get(), nullptr), "create subscriber"));
  return Participant(std::move(impl));
}

std::uint32_t Participant::domain_id() const { return impl_->domain_id; }
const std::string& Participant::experiment() const { return impl_->experiment; }

}  // namespace camrl::transport
