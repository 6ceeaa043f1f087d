#pragma once
/// @file
/// A Fast DDS type that carries any topic's serialized bytes unchanged (the 4-byte
/// encapsulation header included), under the remote type's name. The recorder reads with it
/// without knowing the type at compile time; the player writes recorded bytes with it.
/// Fast DDS matches endpoints by topic and type name (sbnav's types have no TypeObject), so a
/// raw reader matches the typed writers. Keyed types are refused: their instance handles
/// would need the key, which raw bytes do not give without the type.

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sbnav::recorder {

/// One sample as bytes.
struct RawSample {
  std::vector<uint8_t> bytes;
};

class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// `max_size_bytes`: the largest sample this type must carry (a writer's payload pool).
  explicit RawPubSubType(const std::string& type_name, uint32_t max_size_bytes = 65536);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
};

}  // namespace sbnav::recorder
