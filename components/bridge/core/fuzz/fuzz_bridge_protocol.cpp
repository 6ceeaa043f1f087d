// The bridge's parsing of client frames. The first byte picks the frame kind (even: text, odd:
// binary); the rest is the frame. Each parsed request is applied to a session over a small
// channel table, and the status messages it yields are built, as the server does.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "sbnav/bridge/protocol.hpp"
#include "sbnav/bridge/session.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sbnav::bridge;
  if (size == 0) return 0;
  ChannelTable channels;
  for (const char* t : {"rt/sbnav/auv1/dvl", "rt/sbnav/auv1/nav", "foxglove/scene"})
    channels.add({0, t, "cdr", "sbnav::msg::X", "struct X { long a; };", "omgidl"});
  const bool text = (data[0] & 1) == 0;
  const ClientRequest r = text ? parse_client_text(std::string_view(reinterpret_cast<const char*>(data + 1), size - 1))
                               : parse_client_binary(data + 1, size - 1);
  Session s;
  for (int round = 0; round < 2; ++round) {  // twice: the second meets the first's subscriptions
    const auto o = s.apply(r, channels);
    for (const auto& [level, message] : o.statuses) (void)status_json(level, message);
  }
  for (const ChannelId c : {1u, 2u, 3u}) {
    if (const auto sub = s.subscription(c)) (void)message_data_frame(*sub, 1, data, size);
    s.drop_channel(c);
  }
  return 0;
}
