// The type model of OMG IDL schemas and the registry a parsed schema fills: what the CDR
// decoder and encoder walk. A registry is immutable once parsed and cheap to copy (shared).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sbnav::recorder::schema {

// Any schema or payload problem: bad IDL, a type that cannot be decoded, bad CDR bytes.
class SchemaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A syntax or semantic error in IDL text; what() is "LINE:COLUMN: message".
class IdlError : public SchemaError {
 public:
  IdlError(const std::string& message, uint32_t line, uint32_t column);
  const std::string& message() const { return message_; }
  uint32_t line() const { return line_; }      // 1-based
  uint32_t column() const { return column_; }  // 1-based, in bytes

 private:
  std::string message_;
  uint32_t line_;
  uint32_t column_;
};

enum class TypeKind : uint8_t {
  boolean,
  octet,
  char8,
  wchar,
  int8,
  uint8,
  int16,
  uint16,
  int32,
  uint32,
  int64,
  uint64,
  float32,
  float64,
  string,
  sequence,
  array,
  structure,
  enumeration,
  union_type,
};

// "long long", "sequence", "struct"... for messages.
const char* kind_name(TypeKind kind);

struct StructDef;
struct EnumDef;
struct UnionDef;

// A type expression. Struct, enum and union references point into the registry that made
// them: valid as long as a TypeRegistry sharing that schema lives.
struct Type {
  TypeKind kind = TypeKind::int32;
  uint32_t bound = 0;                   // string, sequence: maximum length; 0 = unbounded
  std::shared_ptr<const Type> element;  // sequence, array
  std::vector<uint32_t> dims;           // array: T x[N][M] -> {N, M}
  uint64_t element_count = 0;           // array: product of dims
  const StructDef* structure = nullptr;
  const EnumDef* enumeration = nullptr;
  const UnionDef* union_def = nullptr;
};
using TypePtr = std::shared_ptr<const Type>;

enum class Extensibility : uint8_t { final_type, appendable, mutable_type };

struct Member {
  std::string name;
  TypePtr type;
  bool key = false;             // @key
  bool optional = false;        // @optional: not decodable (XCDR1 parameter encoding)
  bool non_serialized = false;  // @non_serialized: not on the wire
};

struct StructDef {
  std::string name;  // fully scoped, "sbnav::msg::NavEstimate"
  const StructDef* base = nullptr;
  std::vector<Member> members;  // own members; the base's come first on the wire
  Extensibility extensibility = Extensibility::final_type;
  bool keyed = false;              // a member here or in a base is @key
  bool defined = false;            // false: only forward-declared
  std::size_t min_size_bytes = 0;  // lower bound of the wire size (alignment ignored)
  uint32_t line = 0;
  uint32_t column = 0;
};

struct Enumerator {
  std::string name;
  uint32_t value = 0;
};

struct EnumDef {
  std::string name;
  std::vector<Enumerator> enumerators;
  const Enumerator* find(uint32_t value) const;
  const Enumerator* find(std::string_view name) const;
};

struct UnionCase {
  std::vector<int64_t> labels;
  bool is_default = false;
  Member member;
};

struct UnionDef {
  std::string name;
  TypePtr discriminator;  // an integer, boolean, char, octet or enum type
  std::vector<UnionCase> cases;
  Extensibility extensibility = Extensibility::final_type;
  bool defined = false;
  std::size_t min_size_bytes = 0;
  uint32_t line = 0;
  uint32_t column = 0;
  // The case a discriminator value selects (the default case if none matches), or nullptr.
  const UnionCase* select(int64_t discriminator_value) const;
};

// "a::b::C" from the spellings tools use for a type: "::a::b::C", "a/b/C", and ROS 2's DDS
// names "a::b::dds_::C_".
std::string normalize_type_name(std::string_view name);

// The declarations of one IDL text. The text must be self-contained (#include is refused).
class TypeRegistry {
 public:
  // Parses `idl_text`; throws IdlError (with line:column) on anything it cannot accept.
  static TypeRegistry from_idl(std::string_view idl_text);

  // Lookups by fully scoped name (any spelling normalize_type_name accepts); nullptr if none.
  const StructDef* find_struct(std::string_view name) const;
  const UnionDef* find_union(std::string_view name) const;
  const EnumDef* find_enum(std::string_view name) const;
  // A struct, union, enum or typedef as a type expression; nullptr if no such type.
  TypePtr find_type(std::string_view name) const;

  // Structs and unions (message types), defined ones only, in definition order.
  std::vector<std::string> message_type_names() const;
  // Constants by fully scoped name: integers, doubles, booleans, strings.
  const std::map<std::string, nlohmann::json, std::less<>>& constants() const;

  struct Impl;

 private:
  explicit TypeRegistry(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

// Lower bound of the CDR size of a value of `type`, in bytes (alignment ignored, saturated).
std::size_t min_wire_size(const Type& type);

}  // namespace sbnav::recorder::schema
