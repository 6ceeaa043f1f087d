#include "raw_type.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>

namespace sbnav::runtime::dds {

RawPubSubType::RawPubSubType(const std::string& type_name, std::uint32_t max_size_bytes) {
  setName(type_name.c_str());
  m_typeSize = max_size_bytes;
  m_isGetKeyDefined = false;
  // No TypeObject: matching stays by name, as with sbnav's generated types.
  auto_fill_type_object(false);
  auto_fill_type_information(false);
}

bool RawPubSubType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto& s = *static_cast<RawSample*>(data);
  if (s.bytes.size() > payload->max_size) return false;  // larger than the type's max size
  std::memcpy(payload->data, s.bytes.data(), s.bytes.size());
  payload->length = static_cast<uint32_t>(s.bytes.size());
  // The encapsulation identifier is the header's second byte (CDR_BE 0, CDR_LE 1).
  payload->encapsulation = s.bytes.size() >= 2 ? s.bytes[1] : CDR_LE;
  return true;
}

bool RawPubSubType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto& s = *static_cast<RawSample*>(data);
  s.bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
}

void* RawPubSubType::createData() { return new RawSample(); }

void RawPubSubType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawPubSubType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) {
  return false;
}

}  // namespace sbnav::runtime::dds
