#include <algorithm>

#include "registry_impl.hpp"

namespace sbnav::recorder::schema {

IdlError::IdlError(const std::string& message, uint32_t line, uint32_t column)
    : SchemaError(std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      message_(message),
      line_(line),
      column_(column) {}

const char* kind_name(TypeKind kind) {
  switch (kind) {
    case TypeKind::boolean:
      return "boolean";
    case TypeKind::octet:
      return "octet";
    case TypeKind::char8:
      return "char";
    case TypeKind::wchar:
      return "wchar";
    case TypeKind::int8:
      return "int8";
    case TypeKind::uint8:
      return "uint8";
    case TypeKind::int16:
      return "short";
    case TypeKind::uint16:
      return "unsigned short";
    case TypeKind::int32:
      return "long";
    case TypeKind::uint32:
      return "unsigned long";
    case TypeKind::int64:
      return "long long";
    case TypeKind::uint64:
      return "unsigned long long";
    case TypeKind::float32:
      return "float";
    case TypeKind::float64:
      return "double";
    case TypeKind::string:
      return "string";
    case TypeKind::sequence:
      return "sequence";
    case TypeKind::array:
      return "array";
    case TypeKind::structure:
      return "struct";
    case TypeKind::enumeration:
      return "enum";
    case TypeKind::union_type:
      return "union";
  }
  return "?";
}

std::size_t primitive_size(TypeKind kind) {
  switch (kind) {
    case TypeKind::boolean:
    case TypeKind::octet:
    case TypeKind::char8:
    case TypeKind::int8:
    case TypeKind::uint8:
      return 1;
    case TypeKind::int16:
    case TypeKind::uint16:
      return 2;
    case TypeKind::wchar:  // Fast CDR 1.x writes wchar as 32 bits
    case TypeKind::int32:
    case TypeKind::uint32:
    case TypeKind::float32:
    case TypeKind::enumeration:
      return 4;
    case TypeKind::int64:
    case TypeKind::uint64:
    case TypeKind::float64:
      return 8;
    default:
      return 0;
  }
}

std::size_t min_wire_size(const Type& type) {
  switch (type.kind) {
    case TypeKind::string:
    case TypeKind::sequence:
      return 4;
    case TypeKind::array:
      return saturating_mul(static_cast<std::size_t>(type.element_count),
                            min_wire_size(*type.element));
    case TypeKind::structure:
      return type.structure->min_size_bytes;
    case TypeKind::union_type:
      return type.union_def->min_size_bytes;
    default:
      return primitive_size(type.kind);
  }
}

const Enumerator* EnumDef::find(uint32_t value) const {
  for (const auto& e : enumerators) {
    if (e.value == value) return &e;
  }
  return nullptr;
}

const Enumerator* EnumDef::find(std::string_view enumerator_name) const {
  for (const auto& e : enumerators) {
    if (e.name == enumerator_name) return &e;
  }
  return nullptr;
}

const UnionCase* UnionDef::select(int64_t discriminator_value) const {
  const UnionCase* fallback = nullptr;
  for (const auto& c : cases) {
    if (std::find(c.labels.begin(), c.labels.end(), discriminator_value) != c.labels.end()) {
      return &c;
    }
    if (c.is_default) fallback = &c;
  }
  return fallback;
}

std::string normalize_type_name(std::string_view name) {
  std::string s;
  s.reserve(name.size() + 8);
  for (char c : name) {
    if (c == '/') {
      s += "::";
    } else {
      s += c;
    }
  }
  if (s.compare(0, 2, "::") == 0) s.erase(0, 2);
  // ROS 2: pkg::msg::dds_::Type_ is the DDS name of pkg::msg::Type.
  const std::string dds = "::dds_::";
  const auto at = s.rfind(dds);
  if (at != std::string::npos && s.size() > at + dds.size() + 1 && s.back() == '_' &&
      s.find("::", at + dds.size()) == std::string::npos) {
    s = s.substr(0, at) + "::" + s.substr(at + dds.size(), s.size() - at - dds.size() - 1);
  }
  return s;
}

TypeRegistry TypeRegistry::from_idl(std::string_view idl_text) {
  auto impl = std::make_shared<Impl>();
  parse_idl(idl_text, *impl);
  return TypeRegistry(std::move(impl));
}

namespace {
const TypeRegistry::Impl::Decl* find_decl(const TypeRegistry::Impl& impl, std::string_view name,
                                          TypeRegistry::Impl::DeclKind kind) {
  auto it = impl.decls.find(normalize_type_name(name));
  if (it == impl.decls.end() || it->second.kind != kind) return nullptr;
  return &it->second;
}
}  // namespace

const StructDef* TypeRegistry::find_struct(std::string_view name) const {
  const auto* d = find_decl(*impl_, name, Impl::DeclKind::structure);
  return d ? d->type->structure : nullptr;
}

const UnionDef* TypeRegistry::find_union(std::string_view name) const {
  const auto* d = find_decl(*impl_, name, Impl::DeclKind::union_type);
  return d ? d->type->union_def : nullptr;
}

const EnumDef* TypeRegistry::find_enum(std::string_view name) const {
  const auto* d = find_decl(*impl_, name, Impl::DeclKind::enumeration);
  return d ? d->type->enumeration : nullptr;
}

TypePtr TypeRegistry::find_type(std::string_view name) const {
  auto it = impl_->decls.find(normalize_type_name(name));
  if (it == impl_->decls.end()) return nullptr;
  return it->second.type;
}

std::vector<std::string> TypeRegistry::message_type_names() const { return impl_->message_types; }

const std::map<std::string, nlohmann::json, std::less<>>& TypeRegistry::constants() const {
  return impl_->constants;
}

}  // namespace sbnav::recorder::schema
