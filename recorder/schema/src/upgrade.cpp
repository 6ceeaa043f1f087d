#include "sbnav/recorder/schema/upgrade.hpp"

#include <algorithm>

namespace sbnav::recorder::schema {
namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw SchemaError((path.empty() ? std::string("the type") : "member " + path) + ": " + why +
                    " (an older schema can only be upgraded when members were appended)");
}

/// Every member of `s`, its bases' first, as they go on the wire.
std::vector<const Member*> wire_members(const StructDef& s) {
  std::vector<const Member*> out;
  if (s.base) out = wire_members(*s.base);
  for (const Member& m : s.members)
    if (!m.non_serialized) out.push_back(&m);
  return out;
}

SchemaChange compare(const Type& a, const Type& b, const std::string& path) {
  if (a.kind != b.kind)
    refuse(path, std::string("was ") + kind_name(a.kind) + ", is " + kind_name(b.kind));
  switch (a.kind) {
    case TypeKind::string:
      if (a.bound != b.bound) refuse(path, "its bound changed");
      return SchemaChange::same;
    case TypeKind::sequence:
      if (a.bound != b.bound) refuse(path, "its bound changed");
      return compare(*a.element, *b.element, path + "[]");
    case TypeKind::array:
      if (a.dims != b.dims) refuse(path, "its dimensions changed");
      return compare(*a.element, *b.element, path + "[]");
    case TypeKind::enumeration: {
      const auto& x = a.enumeration->enumerators;
      const auto& y = b.enumeration->enumerators;
      if (x.size() > y.size()) refuse(path, "enumerators were removed");
      for (std::size_t i = 0; i < x.size(); ++i)
        if (x[i].name != y[i].name || x[i].value != y[i].value)
          refuse(path, "enumerator " + x[i].name + " changed");
      return SchemaChange::same;  // the wire (a uint32) is the same either way
    }
    case TypeKind::union_type:
      if (a.union_def->name != b.union_def->name) refuse(path, "the union changed");
      refuse(path, "unions are not upgraded");
    case TypeKind::structure: {
      const auto x = wire_members(*a.structure);
      const auto y = wire_members(*b.structure);
      if (x.size() > y.size()) refuse(path, "members were removed");
      SchemaChange change = x.size() < y.size() ? SchemaChange::appended : SchemaChange::same;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const std::string sub = path.empty() ? x[i]->name : path + "." + x[i]->name;
        if (x[i]->name != y[i]->name) refuse(sub, "is now " + y[i]->name);
        if (x[i]->optional || y[i]->optional) refuse(sub, "@optional members are not upgraded");
        if (compare(*x[i]->type, *y[i]->type, sub) == SchemaChange::appended) change = SchemaChange::appended;
      }
      return change;
    }
    default:
      return SchemaChange::same;
  }
}

/// `v` (decoded with the older type) with the members `current` appended at their zero value.
void complete(nlohmann::json& v, const Type& current) {
  switch (current.kind) {
    case TypeKind::sequence:
    case TypeKind::array:
      if (current.element->kind == TypeKind::structure || current.element->kind == TypeKind::sequence ||
          current.element->kind == TypeKind::array)
        for (auto& e : v) complete(e, *current.element);
      return;
    case TypeKind::structure:
      for (const Member* m : wire_members(*current.structure)) {
        auto it = v.find(m->name);
        if (it == v.end())
          v[m->name] = zero_value(*m->type);
        else
          complete(*it, *m->type);
      }
      return;
    default:
      return;
  }
}

}  // namespace

SchemaChange compare_types(const Type& older, const Type& current) { return compare(older, current, ""); }

nlohmann::json zero_value(const Type& type) {
  switch (type.kind) {
    case TypeKind::boolean: return false;
    case TypeKind::char8:
    case TypeKind::wchar: return std::string(1, '\0');
    case TypeKind::float32:
    case TypeKind::float64: return 0.0;
    case TypeKind::string: return "";
    case TypeKind::sequence: return nlohmann::json::array();
    case TypeKind::array: {
      nlohmann::json a = nlohmann::json::array();
      for (uint64_t i = 0; i < type.element_count; ++i) a.push_back(zero_value(*type.element));
      // T x[N][M] is nested arrays in the JSON mapping.
      if (type.dims.size() > 1) {
        nlohmann::json nested = a;
        for (std::size_t d = type.dims.size(); d-- > 1;) {
          nlohmann::json level = nlohmann::json::array();
          const std::size_t n = type.dims[d];
          for (std::size_t i = 0; i < nested.size(); i += n)
            level.push_back(nlohmann::json(std::vector<nlohmann::json>(nested.begin() + static_cast<std::ptrdiff_t>(i),
                                                                       nested.begin() + static_cast<std::ptrdiff_t>(i + n))));
          nested = level;
        }
        return nested;
      }
      return a;
    }
    case TypeKind::enumeration:
      if (type.enumeration->enumerators.empty()) throw SchemaError("enum " + type.enumeration->name + " has no enumerator");
      return type.enumeration->enumerators.front().name;
    case TypeKind::structure: {
      nlohmann::json o = nlohmann::json::object();
      for (const Member* m : wire_members(*type.structure)) o[m->name] = zero_value(*m->type);
      return o;
    }
    case TypeKind::union_type: throw SchemaError("union " + type.union_def->name + " has no zero value here");
    default: return 0;
  }
}

PayloadUpgrade::PayloadUpgrade(std::string_view older_idl, std::string_view current_idl, std::string_view type_name)
    : older_(older_idl, type_name),
      current_(TypeRegistry::from_idl(current_idl)),
      type_name_(normalize_type_name(type_name)) {
  current_type_ = current_.find_type(type_name_);
  const TypePtr older_type = older_.registry().find_type(type_name_);
  if (!current_type_ || !older_type) throw SchemaError("type " + type_name_ + " is not in both schemas");
  change_ = compare_types(*older_type, *current_type_);
}

std::vector<uint8_t> PayloadUpgrade::operator()(const uint8_t* data, std::size_t size) const {
  if (change_ == SchemaChange::same) return std::vector<uint8_t>(data, data + size);
  nlohmann::json v = older_.decode(data, size);
  complete(v, *current_type_);
  const Endianness e = size >= 2 && data[1] == 0x00 ? Endianness::big : Endianness::little;
  return encode_cdr(current_, type_name_, v, e);
}

}  // namespace sbnav::recorder::schema
