#include "sbnav/drivers/beacon_packet/packet.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cmath>
#include <stdexcept>

namespace sbnav::drivers::beacon_packet {

namespace {

constexpr std::int32_t kUnknown32 = std::numeric_limits<std::int32_t>::min();
constexpr std::uint16_t kUnknown16 = 0xFFFF;
constexpr std::uint8_t kKnownFlags =
    flags::kEstimate | flags::kPositionValid | flags::kExtrapolated | flags::kDifferential;

class Writer {
 public:
  explicit Writer(Encoded& e) : e_(e) {}
  void u8(std::uint8_t v) { e_.bytes[e_.size++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v >> 8));
    u8(static_cast<std::uint8_t>(v));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v >> 16));
    u16(static_cast<std::uint16_t>(v));
  }
  void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v >> 32));
    u32(static_cast<std::uint32_t>(v));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }

 private:
  Encoded& e_;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* p) : p_(p) {}
  std::uint8_t u8() { return *p_++; }
  std::uint16_t u16() {
    const auto hi = static_cast<std::uint16_t>(u8());
    return static_cast<std::uint16_t>((hi << 8) | u8());
  }
  std::uint32_t u32() {
    const std::uint32_t hi = u16();
    return (hi << 16) | u16();
  }
  std::uint64_t u64() {
    const std::uint64_t hi = u32();
    return (hi << 32) | u32();
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }

 private:
  const std::uint8_t* p_;
};

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("beacon packet: " + what);
}

std::int32_t angle_e7(double deg, double limit, const char* name, bool allow_unknown) {
  if (std::isnan(deg)) {
    if (!allow_unknown) bad(std::string(name) + " unknown");
    return kUnknown32;
  }
  if (!(std::fabs(deg) <= limit)) bad(std::string(name) + " out of range");
  return static_cast<std::int32_t>(std::llround(deg * 1e7));
}

// Non-negative quantity in `unit` metres, NaN or too large -> unknown.
std::uint16_t positive16(double v_m, double unit_m, const char* name) {
  if (std::isnan(v_m)) return kUnknown16;
  if (!(v_m >= 0.0) || std::isinf(v_m)) bad(std::string(name) + " negative or infinite");
  const double q = std::round(v_m / unit_m);
  return q >= kUnknown16 ? kUnknown16 : static_cast<std::uint16_t>(q);
}

double from_e7(std::int32_t v) {
  return v == kUnknown32 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(v) * 1e-7;
}

double from16(std::uint16_t v, double unit_m) {
  return v == kUnknown16 ? std::numeric_limits<double>::quiet_NaN() : v * unit_m;
}

bool angle_ok(std::int32_t v, std::int32_t limit_e7) { return v >= -limit_e7 && v <= limit_e7; }

void hmac8(const Key& key, const std::uint8_t* data, std::size_t n, std::uint8_t* out) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int md_len = 0;
  const auto& k = key.bytes();
  if (HMAC(EVP_sha256(), k.data(), static_cast<int>(k.size()), data, n, md.data(), &md_len) ==
          nullptr ||
      md_len < kMacBytes) {
    throw std::runtime_error("beacon packet: HMAC-SHA256 failed (OpenSSL)");
  }
  std::copy(md.begin(), md.begin() + kMacBytes, out);
}

std::size_t expected_size(MessageType type, bool estimate) {
  return (type == MessageType::kPing ? kPingBytes : kReplyBytes) + (estimate ? kEstimateBytes : 0);
}

}  // namespace

Key::Key(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {
  if (bytes_.size() < 16) bad("key shorter than 16 bytes");
}

Key Key::from_hex(std::string_view hex) {
  if (hex.size() % 2 != 0) bad("key hex text of odd length");
  std::vector<std::uint8_t> b;
  b.reserve(hex.size() / 2);
  const auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = nibble(hex[i]);
    const int lo = nibble(hex[i + 1]);
    if (hi < 0 || lo < 0) bad("key hex text holds a non-hex character");
    b.push_back(static_cast<std::uint8_t>(hi * 16 + lo));
  }
  return Key(std::move(b));
}

Encoded encode(const Packet& p, const Key& key) {
  if (p.type != MessageType::kPing && p.type != MessageType::kReply) bad("unknown type");
  if ((p.flags & ~kKnownFlags) != 0) bad("undefined flags");
  if (p.type == MessageType::kPing && (p.flags & ~flags::kEstimate) != 0) {
    bad("position flags on a ping");
  }
  std::uint8_t f = static_cast<std::uint8_t>(p.flags & ~flags::kEstimate);
  if (p.estimate) f |= flags::kEstimate;

  Encoded e;
  Writer w(e);
  w.u8(kVersion);
  w.u8(static_cast<std::uint8_t>(p.type));
  w.u8(p.sender_id);
  w.u8(f);
  w.u32(p.sequence);
  w.i64(p.time_ns);
  if (p.type == MessageType::kReply) {
    const bool valid = (p.flags & flags::kPositionValid) != 0;
    w.u32(p.ping_sequence);
    w.i32(angle_e7(p.lat_deg, 90.0, "latitude", !valid));
    w.i32(angle_e7(p.lon_deg, 180.0, "longitude", !valid));
    if (std::isnan(p.depth_m)) {
      w.i32(kUnknown32);
    } else {
      const double mm = std::round(p.depth_m * 1000.0);
      if (!(std::fabs(mm) <= 2147483647.0)) bad("depth out of range");
      w.i32(static_cast<std::int32_t>(mm));
    }
    w.u16(positive16(p.accuracy_m, 0.01, "accuracy"));
  }
  if (p.estimate) {
    const Estimate& est = *p.estimate;
    w.i64(est.stamp_ns);
    w.i32(angle_e7(est.lat_deg, 90.0, "estimate latitude", false));
    w.i32(angle_e7(est.lon_deg, 180.0, "estimate longitude", false));
    w.u16(positive16(est.depth_m, 0.1, "estimate depth"));
    w.u16(positive16(est.sigma_h_m, 0.1, "estimate sigma"));
  }
  hmac8(key, e.bytes.data(), e.size, e.bytes.data() + e.size);
  e.size += kMacBytes;
  return e;
}

std::array<std::uint8_t, kMacBytes> mac(const Key& key, std::string_view data) {
  std::array<std::uint8_t, kMacBytes> out{};
  hmac8(key, reinterpret_cast<const std::uint8_t*>(data.data()), data.size(), out.data());
  return out;
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kBadLength:
      return "bad_length";
    case Verdict::kBadVersion:
      return "bad_version";
    case Verdict::kBadMac:
      return "bad_mac";
    case Verdict::kBadType:
      return "bad_type";
    case Verdict::kBadField:
      return "bad_field";
    case Verdict::kReplayed:
      return "replayed";
    case Verdict::kStale:
      return "stale";
    case Verdict::kFuture:
      return "future";
  }
  return "?";
}

Verdict decode(std::string_view bytes, const Key& key, Packet& out) {
  const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const std::size_t n = bytes.size();
  if (n < kPingBytes || n > kMaxPacketBytes) return Verdict::kBadLength;
  if (b[0] != kVersion) return Verdict::kBadVersion;
  std::array<std::uint8_t, kMacBytes> expect{};
  hmac8(key, b, n - kMacBytes, expect.data());
  if (CRYPTO_memcmp(expect.data(), b + n - kMacBytes, kMacBytes) != 0) return Verdict::kBadMac;

  Reader r(b + 1);
  const std::uint8_t type = r.u8();
  if (type != static_cast<std::uint8_t>(MessageType::kPing) &&
      type != static_cast<std::uint8_t>(MessageType::kReply)) {
    return Verdict::kBadType;
  }
  Packet p;
  p.type = static_cast<MessageType>(type);
  p.sender_id = r.u8();
  const std::uint8_t f = r.u8();
  const bool has_estimate = (f & flags::kEstimate) != 0;
  if (n != expected_size(p.type, has_estimate)) return Verdict::kBadLength;
  if ((f & ~kKnownFlags) != 0) return Verdict::kBadField;
  if (p.type == MessageType::kPing && (f & ~flags::kEstimate) != 0) return Verdict::kBadField;
  p.flags = static_cast<std::uint8_t>(f & ~flags::kEstimate);
  p.sequence = r.u32();
  p.time_ns = r.i64();
  if (p.type == MessageType::kReply) {
    p.ping_sequence = r.u32();
    const std::int32_t lat = r.i32();
    const std::int32_t lon = r.i32();
    const std::int32_t depth = r.i32();
    const std::uint16_t acc = r.u16();
    const bool valid = (f & flags::kPositionValid) != 0;
    const bool lat_ok = lat == kUnknown32 ? !valid : angle_ok(lat, 900000000);
    const bool lon_ok = lon == kUnknown32 ? !valid : angle_ok(lon, 1800000000);
    if (!lat_ok || !lon_ok) return Verdict::kBadField;
    p.lat_deg = from_e7(lat);
    p.lon_deg = from_e7(lon);
    p.depth_m = depth == kUnknown32 ? std::numeric_limits<double>::quiet_NaN() : depth * 1e-3;
    p.accuracy_m = from16(acc, 0.01);
  }
  if (has_estimate) {
    Estimate est;
    est.stamp_ns = r.i64();
    const std::int32_t lat = r.i32();
    const std::int32_t lon = r.i32();
    if (!angle_ok(lat, 900000000) || !angle_ok(lon, 1800000000)) return Verdict::kBadField;
    est.lat_deg = from_e7(lat);
    est.lon_deg = from_e7(lon);
    est.depth_m = from16(r.u16(), 0.1);
    est.sigma_h_m = from16(r.u16(), 0.1);
    p.estimate = est;
  }
  out = p;
  return Verdict::kAccepted;
}

Receiver::Receiver(Key key, ReceiverConfig cfg) : key_(std::move(key)), cfg_(cfg) {
  if (cfg_.max_age_ns < 0 || cfg_.max_future_ns < 0) {
    throw std::invalid_argument("beacon receiver: negative time limits");
  }
}

Verdict Receiver::accept(std::string_view bytes, std::int64_t now_ns, Packet& out) {
  Packet p;
  Verdict v = decode(bytes, key_, p);
  if (v == Verdict::kAccepted) {
    // Differences of two int64 as uint64: exact whenever the first is the larger.
    const auto diff = [](std::int64_t a, std::int64_t b) {
      return static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b);
    };
    if (seen_[p.sender_id] && p.sequence <= last_[p.sender_id]) {
      v = Verdict::kReplayed;
    } else if (cfg_.max_age_ns > 0 && p.time_ns < now_ns &&
               diff(now_ns, p.time_ns) > static_cast<std::uint64_t>(cfg_.max_age_ns)) {
      v = Verdict::kStale;
    } else if (cfg_.max_future_ns > 0 && p.time_ns > now_ns &&
               diff(p.time_ns, now_ns) > static_cast<std::uint64_t>(cfg_.max_future_ns)) {
      v = Verdict::kFuture;
    }
  }
  switch (v) {
    case Verdict::kAccepted:
      ++counters_.accepted;
      seen_[p.sender_id] = true;
      last_[p.sender_id] = p.sequence;
      out = p;
      break;
    case Verdict::kBadLength:
      ++counters_.bad_length;
      break;
    case Verdict::kBadVersion:
      ++counters_.bad_version;
      break;
    case Verdict::kBadMac:
      ++counters_.bad_mac;
      break;
    case Verdict::kBadType:
      ++counters_.bad_type;
      break;
    case Verdict::kBadField:
      ++counters_.bad_field;
      break;
    case Verdict::kReplayed:
      ++counters_.replayed;
      break;
    case Verdict::kStale:
      ++counters_.stale;
      break;
    case Verdict::kFuture:
      ++counters_.future;
      break;
  }
  return v;
}

std::optional<std::uint32_t> Receiver::last_sequence(std::uint8_t sender) const {
  if (!seen_[sender]) return std::nullopt;
  return last_[sender];
}

Sender::Sender(Key key, std::uint8_t sender_id, std::uint32_t first_sequence)
    : key_(std::move(key)), id_(sender_id), next_(first_sequence) {}

Encoded Sender::send(Packet p) {
  if (next_ == std::numeric_limits<std::uint32_t>::max()) {
    throw std::overflow_error("beacon sender: sequence numbers exhausted; rekey");
  }
  p.sender_id = id_;
  p.sequence = next_;
  Encoded e = encode(p, key_);
  ++next_;
  return e;
}

}  // namespace sbnav::drivers::beacon_packet
