#pragma once
/// @file
/// The acoustic packets between the AUV and its beacon (ASV), small enough for one EvoLogics
/// instant message (64 bytes), authenticated with HMAC-SHA256 under a pre-shared key,
/// truncated to 8 bytes, and numbered so that replays are refused.
///
/// Two message types: the AUV's ping (its sequence is what the beacon's reply echoes) and the
/// beacon's reply (its position at the instant the ping arrived). Either may carry the
/// sender's latest navigation estimate, which the receiver relays (the ASV to the surface,
/// for the operator).
///
/// Wire format, big-endian, offsets in bytes:
///
///   0  u8   version (1)
///   1  u8   type: 1 ping, 2 reply
///   2  u8   sender id (the sender's modem address)
///   3  u8   flags: 0x01 estimate block present, 0x02 position valid, 0x04 position
///           extrapolated (beyond the last GNSS fix), 0x08 differential/RTK; others zero
///   4  u32  sequence, strictly increasing per sender
///   8  i64  time_ns: the sender's UTC clock, ns since the Unix epoch (reply: the instant
///           its position refers to, i.e. the ping's arrival)
///   reply only:
///   16 u32  ping sequence answered
///   20 i32  latitude, 1e-7 deg (about 1.1 cm; INT32_MIN: unknown)
///   24 i32  longitude, 1e-7 deg (INT32_MIN: unknown)
///   28 i32  depth of the transducer, mm, positive down (INT32_MIN: unknown)
///   32 u16  horizontal accuracy (1-sigma), cm (0xFFFF: unknown or above 655.34 m)
///   estimate block (flag 0x01), 20 bytes:
///   +0 i64  stamp_ns of the estimate
///   +8 i32  latitude, 1e-7 deg
///   +12 i32 longitude, 1e-7 deg
///   +16 u16 depth, dm (0xFFFF: unknown)
///   +18 u16 horizontal 1-sigma, dm (0xFFFF: unknown or above 6553.4 m)
///   last 8  HMAC-SHA256(key, every byte before it), first 8 bytes
///
/// Sizes: ping 24 bytes (44 with an estimate), reply 42 (62).
///
/// Precision: latitude and longitude round to 1e-7 deg (at most 5.6 mm north, 5.6 mm * cos
/// (lat) east of the value encoded), depth to 0.5 mm, accuracy to 0.5 cm; the estimate's depth
/// and sigma to 5 cm. Times are exact.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sbnav::drivers::beacon_packet {

inline constexpr std::size_t kMaxPacketBytes = 64;
inline constexpr std::size_t kMacBytes = 8;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kPingBytes = 24;
inline constexpr std::size_t kReplyBytes = 42;
inline constexpr std::size_t kEstimateBytes = 20;

enum class MessageType : std::uint8_t { kPing = 1, kReply = 2 };

namespace flags {
inline constexpr std::uint8_t kEstimate = 0x01;  ///< set by encode() from Packet::estimate
inline constexpr std::uint8_t kPositionValid = 0x02;
inline constexpr std::uint8_t kExtrapolated = 0x04;
inline constexpr std::uint8_t kDifferential = 0x08;
}  // namespace flags

/// A navigation estimate carried for relay.
struct Estimate {
  std::int64_t stamp_ns = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double depth_m = std::numeric_limits<double>::quiet_NaN();    ///< NaN: unknown
  double sigma_h_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: unknown
};

struct Packet {
  MessageType type = MessageType::kReply;
  std::uint8_t sender_id = 0;
  /// flags::kPositionValid | kExtrapolated | kDifferential (replies only); kEstimate follows
  /// `estimate`.
  std::uint8_t flags = 0;
  std::uint32_t sequence = 0;
  std::int64_t time_ns = 0;
  // Reply only (NaN: unknown; latitude and longitude must be known when kPositionValid):
  std::uint32_t ping_sequence = 0;
  double lat_deg = std::numeric_limits<double>::quiet_NaN();
  double lon_deg = std::numeric_limits<double>::quiet_NaN();
  double depth_m = std::numeric_limits<double>::quiet_NaN();
  double accuracy_m = std::numeric_limits<double>::quiet_NaN();
  std::optional<Estimate> estimate;
};

/// A pre-shared key (at least 16 bytes; std::invalid_argument otherwise).
class Key {
 public:
  explicit Key(std::vector<std::uint8_t> bytes);
  /// From hexadecimal text (e.g. a parameter file); std::invalid_argument on bad text.
  static Key from_hex(std::string_view hex);
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

struct Encoded {
  std::array<std::uint8_t, kMaxPacketBytes> bytes{};
  std::size_t size = 0;
  std::string_view view() const { return {reinterpret_cast<const char*>(bytes.data()), size}; }
};

/// Serialises and authenticates `p`. Values that cannot be represented (NaN latitude with
/// kPositionValid, latitude outside +-90, longitude outside +-180, depth beyond +-2147 km,
/// flags other than the documented ones, ping flags other than kEstimate) throw
/// std::invalid_argument: that is the sender's bug, not the channel's.
Encoded encode(const Packet& p, const Key& key);

/// The truncated HMAC-SHA256 of `data` (what the last kMacBytes of a packet hold).
std::array<std::uint8_t, kMacBytes> mac(const Key& key, std::string_view data);

enum class Verdict : std::uint8_t {
  kAccepted,
  kBadLength,  ///< not a size this version defines
  kBadVersion,
  kBadMac,  ///< forged, corrupted, truncated to another valid size, or another key
  kBadType,
  kBadField,  ///< authentic but out of range (a sender bug)
  kReplayed,  ///< sequence not above the last accepted from that sender
  kStale,     ///< older than max_age_ns
  kFuture,    ///< more than max_future_ns ahead of the receiver's clock
};

const char* to_string(Verdict v);

/// Checks length, version, MAC (in constant time), type and fields; no replay state.
Verdict decode(std::string_view bytes, const Key& key, Packet& out);

struct ReceiverConfig {
  std::int64_t max_age_ns = 0;     ///< 0: no staleness check
  std::int64_t max_future_ns = 0;  ///< 0: no check of packets from the future
};

struct ReceiverCounters {
  std::uint64_t accepted = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t bad_version = 0;
  std::uint64_t bad_mac = 0;
  std::uint64_t bad_type = 0;
  std::uint64_t bad_field = 0;
  std::uint64_t replayed = 0;
  std::uint64_t stale = 0;
  std::uint64_t future = 0;

  template <typename F>
  void for_each(F&& f) const {
    f("accepted", accepted);
    f("bad_length", bad_length);
    f("bad_version", bad_version);
    f("bad_mac", bad_mac);
    f("bad_type", bad_type);
    f("bad_field", bad_field);
    f("replayed", replayed);
    f("stale", stale);
    f("future", future);
  }
};

/// decode() plus replay protection: per sender id, a packet is accepted only if its sequence
/// is above the last accepted one (instant-message retries deliver duplicates: refused as
/// replays), and, with the clock checks on, if its time is recent. The replay state starts
/// empty: a sender must not restart its sequence at a lower number (seed it from its clock,
/// e.g. UTC seconds, or persist it); the staleness check bounds what a replay right after the
/// receiver's own restart can achieve.
class Receiver {
 public:
  explicit Receiver(Key key, ReceiverConfig cfg = {});

  Verdict accept(std::string_view bytes, std::int64_t now_ns, Packet& out);

  /// Last accepted sequence from `sender`, if any.
  std::optional<std::uint32_t> last_sequence(std::uint8_t sender) const;

  const ReceiverCounters& counters() const { return counters_; }

 private:
  Key key_;
  ReceiverConfig cfg_;
  std::array<std::uint32_t, 256> last_{};
  std::array<bool, 256> seen_{};
  ReceiverCounters counters_;
};

/// Numbers and authenticates outgoing packets of one sender.
class Sender {
 public:
  Sender(Key key, std::uint8_t sender_id, std::uint32_t first_sequence);

  /// Sets sender_id and the next sequence on `p` and encodes it.
  Encoded send(Packet p);

  std::uint32_t next_sequence() const { return next_; }

 private:
  Key key_;
  std::uint8_t id_;
  std::uint32_t next_;
};

}  // namespace sbnav::drivers::beacon_packet
