#include "sbnav/bridge/protocol.hpp"

#include <algorithm>
#include <set>

namespace sbnav::bridge {
namespace {

using json = nlohmann::json;

/// A JSON number that is a whole number in 0..2^32-1 (the spec's ids are uint32).
bool as_u32(const json& v, std::uint32_t& out) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > 0xffffffffu) return false;
    out = static_cast<std::uint32_t>(u);
    return true;
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < 0 || i > 0xffffffffll) return false;
    out = static_cast<std::uint32_t>(i);
    return true;
  }
  if (v.is_number_float()) {  // JavaScript numbers: 3.0 is an integer there
    const double d = v.get<double>();
    if (!(d >= 0.0 && d <= 4294967295.0) || d != static_cast<double>(static_cast<std::uint64_t>(d))) return false;
    out = static_cast<std::uint32_t>(d);
    return true;
  }
  return false;
}

ClientRequest invalid(std::string why) {
  ClientRequest r;
  r.kind = ClientRequest::Kind::kInvalid;
  r.problem = std::move(why);
  return r;
}

// Client ops of the spec that need a capability this server does not announce.
const std::set<std::string>& capability_ops() {
  static const std::set<std::string> ops = {
      "advertise", "unadvertise", "getParameters", "setParameters", "subscribeParameterUpdates",
      "unsubscribeParameterUpdates", "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset"};
  return ops;
}

}  // namespace

bool Channel::operator==(const Channel& o) const {
  return topic == o.topic && encoding == o.encoding && schema_name == o.schema_name && schema == o.schema &&
         schema_encoding == o.schema_encoding;
}

std::string server_info_json(const std::string& name, const std::vector<std::string>& capabilities,
                             const std::string& session_id, const json& metadata) {
  json j = {{"op", "serverInfo"}, {"name", name}, {"capabilities", capabilities}, {"sessionId", session_id}};
  if (metadata.is_object() && !metadata.empty()) j["metadata"] = metadata;
  return j.dump();
}

std::string status_json(StatusLevel level, const std::string& message, const std::string& id) {
  json j = {{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}};
  if (!id.empty()) j["id"] = id;
  // A message from a peer may hold bytes that are not UTF-8: replace them rather than throw.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    json e = {{"id", c.id}, {"topic", c.topic}, {"encoding", c.encoding}, {"schemaName", c.schema_name},
              {"schema", c.schema}};
    if (!c.schema_encoding.empty()) e["schemaEncoding"] = c.schema_encoding;
    list.push_back(std::move(e));
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string unadvertise_json(const std::vector<ChannelId>& ids) {
  return json{{"op", "unadvertise"}, {"channelIds", ids}}.dump();
}

std::array<std::uint8_t, 13> message_data_header(SubscriptionId subscription, std::uint64_t receive_ns) {
  std::array<std::uint8_t, 13> h{};
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<std::uint8_t>(subscription >> (8 * i));
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<std::uint8_t>(receive_ns >> (8 * i));
  return h;
}

std::vector<std::uint8_t> message_data_frame(SubscriptionId subscription, std::uint64_t receive_ns,
                                             const std::uint8_t* payload, std::size_t size) {
  const auto h = message_data_header(subscription, receive_ns);
  std::vector<std::uint8_t> f(h.size() + size);
  std::copy(h.begin(), h.end(), f.begin());
  if (size > 0) std::copy(payload, payload + size, f.begin() + static_cast<std::ptrdiff_t>(h.size()));
  return f;
}

ClientRequest parse_client_text(std::string_view text) {
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return invalid("not JSON");
  if (!j.is_object()) return invalid("not a JSON object");
  const auto op_it = j.find("op");
  if (op_it == j.end() || !op_it->is_string()) return invalid("no string field 'op'");
  const std::string op = op_it->get<std::string>();
  ClientRequest r;
  if (op == "subscribe") {
    const auto s = j.find("subscriptions");
    if (s == j.end() || !s->is_array()) return invalid("subscribe: no array 'subscriptions'");
    for (const auto& e : *s) {
      std::uint32_t id = 0, channel = 0;
      if (!e.is_object() || !e.contains("id") || !e.contains("channelId") || !as_u32(e["id"], id) ||
          !as_u32(e["channelId"], channel))
        return invalid("subscribe: each subscription needs uint32 'id' and 'channelId'");
      r.subscribe.emplace_back(id, channel);
    }
    r.kind = ClientRequest::Kind::kSubscribe;
    return r;
  }
  if (op == "unsubscribe") {
    const auto s = j.find("subscriptionIds");
    if (s == j.end() || !s->is_array()) return invalid("unsubscribe: no array 'subscriptionIds'");
    for (const auto& e : *s) {
      std::uint32_t id = 0;
      if (!as_u32(e, id)) return invalid("unsubscribe: subscription ids must be uint32");
      r.unsubscribe.push_back(id);
    }
    r.kind = ClientRequest::Kind::kUnsubscribe;
    return r;
  }
  if (capability_ops().count(op)) {
    r.kind = ClientRequest::Kind::kUnsupported;
    r.problem = "op '" + op + "' needs a capability this server does not have";
    return r;
  }
  // The op is echoed back: keep it short.
  return invalid("unknown op '" + op.substr(0, 64) + "'");
}

ClientRequest parse_client_binary(const std::uint8_t* data, std::size_t size) {
  ClientRequest r;
  r.kind = ClientRequest::Kind::kUnsupported;
  const int opcode = size > 0 ? data[0] : -1;
  r.problem = opcode < 0 ? "empty binary frame"
                         : "binary opcode " + std::to_string(opcode) +
                               " not supported (no clientPublish or services capability)";
  return r;
}

}  // namespace sbnav::bridge
