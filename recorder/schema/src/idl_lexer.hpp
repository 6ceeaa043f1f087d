/// @file
/// The IDL lexer: tokens of OMG IDL text with their line and column (internal).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sbnav::recorder::schema::idl {

__extension__ typedef __int128 Int;
__extension__ typedef unsigned __int128 UInt;

enum class Tok { ident, integer, floating, string, character, punct, end };

struct Token {
  Tok kind = Tok::end;
  std::string text;  // identifier, punctuation, or the value of a string literal
  uint64_t integer = 0;
  double floating = 0;
  uint32_t line = 0;
  uint32_t column = 0;
  bool space_before = false;
};

/// Throws IdlError at line:column.
[[noreturn]] void fail_at(const std::string& message, uint32_t line, uint32_t column);

/// The tokens of `text`, ending with one Tok::end. Throws IdlError.
std::vector<Token> lex(std::string_view text);

}  // namespace sbnav::recorder::schema::idl
