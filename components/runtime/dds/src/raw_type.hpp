#pragma once
/// @file
/// The runtime's private side of raw.hpp: the Fast DDS type that carries any topic's
/// serialized bytes unchanged under the remote type's name, and the conversions between
/// Fast DDS's QoS kinds and GUIDs and sbnav's.

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/Guid.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sbnav/runtime/dds/raw.hpp"

namespace sbnav::runtime::dds {

/// One sample as bytes.
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// `max_size_bytes`: the largest sample this type must carry (a writer's payload pool).
  explicit RawPubSubType(const std::string& type_name, std::uint32_t max_size_bytes = 65536);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
};

inline Guid to_guid(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

inline eprosima::fastrtps::rtps::GUID_t from_guid(const Guid& g) {
  eprosima::fastrtps::rtps::GUID_t out;
  std::memcpy(out.guidPrefix.value, g.data(), 12);
  std::memcpy(out.entityId.value, g.data() + 12, 4);
  return out;
}

inline Durability from_dds(eprosima::fastdds::dds::DurabilityQosPolicyKind k) {
  namespace dds = eprosima::fastdds::dds;
  switch (k) {
    case dds::VOLATILE_DURABILITY_QOS: return Durability::kVolatile;
    case dds::TRANSIENT_LOCAL_DURABILITY_QOS: return Durability::kTransientLocal;
    case dds::TRANSIENT_DURABILITY_QOS: return Durability::kTransient;
    case dds::PERSISTENT_DURABILITY_QOS: return Durability::kPersistent;
  }
  return Durability::kVolatile;
}

inline eprosima::fastdds::dds::DurabilityQosPolicyKind to_dds(Durability d) {
  namespace dds = eprosima::fastdds::dds;
  switch (d) {
    case Durability::kVolatile: return dds::VOLATILE_DURABILITY_QOS;
    case Durability::kTransientLocal: return dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    case Durability::kTransient: return dds::TRANSIENT_DURABILITY_QOS;
    case Durability::kPersistent: return dds::PERSISTENT_DURABILITY_QOS;
  }
  return dds::VOLATILE_DURABILITY_QOS;
}

}  // namespace sbnav::runtime::dds
