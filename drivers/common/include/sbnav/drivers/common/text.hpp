#pragma once
/// @file
/// Field-level text helpers shared by the ASCII protocol parsers. Locale-free, no allocation,
/// and strict: a field parses only if the whole of it is a number of the expected form.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sbnav::drivers::common {

/// The field without leading and trailing spaces and tabs.
std::string_view trim(std::string_view s);

/// Decimal integer with an optional sign ("+12", "-3", "0042"); nothing else.
bool parse_int(std::string_view s, std::int64_t& out);

/// Hexadecimal integer, digits only (no "0x", no sign), at most 16 digits.
bool parse_hex(std::string_view s, std::uint64_t& out);

/// Fixed-point decimal with an optional sign ("-2.31", "+.5", "17", "3."); no exponent, no
/// "nan" or "inf"; the result is finite.
bool parse_double(std::string_view s, double& out);

/// Splits `s` at every `sep` into at most `max` fields written to `out`. Returns the number of
/// fields `s` has (which is larger than `max` when they did not all fit: only the first `max`
/// are written). An empty `s` has one (empty) field.
std::size_t split(std::string_view s, char sep, std::string_view* out, std::size_t max);

/// True if every byte is printable ASCII (0x20..0x7E) or a tab.
bool printable(std::string_view s);

}  // namespace sbnav::drivers::common
