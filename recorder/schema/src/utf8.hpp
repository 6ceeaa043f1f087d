// Internal: UTF-8 helpers for decoded strings (JSON text must be valid UTF-8).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace sbnav::recorder::schema {

// Appends `code` as UTF-8; surrogates and values above U+10FFFF become U+FFFD.
void append_utf8(std::string& out, uint32_t code);

// `bytes` with every byte that is not part of a well-formed UTF-8 sequence replaced by
// U+FFFD (overlong forms, surrogates and values above U+10FFFF are not well-formed).
std::string sanitize_utf8(const char* bytes, std::size_t size);

// The code point of a string holding exactly one UTF-8 character, or -1.
int64_t single_code_point(const std::string& s);

}  // namespace sbnav::recorder::schema
