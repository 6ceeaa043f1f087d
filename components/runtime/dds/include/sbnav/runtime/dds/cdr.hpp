#pragma once
/// @file
/// Serialized bytes (CDR with its 4-byte encapsulation header, as the recorder stores them)
/// to a generated IDL type, for tools that read bags with the generated types (the renderer,
/// replay). The Fast DDS payload type stays inside the runtime.

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstring>
#include <exception>

namespace sbnav::runtime::dds {

/// Decodes samples of generated types, reusing one payload buffer.
class CdrDecoder {
 public:
  /// False when the bytes do not decode as a T (short, malformed).
  template <class T, class PST>
  bool decode(const std::uint8_t* data, std::size_t size, T& out) {
    if (size > payload_.max_size) payload_.reserve(static_cast<std::uint32_t>(size));
    std::memcpy(payload_.data, data, size);
    payload_.length = static_cast<std::uint32_t>(size);
    payload_.pos = 0;
    static PST pst;
    try {
      return pst.deserialize(&payload_, &out);
    } catch (const std::exception&) {
      return false;
    }
  }

 private:
  eprosima::fastrtps::rtps::SerializedPayload_t payload_{4096};
};

}  // namespace sbnav::runtime::dds
