#include "sbnav/drivers/common/text.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace sbnav::drivers::common {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// One optional sign: "+" is dropped (from_chars takes only "-"), "+-" is not a number.
bool strip_plus(std::string_view& s) {
  if (s.empty() || s.front() != '+') return true;
  s.remove_prefix(1);
  return s.empty() || s.front() != '-';
}

}  // namespace

std::string_view trim(std::string_view s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return s.substr(b, e - b);
}

bool parse_int(std::string_view s, std::int64_t& out) {
  if (!strip_plus(s)) return false;
  const std::size_t digits_from = (!s.empty() && s.front() == '-') ? 1 : 0;
  if (s.size() <= digits_from) return false;
  for (std::size_t i = digits_from; i < s.size(); ++i) {
    if (!is_digit(s[i])) return false;
  }
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return false;
  out = v;
  return true;
}

bool parse_hex(std::string_view s, std::uint64_t& out) {
  if (s.empty() || s.size() > 16) return false;
  std::uint64_t v = 0;
  for (const char c : s) {
    unsigned d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<unsigned>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<unsigned>(c - 'a' + 10);
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<unsigned>(c - 'A' + 10);
    } else {
      return false;
    }
    v = (v << 4) | d;
  }
  out = v;
  return true;
}

bool parse_double(std::string_view s, double& out) {
  if (!strip_plus(s)) return false;
  std::size_t i = (!s.empty() && s.front() == '-') ? 1 : 0;
  bool digit = false;
  bool dot = false;
  for (; i < s.size(); ++i) {
    if (is_digit(s[i])) {
      digit = true;
    } else if (s[i] == '.' && !dot) {
      dot = true;
    } else {
      return false;
    }
  }
  if (!digit) return false;
  double v = 0.0;
  const auto [ptr, ec] =
      std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::fixed);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::size_t split(std::string_view s, char sep, std::string_view* out, std::size_t max) {
  std::size_t n = 0;
  std::size_t from = 0;
  while (true) {
    const std::size_t at = s.find(sep, from);
    const std::size_t end = at == std::string_view::npos ? s.size() : at;
    if (n < max) out[n] = s.substr(from, end - from);
    ++n;
    if (at == std::string_view::npos) return n;
    from = at + 1;
  }
}

bool printable(std::string_view s) {
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u > 0x7E) return false;
  }
  return true;
}

}  // namespace sbnav::drivers::common
