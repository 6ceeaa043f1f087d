// Internal: byte order helpers shared by the CDR decoder and encoder.
#pragma once

#include <cstdint>
#include <string>

namespace sbnav::recorder::schema {

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

inline uint8_t byte_swap(uint8_t v) { return v; }
inline uint16_t byte_swap(uint16_t v) { return __builtin_bswap16(v); }
inline uint32_t byte_swap(uint32_t v) { return __builtin_bswap32(v); }
inline uint64_t byte_swap(uint64_t v) { return __builtin_bswap64(v); }

inline std::string hex16(unsigned v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x0000";
  for (int k = 0; k < 4; ++k) s[static_cast<std::size_t>(5 - k)] = digits[(v >> (4 * k)) & 15];
  return s;
}

}  // namespace sbnav::recorder::schema
