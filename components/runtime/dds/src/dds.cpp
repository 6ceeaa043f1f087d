#include "sbnav/runtime/dds/dds.hpp"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>

#include "raw_type.hpp"
#include "sbnav/common/paths.hpp"
#include "sbnav/runtime/dds/security/security.hpp"

namespace sbnav::runtime::dds {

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
    // An installed sbnav reads <prefix>/share/sbnav/qos/, a build tree the source tree's copy.
    path = env && *env ? std::string(env)
                       : paths::data_file("qos/sbnav_qos.xml", SBNAV_QOS_FILE_DEFAULT).string();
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

/// Turns Fast DDS's writer discovery into sbnav's WriterDiscovery.
struct Participant::DiscoveryListener : eprosima::fastdds::dds::DomainParticipantListener {
  explicit DiscoveryListener(WriterDiscoveryCallback f) : on_writer(std::move(f)) {}
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    namespace rtps = eprosima::fastrtps::rtps;
    namespace dds = eprosima::fastdds::dds;
    WriterDiscovery d;
    d.removed = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    d.topic = info.info.topicName().to_string();
    d.type = info.info.typeName().to_string();
    d.guid = to_guid(info.info.guid());
    d.reliability = info.info.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS
                        ? Reliability::kReliable
                        : Reliability::kBestEffort;
    d.durability = from_dds(info.info.m_qos.m_durability.kind);
    d.keyed = info.info.topicKind() == rtps::WITH_KEY;
    on_writer(d);
  }
  WriterDiscoveryCallback on_writer;
};

Participant::Participant(const std::string& name, WriterDiscoveryCallback on_writer)
    : name_(name) {
  if (on_writer) listener_ = std::make_unique<DiscoveryListener>(std::move(on_writer));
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
  participant_ = f->create_participant(domain_id(), qos, listener_.get(),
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

eprosima::fastdds::dds::Topic* Participant::raw_topic(const std::string& name,
                                                      const std::string& type_name,
                                                      std::uint32_t max_sample_bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type_name)
      throw DdsError("topic " + name + " exists with type " + it->second->get_type_name() +
                     ", not " + type_name);
    return it->second;
  }
  if (!registered_.count(type_name)) {
    eprosima::fastdds::dds::TypeSupport ts(new RawPubSubType(type_name, max_sample_bytes));
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw DdsError("cannot register type " + type_name);
    registered_.insert({type_name, true});
  }
  auto* t = participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create topic " + name + " (" + type_name + ")");
  topics_[name] = t;
  return t;
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace sbnav::runtime::dds
