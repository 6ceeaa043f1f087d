// libFuzzer target of the beacon packet decoder and receiver. Random bytes almost never carry
// a good MAC, so the input is also tried as a packet body with its MAC appended: that reaches
// the field checks, and an accepted packet must encode back to exactly the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "sbnav/drivers/beacon_packet/packet.hpp"

namespace {

using namespace sbnav::drivers::beacon_packet;

void require(bool ok) {
  if (!ok) std::abort();
}

const Key& key() {
  static const Key k = Key::from_hex("000102030405060708090a0b0c0d0e0f1011121314151617");
  return k;
}

void roundtrip(std::string_view bytes) {
  Packet p;
  if (decode(bytes, key(), p) != Verdict::kAccepted) return;
  const Encoded e = encode(p, key());
  require(e.view() == bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  roundtrip(in);

  std::string signed_body(in.substr(0, kMaxPacketBytes - kMacBytes));
  const auto m = mac(key(), signed_body);
  signed_body.append(reinterpret_cast<const char*>(m.data()), m.size());
  roundtrip(signed_body);

  Receiver rx(key(), ReceiverConfig{5'000'000'000, 1'000'000'000});
  Packet p;
  const std::int64_t now = size > 0 ? static_cast<std::int64_t>(data[0]) << 56 : 0;
  const Verdict first = rx.accept(signed_body, now, p);
  const Verdict again = rx.accept(signed_body, now, p);
  if (first == Verdict::kAccepted) require(again == Verdict::kReplayed);
  const auto& c = rx.counters();
  require(c.accepted + c.bad_length + c.bad_version + c.bad_mac + c.bad_type + c.bad_field +
              c.replayed + c.stale + c.future ==
          2);
  return 0;
}
