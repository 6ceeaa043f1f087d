#pragma once
/// @file
/// The Foxglove WebSocket protocol, version `foxglove.websocket.v1` (foxglove/ws-protocol,
/// docs/spec.md), as far as the bridge speaks it: the server's JSON messages (serverInfo,
/// status, advertise, unadvertise), the binary Message Data frame, and the parsing of what a
/// client sends. No sockets here: the parser is fed raw frames, so that it can be tested and
/// fuzzed on bytes alone.

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sbnav::bridge {

/// The WebSocket subprotocol a client must offer.
inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

using ChannelId = std::uint32_t;
using SubscriptionId = std::uint32_t;

/// One advertised channel.
struct Channel {
  ChannelId id = 0;
  std::string topic;
  std::string encoding;         ///< "cdr" (DDS topics) or "json" (derived channels)
  std::string schema_name;      ///< the DDS type name, or foxglove.LocationFix, ...
  std::string schema;           ///< IDL text or JSON schema
  std::string schema_encoding;  ///< "omgidl" or "jsonschema"
  bool operator==(const Channel& o) const;
};

/// Status levels of the spec.
enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

std::string server_info_json(const std::string& name, const std::vector<std::string>& capabilities,
                             const std::string& session_id, const nlohmann::json& metadata);
std::string status_json(StatusLevel level, const std::string& message, const std::string& id = {});
std::string advertise_json(const std::vector<Channel>& channels);
std::string unadvertise_json(const std::vector<ChannelId>& ids);

/// The 13-byte header of a Message Data frame (opcode 0x01, subscription id, receive time in ns,
/// little-endian); the payload follows it in the same WebSocket message.
std::array<std::uint8_t, 13> message_data_header(SubscriptionId subscription, std::uint64_t receive_ns);
/// A whole Message Data frame (header + payload), for tests and the fuzzer.
std::vector<std::uint8_t> message_data_frame(SubscriptionId subscription, std::uint64_t receive_ns,
                                             const std::uint8_t* payload, std::size_t size);

/// What a client asked for in one frame.
struct ClientRequest {
  enum class Kind { kSubscribe, kUnsubscribe, kUnsupported, kInvalid };
  Kind kind = Kind::kInvalid;
  std::vector<std::pair<SubscriptionId, ChannelId>> subscribe;  ///< (subscription id, channel id)
  std::vector<SubscriptionId> unsubscribe;
  /// kUnsupported / kInvalid: why, for the status message sent back.
  std::string problem;
};

/// Parses a text frame. Never throws: bad JSON, a missing or unknown `op`, missing or
/// ill-typed fields and ids outside uint32 give kInvalid with the reason; an op of the spec
/// that this server did not announce in its capabilities gives kUnsupported.
ClientRequest parse_client_text(std::string_view text);
/// A binary frame from a client: this server announces no capability that takes one.
ClientRequest parse_client_binary(const std::uint8_t* data, std::size_t size);

}  // namespace sbnav::bridge
