// Internal: what a TypeRegistry holds, filled by the IDL parser.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/recorder/schema/types.hpp"

namespace sbnav::recorder::schema {

struct TypeRegistry::Impl {
  enum class DeclKind { structure, union_type, enumeration, alias, constant };
  struct Decl {
    DeclKind kind;
    TypePtr type;  // null for constants
    uint32_t line;
    uint32_t column;
  };
  struct EnumeratorRef {
    const EnumDef* def;
    uint32_t value;
    bool ambiguous;  // two enums of one scope declare this name
  };

  std::vector<std::unique_ptr<StructDef>> structs;
  std::vector<std::unique_ptr<UnionDef>> unions;
  std::vector<std::unique_ptr<EnumDef>> enums;
  std::map<std::string, Decl, std::less<>> decls;
  std::map<std::string, nlohmann::json, std::less<>> constants;
  // "scope::NAME" and "scope::Enum::NAME" for every enumerator.
  std::map<std::string, EnumeratorRef, std::less<>> enumerators;
  std::vector<std::string> message_types;  // defined structs and unions, in order
};

// Parses `text` into `impl` (empty on entry). Throws IdlError.
void parse_idl(std::string_view text, TypeRegistry::Impl& impl);

// Saturating arithmetic for wire sizes.
inline std::size_t saturating_add(std::size_t a, std::size_t b) {
  const std::size_t sum = a + b;
  return sum < a ? static_cast<std::size_t>(-1) : sum;
}
inline std::size_t saturating_mul(std::size_t a, std::size_t b) {
  std::size_t product = 0;
  return __builtin_mul_overflow(a, b, &product) ? static_cast<std::size_t>(-1) : product;
}

// Wire size of a primitive kind (1, 2, 4 or 8), 0 for the others.
std::size_t primitive_size(TypeKind kind);

}  // namespace sbnav::recorder::schema
