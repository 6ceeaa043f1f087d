// OMG IDL 4 subset parser: modules, structs (with inheritance and forward declarations),
// unions, enums, typedefs, constants, sequences, strings, arrays and annotations; what
// fastddsgen, ROS 2 (rosidl) and Foxglove schemas use. Anything else is refused with
// line:column.
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <unordered_set>

#include "registry_impl.hpp"
#include "utf8.hpp"

namespace sbnav::schema {
namespace {

__extension__ typedef __int128 Int;
__extension__ typedef unsigned __int128 UInt;

constexpr int kMaxNesting = 100;
constexpr Int kIntMin = static_cast<Int>(std::numeric_limits<int64_t>::min());
constexpr Int kIntMax = static_cast<Int>(std::numeric_limits<uint64_t>::max());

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

[[noreturn]] void fail_at(const std::string& message, uint32_t line, uint32_t column) {
  throw IdlError(message, line, column);
}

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

// Words that cannot name a declaration (they start a type or a definition). An identifier
// with a leading underscore escapes them, as in IDL: `_module` declares `module`.
const std::unordered_set<std::string>& reserved_words() {
  static const std::unordered_set<std::string> words = {
      "module", "struct",    "union",     "enum",      "typedef", "const",   "sequence",
      "string", "wstring",   "boolean",   "octet",     "char",    "wchar",   "short",
      "long",   "unsigned",  "float",     "double",    "fixed",   "any",     "Object",
      "int8",   "uint8",     "int16",     "uint16",    "int32",   "uint32",  "int64",
      "uint64", "switch",    "case",      "default",   "TRUE",    "FALSE",   "map",
      "native", "interface", "exception", "valuetype", "bitset",  "bitmask", "ValueBase"};
  return words;
}

struct Value {
  enum class Kind { integer, floating, string, boolean } kind = Kind::integer;
  Int i = 0;
  double f = 0;
  std::string s;
  bool b = false;
  const EnumDef* enum_def = nullptr;  // the value is an enumerator of this enum
};

struct Annotations {
  bool key = false;
  bool optional = false;
  bool non_serialized = false;
  std::optional<Extensibility> extensibility;
  std::optional<Int> value;
};

struct ScopedName {
  std::string text;  // as written, without a leading "::"
  bool absolute = false;
  std::string last;
};

std::string int_text(Int v) {
  if (v == 0) return "0";
  const bool neg = v < 0;
  UInt u = neg ? static_cast<UInt>(-v) : static_cast<UInt>(v);
  std::string s;
  while (u != 0) {
    s.insert(s.begin(), static_cast<char>('0' + static_cast<int>(u % 10)));
    u /= 10;
  }
  return neg ? "-" + s : s;
}

bool int_range(TypeKind kind, Int& lo, Int& hi) {
  switch (kind) {
    case TypeKind::octet:
    case TypeKind::uint8:
      lo = 0;
      hi = 255;
      return true;
    case TypeKind::int8:
      lo = -128;
      hi = 127;
      return true;
    case TypeKind::int16:
      lo = -32768;
      hi = 32767;
      return true;
    case TypeKind::uint16:
      lo = 0;
      hi = 65535;
      return true;
    case TypeKind::int32:
      lo = std::numeric_limits<int32_t>::min();
      hi = std::numeric_limits<int32_t>::max();
      return true;
    case TypeKind::uint32:
      lo = 0;
      hi = std::numeric_limits<uint32_t>::max();
      return true;
    case TypeKind::int64:
      lo = kIntMin;
      hi = std::numeric_limits<int64_t>::max();
      return true;
    case TypeKind::uint64:
      lo = 0;
      hi = kIntMax;
      return true;
    default:
      return false;
  }
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, TypeRegistry::Impl& impl)
      : toks_(std::move(tokens)), impl_(impl) {
    for (int k = 0; k <= static_cast<int>(TypeKind::float64); ++k) {
      auto t = std::make_shared<Type>();
      t->kind = static_cast<TypeKind>(k);
      primitives_[k] = t;
    }
  }

  void run() { definitions(false); }

 private:
  class Nesting {
   public:
    Nesting(Parser& p, const Token& at) : p_(p) {
      if (++p_.depth_ > kMaxNesting) p_.fail("nesting deeper than 100 levels", at);
    }
    ~Nesting() { --p_.depth_; }
    Nesting(const Nesting&) = delete;
    Nesting& operator=(const Nesting&) = delete;

   private:
    Parser& p_;
  };

  // ---- tokens ----
  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  const Token& next() {
    const Token& t = toks_[pos_];
    if (pos_ + 1 < toks_.size()) ++pos_;
    return t;
  }
  static bool is_punct(const Token& t, std::string_view p) {
    return t.kind == Tok::punct && t.text == p;
  }
  static bool is_word(const Token& t, std::string_view w) {
    return t.kind == Tok::ident && t.text == w;
  }
  bool accept(std::string_view p) {
    if (!is_punct(peek(), p)) return false;
    next();
    return true;
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Tok::end:
        return "end of input";
      case Tok::ident:
      case Tok::punct:
        return "'" + t.text + "'";
      case Tok::integer:
      case Tok::floating:
        return "a number";
      case Tok::string:
        return "a string literal";
      case Tok::character:
        return "a character literal";
    }
    return "?";
  }
  [[noreturn]] void fail(const std::string& message, const Token& at) const {
    fail_at(message, at.line, at.column);
  }
  void expect(std::string_view p, const std::string& context) {
    if (!accept(p))
      fail("expected '" + std::string(p) + "' " + context + ", found " + describe(peek()), peek());
  }

  std::string declared_name(const char* what) {
    const Token& t = peek();
    if (t.kind != Tok::ident) fail(std::string("expected ") + what + ", found " + describe(t), t);
    if (reserved_words().count(t.text) != 0) {
      fail("'" + t.text + "' is an IDL keyword (write _" + t.text + " to use it as a name)", t);
    }
    next();
    if (t.text[0] == '_') {
      if (t.text.size() == 1) fail("'_' is not a name", t);
      return t.text.substr(1);
    }
    return t.text;
  }

  ScopedName scoped_name() {
    ScopedName n;
    if (accept("::")) n.absolute = true;
    for (;;) {
      const Token& t = peek();
      if (t.kind != Tok::ident) fail("expected a name, found " + describe(t), t);
      next();
      const std::string part = t.text.size() > 1 && t.text[0] == '_' ? t.text.substr(1) : t.text;
      n.text += n.text.empty() ? part : "::" + part;
      n.last = part;
      if (!is_punct(peek(), "::")) return n;
      next();
    }
  }

  std::string qualify(const std::string& name) const {
    std::string s;
    for (const auto& part : scope_) s += part + "::";
    return s + name;
  }

  // Relative lookup: innermost scope first, then outwards, then the global scope.
  template <class Map>
  auto lookup(const Map& map, const ScopedName& n) const -> decltype(&map.begin()->second) {
    if (n.absolute) {
      auto it = map.find(n.text);
      return it == map.end() ? nullptr : &it->second;
    }
    for (std::size_t k = scope_.size() + 1; k-- > 0;) {
      std::string candidate;
      for (std::size_t j = 0; j < k; ++j) candidate += scope_[j] + "::";
      candidate += n.text;
      auto it = map.find(candidate);
      if (it != map.end()) return &it->second;
    }
    return nullptr;
  }

  void declare(const std::string& full, TypeRegistry::Impl::DeclKind kind, TypePtr type,
               const Token& at) {
    auto it = impl_.decls.find(full);
    if (it != impl_.decls.end()) {
      fail("'" + full + "' is already declared at " + std::to_string(it->second.line) + ":" +
               std::to_string(it->second.column),
           at);
    }
    impl_.decls.emplace(full, TypeRegistry::Impl::Decl{kind, std::move(type), at.line, at.column});
  }

  // ---- definitions ----
  void definitions(bool in_module) {
    for (;;) {
      const Token& t = peek();
      if (t.kind == Tok::end) {
        if (in_module) fail("expected '}' to close module " + qualify(""), t);
        return;
      }
      if (in_module && is_punct(t, "}")) return;
      const Annotations ann = annotations();
      definition(ann);
      expect(";", "after a definition");
    }
  }

  void definition(const Annotations& ann) {
    const Token& t = peek();
    if (t.kind == Tok::ident) {
      if (t.text == "module") return module_def();
      if (t.text == "struct") return struct_def(ann);
      if (t.text == "union") return union_def(ann);
      if (t.text == "enum") return enum_def();
      if (t.text == "typedef") return typedef_def();
      if (t.text == "const") return const_def();
      static const std::set<std::string> unsupported = {
          "interface", "abstract",  "local",  "exception", "valuetype",  "custom",
          "eventtype", "component", "home",   "typeid",    "typeprefix", "import",
          "bitset",    "bitmask",   "native", "porttype",  "connector"};
      if (unsupported.count(t.text) != 0) {
        fail("'" + t.text +
                 "' is not supported (only data types: module, struct, union, "
                 "enum, typedef, const)",
             t);
      }
    }
    fail("expected a definition (module, struct, union, enum, typedef or const), found " +
             describe(t),
         t);
  }

  void module_def() {
    const Token& kw = next();
    const std::string name = declared_name("a module name");
    expect("{", "after module " + name);
    Nesting nesting(*this, kw);
    scope_.push_back(name);
    definitions(true);
    scope_.pop_back();
    next();  // '}'
  }

  Annotations annotations() {
    Annotations a;
    while (is_punct(peek(), "@")) {
      const Token& at = next();
      const ScopedName n = scoped_name();
      const std::string& w = n.last;
      if (w == "annotation") fail("annotation declarations are not supported", at);
      if (w == "key" || w == "optional" || w == "non_serialized") {
        bool on = true;
        if (accept("(")) {
          const Token& vt = peek();
          const Value v = const_expr(false);
          if (v.kind != Value::Kind::boolean) fail("@" + w + " takes TRUE or FALSE", vt);
          on = v.b;
          expect(")", "after the @" + w + " argument");
        }
        (w == "key" ? a.key : w == "optional" ? a.optional : a.non_serialized) = on;
      } else if (w == "final" || w == "appendable" || w == "mutable") {
        a.extensibility = w == "final"        ? Extensibility::final_type
                          : w == "appendable" ? Extensibility::appendable
                                              : Extensibility::mutable_type;
      } else if (w == "extensibility") {
        expect("(", "after @extensibility");
        const Token& kt = peek();
        if (is_word(kt, "FINAL")) {
          a.extensibility = Extensibility::final_type;
        } else if (is_word(kt, "APPENDABLE")) {
          a.extensibility = Extensibility::appendable;
        } else if (is_word(kt, "MUTABLE")) {
          a.extensibility = Extensibility::mutable_type;
        } else {
          fail("@extensibility takes FINAL, APPENDABLE or MUTABLE", kt);
        }
        next();
        expect(")", "after the @extensibility argument");
      } else if (w == "value") {
        expect("(", "after @value");
        const Token& vt = peek();
        const Value v = const_expr(false);
        if (v.kind != Value::Kind::integer) fail("@value takes an integer", vt);
        a.value = v.i;
        expect(")", "after the @value argument");
      } else if (is_punct(peek(), "(")) {
        // Any other annotation (@verbatim, @default, @range, @id, @topic...): skipped.
        int open = 0;
        do {
          const Token& t = next();
          if (t.kind == Tok::end) fail("unterminated annotation arguments", at);
          if (is_punct(t, "(")) ++open;
          if (is_punct(t, ")")) --open;
        } while (open > 0);
      }
    }
    return a;
  }

  StructDef* struct_named(const std::string& full, const Token& at, bool forward) {
    auto it = impl_.decls.find(full);
    if (it != impl_.decls.end() && it->second.kind == TypeRegistry::Impl::DeclKind::structure &&
        !it->second.type->structure->defined) {
      return mutable_structs_.at(full);
    }
    if (it != impl_.decls.end() && forward &&
        it->second.kind == TypeRegistry::Impl::DeclKind::structure) {
      return mutable_structs_.at(full);
    }
    impl_.structs.push_back(std::make_unique<StructDef>());
    StructDef* def = impl_.structs.back().get();
    def->name = full;
    def->line = at.line;
    def->column = at.column;
    auto type = std::make_shared<Type>();
    type->kind = TypeKind::structure;
    type->structure = def;
    declare(full, TypeRegistry::Impl::DeclKind::structure, type, at);
    mutable_structs_[full] = def;
    return def;
  }

  UnionDef* union_named(const std::string& full, const Token& at, bool forward) {
    auto it = impl_.decls.find(full);
    if (it != impl_.decls.end() && it->second.kind == TypeRegistry::Impl::DeclKind::union_type &&
        (forward || !it->second.type->union_def->defined)) {
      return mutable_unions_.at(full);
    }
    impl_.unions.push_back(std::make_unique<UnionDef>());
    UnionDef* def = impl_.unions.back().get();
    def->name = full;
    def->line = at.line;
    def->column = at.column;
    auto type = std::make_shared<Type>();
    type->kind = TypeKind::union_type;
    type->union_def = def;
    declare(full, TypeRegistry::Impl::DeclKind::union_type, type, at);
    mutable_unions_[full] = def;
    return def;
  }

  void struct_def(const Annotations& ann) {
    next();  // struct
    const Token name_tok = peek();
    const std::string name = declared_name("a struct name");
    const std::string full = qualify(name);
    if (is_punct(peek(), ";")) {
      struct_named(full, name_tok, true);
      return;
    }
    StructDef* def = struct_named(full, name_tok, false);
    def->line = name_tok.line;
    def->column = name_tok.column;
    def->extensibility = ann.extensibility.value_or(Extensibility::final_type);
    std::set<std::string> names;
    if (accept(":")) {
      const Token& bt = peek();
      const ScopedName bn = scoped_name();
      const auto* decl = lookup(impl_.decls, bn);
      if (decl == nullptr || decl->kind != TypeRegistry::Impl::DeclKind::structure) {
        fail("base '" + bn.text + "' of struct " + name + " is not a struct", bt);
      }
      const StructDef* base = decl->type->structure;
      if (!base->defined) fail("base struct '" + bn.text + "' is not defined yet", bt);
      def->base = base;
      def->keyed = base->keyed;
      def->min_size_bytes = base->min_size_bytes;
      for (const StructDef* b = base; b != nullptr; b = b->base) {
        for (const auto& m : b->members) names.insert(m.name);
      }
    }
    expect("{", "to open struct " + name);
    while (!is_punct(peek(), "}")) {
      if (peek().kind == Tok::end) fail("expected '}' to close struct " + name, peek());
      const Annotations ma = annotations();
      const TypePtr type = type_spec(false);
      do {
        const Token member_tok = peek();
        Member m;
        m.name = declared_name("a member name");
        m.type = array_declarator(type);
        m.key = ma.key;
        m.optional = ma.optional;
        m.non_serialized = ma.non_serialized;
        if (!names.insert(m.name).second) {
          fail("duplicate member '" + m.name + "' in struct " + name, member_tok);
        }
        if (m.key) def->keyed = true;
        if (!m.non_serialized) {
          def->min_size_bytes = saturating_add(def->min_size_bytes, min_wire_size(*m.type));
        }
        def->members.push_back(std::move(m));
      } while (accept(","));
      expect(";", "after a member of struct " + name);
    }
    next();  // '}'
    def->defined = true;
    impl_.message_types.push_back(full);
  }

  void union_def(const Annotations& ann) {
    next();  // union
    const Token name_tok = peek();
    const std::string name = declared_name("a union name");
    const std::string full = qualify(name);
    if (is_punct(peek(), ";")) {
      union_named(full, name_tok, true);
      return;
    }
    UnionDef* def = union_named(full, name_tok, false);
    def->line = name_tok.line;
    def->column = name_tok.column;
    def->extensibility = ann.extensibility.value_or(Extensibility::final_type);
    if (!is_word(peek(), "switch")) fail("expected 'switch' after union " + name, peek());
    next();
    expect("(", "after 'switch'");
    annotations();
    const Token& dt = peek();
    def->discriminator = type_spec(false);
    const TypeKind dk = def->discriminator->kind;
    Int lo = 0;
    Int hi = 0;
    if (!int_range(dk, lo, hi) && dk != TypeKind::boolean && dk != TypeKind::char8 &&
        dk != TypeKind::wchar && dk != TypeKind::enumeration) {
      fail("a union discriminator must be an integer, char, boolean or enum type", dt);
    }
    expect(")", "after the discriminator type");
    expect("{", "to open union " + name);
    std::set<std::string> names;
    std::set<int64_t> labels;
    bool has_default = false;
    while (!is_punct(peek(), "}")) {
      if (peek().kind == Tok::end) fail("expected '}' to close union " + name, peek());
      UnionCase c;
      for (;;) {
        if (is_word(peek(), "case")) {
          next();
          const Token& lt = peek();
          const int64_t label = union_label(*def->discriminator);
          expect(":", "after a case label");
          if (!labels.insert(label).second) fail("duplicate case label", lt);
          c.labels.push_back(label);
        } else if (is_word(peek(), "default")) {
          const Token& dtok = next();
          expect(":", "after 'default'");
          if (has_default) fail("second default case in union " + name, dtok);
          c.is_default = has_default = true;
        } else {
          break;
        }
      }
      if (c.labels.empty() && !c.is_default) {
        fail("expected 'case' or 'default' in union " + name + ", found " + describe(peek()),
             peek());
      }
      const Annotations ma = annotations();
      const TypePtr type = type_spec(false);
      const Token member_tok = peek();
      c.member.name = declared_name("a member name");
      c.member.type = array_declarator(type);
      c.member.optional = ma.optional;
      if (!names.insert(c.member.name).second) {
        fail("duplicate member '" + c.member.name + "' in union " + name, member_tok);
      }
      expect(";", "after a member of union " + name);
      def->cases.push_back(std::move(c));
    }
    if (def->cases.empty()) fail("union " + name + " has no cases", peek());
    next();  // '}'
    def->min_size_bytes = min_wire_size(*def->discriminator);
    def->defined = true;
    impl_.message_types.push_back(full);
  }

  int64_t union_label(const Type& disc) {
    const Token& lt = peek();
    if (disc.kind == TypeKind::enumeration && lt.kind == Tok::ident && is_punct(peek(1), ":")) {
      if (const Enumerator* e = disc.enumeration->find(lt.text)) {
        next();
        return e->value;
      }
    }
    const Value v = const_expr(false);
    if (disc.kind == TypeKind::enumeration) {
      if (v.enum_def != disc.enumeration) {
        fail("case label is not an enumerator of " + disc.enumeration->name, lt);
      }
      return static_cast<int64_t>(v.i);
    }
    if (disc.kind == TypeKind::boolean) {
      if (v.kind != Value::Kind::boolean) fail("case label must be TRUE or FALSE", lt);
      return v.b ? 1 : 0;
    }
    if (v.kind != Value::Kind::integer) fail("case label must be an integer", lt);
    Int lo = 0;
    Int hi = disc.kind == TypeKind::wchar ? 0x10FFFF : 255;
    int_range(disc.kind, lo, hi);
    if (v.i < lo || v.i > hi) {
      fail("case label " + int_text(v.i) + " does not fit " + kind_name(disc.kind), lt);
    }
    // A uint64 label above INT64_MAX keeps its bits; the decoder compares the same way.
    return static_cast<int64_t>(static_cast<uint64_t>(v.i));
  }

  void enum_def() {
    next();  // enum
    const Token name_tok = peek();
    const std::string name = declared_name("an enum name");
    const std::string full = qualify(name);
    impl_.enums.push_back(std::make_unique<EnumDef>());
    EnumDef* def = impl_.enums.back().get();
    def->name = full;
    auto type = std::make_shared<Type>();
    type->kind = TypeKind::enumeration;
    type->enumeration = def;
    declare(full, TypeRegistry::Impl::DeclKind::enumeration, type, name_tok);
    expect("{", "to open enum " + name);
    Int next_value = 0;
    do {
      if (is_punct(peek(), "}")) break;
      const Annotations ea = annotations();
      const Token et = peek();
      Enumerator e;
      e.name = declared_name("an enumerator");
      const Int v = ea.value.value_or(next_value);
      if (v < 0 || v > std::numeric_limits<uint32_t>::max()) {
        fail("enumerator value " + int_text(v) + " is outside 0..4294967295", et);
      }
      e.value = static_cast<uint32_t>(v);
      if (def->find(e.name) != nullptr) fail("duplicate enumerator '" + e.name + "'", et);
      if (def->find(e.value) != nullptr) {
        fail("enumerator '" + e.name + "' repeats the value " + int_text(v), et);
      }
      next_value = v + 1;
      for (const std::string& key : {qualify(e.name), full + "::" + e.name}) {
        auto [it, inserted] =
            impl_.enumerators.emplace(key, TypeRegistry::Impl::EnumeratorRef{def, e.value, false});
        if (!inserted && it->second.def != def) it->second.ambiguous = true;
      }
      def->enumerators.push_back(std::move(e));
    } while (accept(","));
    expect("}", "to close enum " + name);
    if (def->enumerators.empty()) fail("enum " + name + " has no enumerators", name_tok);
  }

  void typedef_def() {
    next();  // typedef
    const TypePtr type = type_spec(false);
    do {
      const Token name_tok = peek();
      const std::string name = declared_name("a typedef name");
      declare(qualify(name), TypeRegistry::Impl::DeclKind::alias, array_declarator(type), name_tok);
    } while (accept(","));
  }

  void const_def() {
    next();  // const
    const Token& type_tok = peek();
    const TypePtr type = type_spec(false);
    const Token name_tok = peek();
    const std::string name = declared_name("a constant name");
    expect("=", "after constant " + name);
    const Token& value_tok = peek();
    const Value v = const_expr(false);
    nlohmann::json j = constant_json(v, *type, type_tok, value_tok);
    const std::string full = qualify(name);
    declare(full, TypeRegistry::Impl::DeclKind::constant, nullptr, name_tok);
    impl_.constants.emplace(full, std::move(j));
    Value stored = v;
    if (type->kind == TypeKind::float32 || type->kind == TypeKind::float64) {
      if (stored.kind == Value::Kind::integer) stored.f = static_cast<double>(stored.i);
      stored.kind = Value::Kind::floating;
    }
    const_values_.emplace(full, std::move(stored));
  }

  nlohmann::json constant_json(const Value& v, const Type& type, const Token& type_tok,
                               const Token& value_tok) {
    Int lo = 0;
    Int hi = 0;
    if (int_range(type.kind, lo, hi)) {
      if (v.kind != Value::Kind::integer) fail("expected an integer constant", value_tok);
      if (v.i < lo || v.i > hi) {
        fail("constant " + int_text(v.i) + " does not fit " + kind_name(type.kind), value_tok);
      }
      if (v.i < 0) return static_cast<int64_t>(v.i);
      return static_cast<uint64_t>(v.i);
    }
    switch (type.kind) {
      case TypeKind::float32:
      case TypeKind::float64: {
        if (v.kind == Value::Kind::integer) return static_cast<double>(v.i);
        if (v.kind != Value::Kind::floating) fail("expected a numeric constant", value_tok);
        if (type.kind == TypeKind::float32 &&
            std::fabs(v.f) > static_cast<double>(std::numeric_limits<float>::max())) {
          fail("constant does not fit float", value_tok);
        }
        return v.f;
      }
      case TypeKind::boolean:
        if (v.kind != Value::Kind::boolean) fail("expected TRUE or FALSE", value_tok);
        return v.b;
      case TypeKind::char8:
      case TypeKind::wchar: {
        const Int max = type.kind == TypeKind::char8 ? 255 : 0x10FFFF;
        if (v.kind != Value::Kind::integer || v.i < 0 || v.i > max) {
          fail("expected a character constant", value_tok);
        }
        std::string s;
        append_utf8(s, static_cast<uint32_t>(v.i));
        return s;
      }
      case TypeKind::string:
        if (v.kind != Value::Kind::string) fail("expected a string constant", value_tok);
        if (type.bound != 0 && v.s.size() > type.bound) {
          fail("string constant longer than its bound " + std::to_string(type.bound), value_tok);
        }
        return sanitize_utf8(v.s.data(), v.s.size());
      case TypeKind::enumeration:
        if (v.enum_def != type.enumeration) {
          fail("expected an enumerator of " + type.enumeration->name, value_tok);
        }
        return type.enumeration->find(static_cast<uint32_t>(v.i))->name;
      default:
        fail(std::string("a constant cannot have type ") + kind_name(type.kind), type_tok);
    }
  }

  // ---- types ----
  TypePtr prim(TypeKind kind) const { return primitives_[static_cast<int>(kind)]; }

  TypePtr type_spec(bool allow_incomplete) {
    const Token& t = peek();
    Nesting nesting(*this, t);
    if (t.kind == Tok::ident) {
      static const std::map<std::string, TypeKind, std::less<>> simple = {
          {"boolean", TypeKind::boolean}, {"octet", TypeKind::octet},
          {"char", TypeKind::char8},      {"wchar", TypeKind::wchar},
          {"short", TypeKind::int16},     {"float", TypeKind::float32},
          {"double", TypeKind::float64},  {"int8", TypeKind::int8},
          {"uint8", TypeKind::uint8},     {"int16", TypeKind::int16},
          {"uint16", TypeKind::uint16},   {"int32", TypeKind::int32},
          {"uint32", TypeKind::uint32},   {"int64", TypeKind::int64},
          {"uint64", TypeKind::uint64}};
      if (auto it = simple.find(t.text); it != simple.end()) {
        next();
        return prim(it->second);
      }
      if (t.text == "long") {
        next();
        if (is_word(peek(), "double")) fail("long double is not supported", t);
        if (!is_word(peek(), "long")) return prim(TypeKind::int32);
        next();
        return prim(TypeKind::int64);
      }
      if (t.text == "unsigned") {
        next();
        if (is_word(peek(), "short")) {
          next();
          return prim(TypeKind::uint16);
        }
        if (!is_word(peek(), "long")) fail("expected 'short' or 'long' after 'unsigned'", peek());
        next();
        if (!is_word(peek(), "long")) return prim(TypeKind::uint32);
        next();
        return prim(TypeKind::uint64);
      }
      if (t.text == "string") {
        next();
        if (!accept("<")) return prim_string();
        auto s = std::make_shared<Type>();
        s->kind = TypeKind::string;
        s->bound = positive_int(true, "string bound");
        expect(">", "to close string<");
        return s;
      }
      if (t.text == "sequence") {
        next();
        expect("<", "after 'sequence'");
        auto s = std::make_shared<Type>();
        s->kind = TypeKind::sequence;
        s->element = type_spec(true);
        if (accept(",")) s->bound = positive_int(true, "sequence bound");
        expect(">", "to close sequence<");
        return s;
      }
      if (t.text == "wstring") fail("wstring is not supported", t);
      if (t.text == "fixed" || t.text == "any" || t.text == "Object" || t.text == "map" ||
          t.text == "ValueBase" || t.text == "native") {
        fail("type '" + t.text + "' is not supported", t);
      }
      if (t.text == "struct" || t.text == "union" || t.text == "enum") {
        fail("expected a type, found '" + t.text + "' (declare it separately and use its name)", t);
      }
      if (reserved_words().count(t.text) != 0) {
        fail("expected a type, found '" + t.text + "'", t);
      }
    } else if (!is_punct(t, "::")) {
      fail("expected a type, found " + describe(t), t);
    }
    const ScopedName n = scoped_name();
    const auto* decl = lookup(impl_.decls, n);
    if (decl == nullptr) fail("unknown type '" + n.text + "'", t);
    using K = TypeRegistry::Impl::DeclKind;
    if (decl->kind == K::constant) fail("'" + n.text + "' is a constant, not a type", t);
    const bool incomplete = (decl->kind == K::structure && !decl->type->structure->defined) ||
                            (decl->kind == K::union_type && !decl->type->union_def->defined);
    if (incomplete && !allow_incomplete) {
      fail("'" + n.text + "' is not defined yet (only sequence<" + n.text +
               "> may refer to it before its definition)",
           t);
    }
    return decl->type;
  }

  TypePtr prim_string() {
    if (!string_) {
      auto s = std::make_shared<Type>();
      s->kind = TypeKind::string;
      string_ = s;
    }
    return string_;
  }

  TypePtr array_declarator(TypePtr element) {
    if (!is_punct(peek(), "[")) return element;
    auto a = std::make_shared<Type>();
    a->kind = TypeKind::array;
    a->element = std::move(element);
    uint64_t count = 1;
    const Token& at = peek();
    while (accept("[")) {
      const uint32_t n = positive_int(false, "array dimension");
      expect("]", "to close an array dimension");
      a->dims.push_back(n);
      count *= n;
      if (count > std::numeric_limits<uint32_t>::max()) {
        fail("array of more than 4294967295 elements", at);
      }
    }
    a->element_count = count;
    return a;
  }

  uint32_t positive_int(bool in_angle, const char* what) {
    const Token& t = peek();
    const Value v = const_expr(in_angle);
    if (v.kind != Value::Kind::integer || v.i < 1 || v.i > std::numeric_limits<uint32_t>::max()) {
      fail(std::string(what) + " must be an integer in 1..4294967295", t);
    }
    return static_cast<uint32_t>(v.i);
  }

  // ---- constant expressions ----
  Value const_expr(bool in_angle) { return binary(0, in_angle); }

  // Precedence levels, loosest first: | ^ & shift additive multiplicative.
  Value binary(int level, bool in_angle) {
    if (level == 6) return unary(in_angle);
    Value lhs = binary(level + 1, in_angle);
    for (;;) {
      const Token& t = peek();
      std::string op;
      if (t.kind == Tok::punct) {
        if (level == 0 && t.text == "|") op = "|";
        if (level == 1 && t.text == "^") op = "^";
        if (level == 2 && t.text == "&") op = "&";
        if (level == 3 && (t.text == "<" || (t.text == ">" && !in_angle)) &&
            is_punct(peek(1), t.text) && !peek(1).space_before) {
          op = t.text + t.text;
        }
        if (level == 4 && (t.text == "+" || t.text == "-")) op = t.text;
        if (level == 5 && (t.text == "*" || t.text == "/" || t.text == "%")) op = t.text;
      }
      if (op.empty()) return lhs;
      next();
      if (op.size() == 2) next();
      const Value rhs = binary(level + 1, in_angle);
      lhs = apply(op, lhs, rhs, t);
    }
  }

  Value apply(const std::string& op, const Value& a, const Value& b, const Token& at) {
    const bool ints = a.kind == Value::Kind::integer && b.kind == Value::Kind::integer;
    const bool nums = (a.kind == Value::Kind::integer || a.kind == Value::Kind::floating) &&
                      (b.kind == Value::Kind::integer || b.kind == Value::Kind::floating);
    Value r;
    if (ints) {
      Int v = 0;
      bool overflow = false;
      if (op == "|") {
        v = a.i | b.i;
      } else if (op == "^") {
        v = a.i ^ b.i;
      } else if (op == "&") {
        v = a.i & b.i;
      } else if (op == "+") {
        overflow = __builtin_add_overflow(a.i, b.i, &v);
      } else if (op == "-") {
        overflow = __builtin_sub_overflow(a.i, b.i, &v);
      } else if (op == "*") {
        overflow = __builtin_mul_overflow(a.i, b.i, &v);
      } else if (op == "/" || op == "%") {
        if (b.i == 0) fail("division by zero in a constant expression", at);
        v = op == "/" ? a.i / b.i : a.i % b.i;
      } else {  // << and >>
        if (b.i < 0 || b.i > 63) fail("shift count must be 0..63", at);
        if (op == "<<") {
          overflow = __builtin_mul_overflow(a.i, static_cast<Int>(1) << static_cast<int>(b.i), &v);
        } else {
          v = a.i >> static_cast<int>(b.i);
        }
      }
      if (overflow || v < kIntMin || v > kIntMax) {
        fail("constant expression overflows 64 bits", at);
      }
      r.i = v;
      return r;
    }
    if (nums && (op == "+" || op == "-" || op == "*" || op == "/")) {
      const double x = a.kind == Value::Kind::integer ? static_cast<double>(a.i) : a.f;
      const double y = b.kind == Value::Kind::integer ? static_cast<double>(b.i) : b.f;
      r.kind = Value::Kind::floating;
      r.f = op == "+" ? x + y : op == "-" ? x - y : op == "*" ? x * y : x / y;
      if (!std::isfinite(r.f)) fail("constant expression is not finite", at);
      return r;
    }
    fail("operator " + op + " does not apply to these operands", at);
  }

  Value unary(bool in_angle) {
    const Token& t = peek();
    if (is_punct(t, "-") || is_punct(t, "+") || is_punct(t, "~")) {
      Nesting nesting(*this, t);
      next();
      Value v = unary(in_angle);
      if (t.text == "+") {
        if (v.kind != Value::Kind::integer && v.kind != Value::Kind::floating) {
          fail("unary + needs a number", t);
        }
        return v;
      }
      if (v.kind == Value::Kind::floating && t.text == "-") {
        v.f = -v.f;
        return v;
      }
      if (v.kind != Value::Kind::integer) fail("unary " + t.text + " needs an integer", t);
      v.i = t.text == "-" ? -v.i : ~v.i;
      v.enum_def = nullptr;
      if (v.i < kIntMin || v.i > kIntMax) fail("constant expression overflows 64 bits", t);
      return v;
    }
    return primary();
  }

  Value primary() {
    const Token& t = peek();
    Value v;
    switch (t.kind) {
      case Tok::integer:
      case Tok::character:
        next();
        v.i = t.integer;
        return v;
      case Tok::floating:
        next();
        v.kind = Value::Kind::floating;
        v.f = t.floating;
        return v;
      case Tok::string:
        v.kind = Value::Kind::string;
        while (peek().kind == Tok::string) v.s += next().text;
        return v;
      default:
        break;
    }
    if (is_word(t, "TRUE") || is_word(t, "FALSE")) {
      next();
      v.kind = Value::Kind::boolean;
      v.b = t.text == "TRUE";
      return v;
    }
    if (is_punct(t, "(")) {
      Nesting nesting(*this, t);
      next();
      v = const_expr(false);
      expect(")", "to close a parenthesis");
      return v;
    }
    if (t.kind == Tok::ident || is_punct(t, "::")) {
      const ScopedName n = scoped_name();
      if (const Value* c = lookup(const_values_, n)) return *c;
      if (const auto* e = lookup(impl_.enumerators, n)) {
        if (e->ambiguous) fail("enumerator '" + n.text + "' is ambiguous (qualify it)", t);
        v.i = e->value;
        v.enum_def = e->def;
        return v;
      }
      fail("unknown constant '" + n.text + "'", t);
    }
    fail("expected a constant expression, found " + describe(t), t);
  }

  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  TypeRegistry::Impl& impl_;
  std::vector<std::string> scope_;
  int depth_ = 0;
  TypePtr primitives_[static_cast<int>(TypeKind::float64) + 1];
  TypePtr string_;
  std::map<std::string, Value, std::less<>> const_values_;
  std::map<std::string, StructDef*> mutable_structs_;
  std::map<std::string, UnionDef*> mutable_unions_;
};

}  // namespace

void parse_idl(std::string_view text, TypeRegistry::Impl& impl) {
  Parser parser(Lexer(text).run(), impl);
  parser.run();
}

}  // namespace sbnav::schema
