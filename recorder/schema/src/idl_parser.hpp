/// @file
/// The IDL parser's state and grammar (internal): definitions, types, constant expressions.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "idl_lexer.hpp"
#include "registry_impl.hpp"

namespace sbnav::recorder::schema::idl {

constexpr int kMaxNesting = 100;
constexpr Int kIntMin = static_cast<Int>(std::numeric_limits<int64_t>::min());
constexpr Int kIntMax = static_cast<Int>(std::numeric_limits<uint64_t>::max());

// Words that cannot name a declaration (they start a type or a definition). An identifier
// with a leading underscore escapes them, as in IDL: `_module` declares `module`.
const std::unordered_set<std::string>& reserved_words();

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

/// `v` in decimal.
std::string int_text(Int v);

/// The range of an integer kind; false for the other kinds.
bool int_range(TypeKind kind, Int& lo, Int& hi);

class Parser {
 public:
  Parser(std::vector<Token> tokens, TypeRegistry::Impl& impl);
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
  const Token& next();
  static bool is_punct(const Token& t, std::string_view p);
  static bool is_word(const Token& t, std::string_view w);
  bool accept(std::string_view p);
  static std::string describe(const Token& t);
  [[noreturn]] void fail(const std::string& message, const Token& at) const {
    fail_at(message, at.line, at.column);
  }
  void expect(std::string_view p, const std::string& context);
  std::string declared_name(const char* what);
  ScopedName scoped_name();
  std::string qualify(const std::string& name) const;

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
               const Token& at);

  // ---- definitions ----
  void definitions(bool in_module);
  void definition(const Annotations& ann);
  void module_def();
  Annotations annotations();
  StructDef* struct_named(const std::string& full, const Token& at, bool forward);
  UnionDef* union_named(const std::string& full, const Token& at, bool forward);
  void struct_def(const Annotations& ann);
  void union_def(const Annotations& ann);
  int64_t union_label(const Type& disc);
  void enum_def();
  void typedef_def();
  void const_def();

  // ---- types ----
  TypePtr prim(TypeKind kind) const { return primitives_[static_cast<int>(kind)]; }

  TypePtr type_spec(bool allow_incomplete);
  TypePtr prim_string();
  TypePtr array_declarator(TypePtr element);
  uint32_t positive_int(bool in_angle, const char* what);

  // ---- constant expressions ----
  Value const_expr(bool in_angle) { return binary(0, in_angle); }
  nlohmann::json constant_json(const Value& v, const Type& type, const Token& type_tok,
                               const Token& value_tok);

  // Precedence levels, loosest first: | ^ & shift additive multiplicative.
  Value binary(int level, bool in_angle);
  Value apply(const std::string& op, const Value& a, const Value& b, const Token& at);
  Value unary(bool in_angle);
  Value primary();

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

}  // namespace sbnav::recorder::schema::idl
