/// @file
/// The IDL parser's definitions: modules, structs, unions, enums, typedefs and constants.
///
/// OMG IDL 4 subset: modules, structs (with inheritance and forward declarations), unions,
/// enums, typedefs, constants, sequences, strings, arrays and annotations; what fastddsgen,
/// ROS 2 (rosidl) and Foxglove schemas use. Anything else is refused with line:column.

#include <limits>
#include <set>

#include "idl_parser.hpp"

namespace sbnav::recorder::schema {
namespace idl {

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

Parser::Parser(std::vector<Token> tokens, TypeRegistry::Impl& impl)
    : toks_(std::move(tokens)), impl_(impl) {
  for (int k = 0; k <= static_cast<int>(TypeKind::float64); ++k) {
    auto t = std::make_shared<Type>();
    t->kind = static_cast<TypeKind>(k);
    primitives_[k] = t;
  }
}

const Token& Parser::next() {
  const Token& t = toks_[pos_];
  if (pos_ + 1 < toks_.size()) ++pos_;
  return t;
}

bool Parser::is_punct(const Token& t, std::string_view p) {
  return t.kind == Tok::punct && t.text == p;
}

bool Parser::is_word(const Token& t, std::string_view w) {
  return t.kind == Tok::ident && t.text == w;
}

bool Parser::accept(std::string_view p) {
  if (!is_punct(peek(), p)) return false;
  next();
  return true;
}

std::string Parser::describe(const Token& t) {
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

void Parser::expect(std::string_view p, const std::string& context) {
  if (!accept(p))
    fail("expected '" + std::string(p) + "' " + context + ", found " + describe(peek()), peek());
}

std::string Parser::declared_name(const char* what) {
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

ScopedName Parser::scoped_name() {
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

std::string Parser::qualify(const std::string& name) const {
  std::string s;
  for (const auto& part : scope_) s += part + "::";
  return s + name;
}

void Parser::declare(const std::string& full, TypeRegistry::Impl::DeclKind kind, TypePtr type,
                     const Token& at) {
  auto it = impl_.decls.find(full);
  if (it != impl_.decls.end()) {
    fail("'" + full + "' is already declared at " + std::to_string(it->second.line) + ":" +
             std::to_string(it->second.column),
         at);
  }
  impl_.decls.emplace(full, TypeRegistry::Impl::Decl{kind, std::move(type), at.line, at.column});
}

void Parser::definitions(bool in_module) {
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

void Parser::definition(const Annotations& ann) {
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

void Parser::module_def() {
  const Token& kw = next();
  const std::string name = declared_name("a module name");
  expect("{", "after module " + name);
  Nesting nesting(*this, kw);
  scope_.push_back(name);
  definitions(true);
  scope_.pop_back();
  next();  // '}'
}

Annotations Parser::annotations() {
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

StructDef* Parser::struct_named(const std::string& full, const Token& at, bool forward) {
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

UnionDef* Parser::union_named(const std::string& full, const Token& at, bool forward) {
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

void Parser::struct_def(const Annotations& ann) {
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

void Parser::union_def(const Annotations& ann) {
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

int64_t Parser::union_label(const Type& disc) {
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

void Parser::enum_def() {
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

void Parser::typedef_def() {
  next();  // typedef
  const TypePtr type = type_spec(false);
  do {
    const Token name_tok = peek();
    const std::string name = declared_name("a typedef name");
    declare(qualify(name), TypeRegistry::Impl::DeclKind::alias, array_declarator(type), name_tok);
  } while (accept(","));
}

void Parser::const_def() {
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

}  // namespace idl

void parse_idl(std::string_view text, TypeRegistry::Impl& impl) {
  idl::Parser parser(idl::lex(text), impl);
  parser.run();
}

}  // namespace sbnav::recorder::schema
