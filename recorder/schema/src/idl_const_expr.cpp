/// @file
/// IDL constant expressions: evaluation in 128-bit integers and doubles, and the typed values.

#include <cmath>
#include <limits>

#include "idl_parser.hpp"
#include "utf8.hpp"

namespace sbnav::recorder::schema::idl {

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

nlohmann::json Parser::constant_json(const Value& v, const Type& type, const Token& type_tok,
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

Value Parser::binary(int level, bool in_angle) {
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

Value Parser::apply(const std::string& op, const Value& a, const Value& b, const Token& at) {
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

Value Parser::unary(bool in_angle) {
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

Value Parser::primary() {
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

}  // namespace sbnav::recorder::schema::idl
