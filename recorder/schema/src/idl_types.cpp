/// @file
/// IDL type specifiers and declarators: primitives, strings, sequences, scoped names, arrays.

#include <limits>

#include "idl_parser.hpp"

namespace sbnav::recorder::schema::idl {

TypePtr Parser::type_spec(bool allow_incomplete) {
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

TypePtr Parser::prim_string() {
  if (!string_) {
    auto s = std::make_shared<Type>();
    s->kind = TypeKind::string;
    string_ = s;
  }
  return string_;
}

TypePtr Parser::array_declarator(TypePtr element) {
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

uint32_t Parser::positive_int(bool in_angle, const char* what) {
  const Token& t = peek();
  const Value v = const_expr(in_angle);
  if (v.kind != Value::Kind::integer || v.i < 1 || v.i > std::numeric_limits<uint32_t>::max()) {
    fail(std::string(what) + " must be an integer in 1..4294967295", t);
  }
  return static_cast<uint32_t>(v.i);
}

}  // namespace sbnav::recorder::schema::idl
