#include "sbnav/runtime/dds.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>

#include "sbnav/runtime/security.hpp"

namespace sbnav::rt {

using eprosima::fastdds::dds::DomainParticipantFactory;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

std::string dds_log_level() {
  const char* env = std::getenv("SBNAV_DDS_LOG");
  const std::string level = env && *env ? env : "error";
  if (level != "error" && level != "warning" && level != "info")
    throw DdsError("SBNAV_DDS_LOG must be error, warning or info, not '" + level + "'");
  return level;
}

std::string load_profiles() {
  static std::once_flag once;
  static std::string path;
  std::call_once(once, [] {
    using eprosima::fastdds::dds::Log;
    const std::string level = dds_log_level();
    Log::SetVerbosity(level == "info" ? Log::Kind::Info : level == "warning" ? Log::Kind::Warning : Log::Kind::Error);
    const char* env = std::getenv("SBNAV_QOS_FILE");
    path = env && *env ? env : SBNAV_QOS_FILE_DEFAULT;
    if (!std::ifstream(path)) throw DdsError("QoS profiles file not found: " + path);
    if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
        ReturnCode_t::RETCODE_OK)
      throw DdsError("cannot load QoS profiles from " + path);
  });
  return path;
}

int domain_id() {
  const char* env = std::getenv("SBNAV_DOMAIN");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long d = std::strtol(env, &end, 10);
  if (*end != '\0' || d < 0 || d > 232) throw DdsError("SBNAV_DOMAIN must be 0..232");
  return static_cast<int>(d);
}

std::string topic_name(const std::string& ns, const std::string& vehicle,
                       const std::string& stream) {
  return "rt/sbnav/" + (ns.empty() ? "" : ns + "/") + vehicle + "/" + stream;
}

Participant::Participant(const std::string& name,
                         eprosima::fastdds::dds::DomainParticipantListener* listener)
    : name_(name) {
  load_profiles();
  auto* f = DomainParticipantFactory::get_instance();
  eprosima::fastdds::dds::DomainParticipantQos qos;
  if (f->get_participant_qos_from_profile("sbnav_participant", qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile sbnav_participant missing");
  qos.name(name);
  // The launcher may give this process's first participant its own id (see
  // LaunchSpec::unique_participant_ids); later ones, and a bad value, let Fast DDS choose.
  static std::atomic<bool> first{true};
  if (first.exchange(false)) {
    if (const char* id = std::getenv("SBNAV_PARTICIPANT_ID"); id && *id) {
      char* end = nullptr;
      const long v = std::strtol(id, &end, 10);
      if (*end == '\0' && v >= 0 && v < 120) qos.wire_protocol().participant_id = static_cast<int32_t>(v);
    }
  }
  // DDS-Security when $SBNAV_SECURITY_DIR is set (docs/security.md).
  std::optional<security::Identity> identity;
  try {
    identity = security::identity_from_env(name);
    if (identity) security::add_properties(*identity, qos);
  } catch (const security::SecurityError& e) {
    throw DdsError("participant " + name + ": " + e.what());
  }
  if (identity) security_identity_ = identity->name;
  participant_ = f->create_participant(domain_id(), qos, listener,
                                       eprosima::fastdds::dds::StatusMask::none());
  if (!participant_ && identity)
    throw DdsError(security::creation_error(name, *identity, domain_id()));
  if (!participant_) throw DdsError("cannot create participant " + name);
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    f->delete_participant(participant_);
    throw DdsError("cannot create publisher/subscriber for " + name);
  }
}

std::string permission_hint(const Participant& p, const std::string& topic, bool publish) {
  if (p.security_identity().empty()) return "";
  try {
    const auto id = security::identity_from_env(p.name());
    const std::string why = id ? security::endpoint_refusal(*id, domain_id(), topic, publish) : "";
    if (!why.empty()) return "; DDS-Security: " + why;
  } catch (const std::exception&) {
  }
  return "; DDS-Security identity '" + p.security_identity() + "' (see the Fast DDS log)";
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace sbnav::rt
