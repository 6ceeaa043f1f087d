/// @file
/// The IDL lexer: identifiers, numbers, string and character literals, punctuation,
/// comments and preprocessor lines.

#include "idl_lexer.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "sbnav/recorder/schema/types.hpp"
#include "utf8.hpp"

namespace sbnav::recorder::schema::idl {

[[noreturn]] void fail_at(const std::string& message, uint32_t line, uint32_t column) {
  throw IdlError(message, line, column);
}

namespace {

std::string printable(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string("'") + c + "'";
  static const char* hex = "0123456789abcdef";
  return std::string("byte 0x") + hex[u >> 4] + hex[u & 15];
}

bool ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool ident_char(char c) { return ident_start(c) || (c >= '0' && c <= '9'); }
bool digit(char c) { return c >= '0' && c <= '9'; }
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    for (;;) {
      const bool space = skip_space();
      Token t;
      t.line = line_;
      t.column = column();
      t.space_before = space;
      if (i_ >= s_.size()) {
        t.kind = Tok::end;
        out.push_back(std::move(t));
        return out;
      }
      at_line_start_ = false;
      const char c = s_[i_];
      if (c == 'L' && i_ + 1 < s_.size() && (s_[i_ + 1] == '"' || s_[i_ + 1] == '\'')) {
        fail("wide string and character literals are not supported");
      }
      if (ident_start(c)) {
        const std::size_t start = i_;
        while (i_ < s_.size() && ident_char(s_[i_])) ++i_;
        t.kind = Tok::ident;
        t.text = std::string(s_.substr(start, i_ - start));
      } else if (digit(c) || (c == '.' && i_ + 1 < s_.size() && digit(s_[i_ + 1]))) {
        number(t);
      } else if (c == '"') {
        t.kind = Tok::string;
        t.text = quoted('"', t);
      } else if (c == '\'') {
        t.kind = Tok::character;
        const std::string v = quoted('\'', t);
        if (v.size() != 1) fail_at("a character literal holds one character", t.line, t.column);
        t.integer = static_cast<unsigned char>(v[0]);
      } else if (c == ':' && i_ + 1 < s_.size() && s_[i_ + 1] == ':') {
        t.kind = Tok::punct;
        t.text = "::";
        i_ += 2;
      } else if (std::strchr("{}()[]<>;:,=@+-*/%|&^~", c) != nullptr) {
        t.kind = Tok::punct;
        t.text = std::string(1, c);
        ++i_;
      } else {
        fail("unexpected " + printable(c));
      }
      out.push_back(std::move(t));
    }
  }

 private:
  uint32_t column() const { return static_cast<uint32_t>(i_ - line_start_ + 1); }
  [[noreturn]] void fail(const std::string& message) const { fail_at(message, line_, column()); }
  void newline() {
    ++line_;
    line_start_ = i_;
    at_line_start_ = true;
  }

  // Whitespace, comments and preprocessor lines; true if anything was skipped.
  bool skip_space() {
    bool skipped = false;
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        ++i_;
        newline();
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i_;
      } else if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '/') {
        while (i_ < s_.size() && s_[i_] != '\n') ++i_;
      } else if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '*') {
        const uint32_t line = line_;
        const uint32_t col = column();
        i_ += 2;
        for (;;) {
          if (i_ + 1 >= s_.size()) fail_at("unterminated /* comment", line, col);
          if (s_[i_] == '*' && s_[i_ + 1] == '/') {
            i_ += 2;
            break;
          }
          if (s_[i_++] == '\n') newline();
        }
      } else if (c == '#' && at_line_start_) {
        directive();
      } else {
        break;
      }
      skipped = true;
    }
    return skipped;
  }

  void directive() {
    const uint32_t col = column();
    std::size_t j = i_ + 1;
    while (j < s_.size() && (s_[j] == ' ' || s_[j] == '\t')) ++j;
    const std::size_t name_start = j;
    while (j < s_.size() && ident_char(s_[j])) ++j;
    const std::string name(s_.substr(name_start, j - name_start));
    std::size_t end = s_.find('\n', j);
    if (end == std::string_view::npos) end = s_.size();
    if (name == "include") {
      std::string rest(s_.substr(j, end - j));
      while (!rest.empty() && (rest.back() == '\r' || rest.back() == ' ')) rest.pop_back();
      while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.erase(0, 1);
      fail_at("schema is not self-contained: #include " + rest + " (inline the included file)",
              line_, col);
    }
    if (name != "pragma") {
      fail_at("preprocessor directive #" + name + " is not supported", line_, col);
    }
    i_ = end;  // #pragma keylist and the like carry nothing the wire format needs
  }

  void number(Token& t) {
    const std::size_t start = i_;
    if (s_[i_] == '0' && i_ + 1 < s_.size() && (s_[i_ + 1] == 'x' || s_[i_ + 1] == 'X')) {
      i_ += 2;
      const std::size_t digits = i_;
      uint64_t v = 0;
      for (; i_ < s_.size() && hex_value(s_[i_]) >= 0; ++i_) {
        if (v >> 60) fail_at("integer literal does not fit in 64 bits", t.line, t.column);
        v = v * 16 + static_cast<uint64_t>(hex_value(s_[i_]));
      }
      if (i_ == digits) fail_at("hexadecimal literal without digits", t.line, t.column);
      t.kind = Tok::integer;
      t.integer = v;
    } else {
      while (i_ < s_.size() && digit(s_[i_])) ++i_;
      bool is_float = false;
      if (i_ < s_.size() && s_[i_] == '.') {
        is_float = true;
        ++i_;
        while (i_ < s_.size() && digit(s_[i_])) ++i_;
      }
      if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
        is_float = true;
        ++i_;
        if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
        const std::size_t exp_digits = i_;
        while (i_ < s_.size() && digit(s_[i_])) ++i_;
        if (i_ == exp_digits) fail_at("exponent without digits", t.line, t.column);
      }
      const std::string_view lit = s_.substr(start, i_ - start);
      if (is_float) {
        double v = 0;
        const auto r = std::from_chars(lit.data(), lit.data() + lit.size(), v);
        if (r.ec != std::errc() || !std::isfinite(v)) {
          fail_at("floating-point literal out of range", t.line, t.column);
        }
        t.kind = Tok::floating;
        t.floating = v;
      } else {
        const bool octal = lit.size() > 1 && lit[0] == '0';
        const uint64_t base = octal ? 8 : 10;
        uint64_t v = 0;
        for (char c : lit) {
          const auto d = static_cast<uint64_t>(c - '0');
          if (d >= base) fail_at("bad digit in octal literal", t.line, t.column);
          if (__builtin_mul_overflow(v, base, &v) || __builtin_add_overflow(v, d, &v)) {
            fail_at("integer literal does not fit in 64 bits", t.line, t.column);
          }
        }
        t.kind = Tok::integer;
        t.integer = v;
      }
    }
    if (i_ < s_.size() && (ident_char(s_[i_]) || s_[i_] == '.')) {
      fail_at("bad number literal (fixed-point 'd' literals are not supported)", t.line, t.column);
    }
  }

  // A "..." or '...' literal, escapes decoded.
  std::string quoted(char quote, const Token& t) {
    std::string out;
    ++i_;
    for (;;) {
      if (i_ >= s_.size() || s_[i_] == '\n') {
        fail_at(quote == '"' ? "unterminated string literal" : "unterminated character literal",
                t.line, t.column);
      }
      const char c = s_[i_++];
      if (c == quote) break;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) fail_at("unterminated literal", t.line, t.column);
      const char e = s_[i_++];
      uint32_t code = 0;
      switch (e) {
        case 'n':
          out += '\n';
          continue;
        case 't':
          out += '\t';
          continue;
        case 'v':
          out += '\v';
          continue;
        case 'b':
          out += '\b';
          continue;
        case 'r':
          out += '\r';
          continue;
        case 'f':
          out += '\f';
          continue;
        case 'a':
          out += '\a';
          continue;
        case '\\':
          out += '\\';
          continue;
        case '?':
          out += '?';
          continue;
        case '\'':
          out += '\'';
          continue;
        case '"':
          out += '"';
          continue;
        case 'x':
        case 'u': {
          const int max_digits = e == 'x' ? 2 : 4;
          int n = 0;
          for (; n < max_digits && i_ < s_.size() && hex_value(s_[i_]) >= 0; ++n, ++i_) {
            code = code * 16 + static_cast<uint32_t>(hex_value(s_[i_]));
          }
          if (n == 0) fail_at("escape without hexadecimal digits", line_, column());
          if (e == 'u') {
            append_utf8(out, code);
            if (code == 0) fail_at("a literal cannot contain NUL", t.line, t.column);
            continue;
          }
          break;
        }
        default:
          if (e >= '0' && e <= '7') {
            code = static_cast<uint32_t>(e - '0');
            for (int n = 1; n < 3 && i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '7'; ++n) {
              code = code * 8 + static_cast<uint32_t>(s_[i_++] - '0');
            }
            if (code > 255) fail_at("octal escape above \\377", t.line, t.column);
            break;
          }
          fail_at(std::string("unknown escape \\") + e, line_, column() - 1);
      }
      if (code == 0) fail_at("a literal cannot contain NUL", t.line, t.column);
      out += static_cast<char>(static_cast<unsigned char>(code));
    }
    return out;
  }

  std::string_view s_;
  std::size_t i_ = 0;
  uint32_t line_ = 1;
  std::size_t line_start_ = 0;
  bool at_line_start_ = true;
};

}  // namespace

std::vector<Token> lex(std::string_view text) { return Lexer(text).run(); }

}  // namespace sbnav::recorder::schema::idl
