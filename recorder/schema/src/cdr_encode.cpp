// JSON to plain CDR (XCDR1): the inverse of the decoder's mapping.
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "cdr_common.hpp"
#include "registry_impl.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "utf8.hpp"

namespace sbnav::recorder::schema {
namespace {

using Json = nlohmann::json;

constexpr std::size_t kMaxDepth = 64;

class Encoder {
 public:
  Encoder(std::string type_name, Endianness endianness)
      : type_name_(std::move(type_name)),
        swap_((endianness == Endianness::little) != kHostLittleEndian) {
    out_ = {0x00, endianness == Endianness::little ? uint8_t{0x01} : uint8_t{0x00}, 0x00, 0x00};
  }

  std::vector<uint8_t> run(const Type& root, const Json& value) {
    encode(root, value, 0);
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    std::string p;
    for (const auto& s : path_) {
      if (s.first != nullptr) {
        p += (p.empty() ? "" : ".") + *s.first;
      } else {
        p += "[" + std::to_string(s.second) + "]";
      }
    }
    throw SchemaError(type_name_ + (p.empty() ? "" : "." + p) + ": " + problem);
  }
  class Scope {
   public:
    Scope(Encoder& e, const std::string* name, std::size_t index) : e_(e) {
      e_.path_.emplace_back(name, index);
    }
    ~Scope() { e_.path_.pop_back(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    Encoder& e_;
  };

  void align(std::size_t n) {
    while ((out_.size() - 4) % n != 0) out_.push_back(0);
  }
  template <class U>
  void put(U v) {
    align(sizeof(U));
    if (swap_) v = byte_swap(v);
    uint8_t bytes[sizeof(U)];
    std::memcpy(bytes, &v, sizeof(U));
    out_.insert(out_.end(), bytes, bytes + sizeof(U));
  }

  static std::string text(const Json& v) {
    return v.dump(-1, ' ', false, Json::error_handler_t::replace);
  }

  // The integer a JSON value holds if it lies in [lo, hi]; fails otherwise.
  int64_t signed_in(const Json& v, int64_t lo, int64_t hi, const char* type) const {
    if (v.is_number_unsigned()) {
      const auto u = v.get<uint64_t>();
      if (u <= static_cast<uint64_t>(hi)) return static_cast<int64_t>(u);
    } else if (v.is_number_integer()) {
      const auto s = v.get<int64_t>();
      if (s >= lo && s <= hi) return s;
    } else {
      fail("expected an integer (" + std::string(type) + "), found " + text(v));
    }
    fail(text(v) + " does not fit " + type);
  }
  uint64_t unsigned_in(const Json& v, uint64_t hi, const char* type) const {
    if (v.is_number_unsigned()) {
      const auto u = v.get<uint64_t>();
      if (u <= hi) return u;
    } else if (v.is_number_integer()) {
      const auto s = v.get<int64_t>();
      if (s >= 0 && static_cast<uint64_t>(s) <= hi) return static_cast<uint64_t>(s);
    } else {
      fail("expected an integer (" + std::string(type) + "), found " + text(v));
    }
    fail(text(v) + " does not fit " + type);
  }
  double number(const Json& v) const {
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      const auto& s = v.get_ref<const std::string&>();
      if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
      if (s == "Infinity") return std::numeric_limits<double>::infinity();
      if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
    }
    fail("expected a number, \"NaN\", \"Infinity\" or \"-Infinity\", found " + text(v));
  }
  uint32_t character(const Json& v, uint32_t max) const {
    if (v.is_string()) {
      const int64_t c = single_code_point(v.get_ref<const std::string&>());
      if (c >= 0 && c <= max) return static_cast<uint32_t>(c);
    }
    fail("expected a string of one character (up to U+" + std::to_string(max) + "), found " +
         text(v));
  }

  // Booleans, characters, integers and enums; returns the union label value.
  int64_t integral(const Type& t, const Json& v) {
    switch (t.kind) {
      case TypeKind::boolean:
        if (!v.is_boolean()) fail("expected true or false, found " + text(v));
        put<uint8_t>(v.get<bool>() ? 1 : 0);
        return v.get<bool>() ? 1 : 0;
      case TypeKind::char8: {
        const uint32_t c = character(v, 255);
        put(static_cast<uint8_t>(c));
        return c;
      }
      case TypeKind::wchar: {
        const uint32_t c = character(v, 0x10FFFF);
        put(c);
        return c;
      }
      case TypeKind::octet:
      case TypeKind::uint8: {
        const auto u = static_cast<uint8_t>(unsigned_in(v, 255, kind_name(t.kind)));
        put(u);
        return u;
      }
      case TypeKind::int8: {
        const auto s = static_cast<int8_t>(signed_in(v, -128, 127, "int8"));
        put(static_cast<uint8_t>(s));
        return s;
      }
      case TypeKind::int16: {
        const auto s = static_cast<int16_t>(signed_in(v, -32768, 32767, "short"));
        put(static_cast<uint16_t>(s));
        return s;
      }
      case TypeKind::uint16: {
        const auto u = static_cast<uint16_t>(unsigned_in(v, 65535, "unsigned short"));
        put(u);
        return u;
      }
      case TypeKind::int32: {
        const auto s = static_cast<int32_t>(signed_in(v, std::numeric_limits<int32_t>::min(),
                                                      std::numeric_limits<int32_t>::max(), "long"));
        put(static_cast<uint32_t>(s));
        return s;
      }
      case TypeKind::uint32: {
        const auto u = static_cast<uint32_t>(
            unsigned_in(v, std::numeric_limits<uint32_t>::max(), "unsigned long"));
        put(u);
        return u;
      }
      case TypeKind::int64: {
        const int64_t s = signed_in(v, std::numeric_limits<int64_t>::min(),
                                    std::numeric_limits<int64_t>::max(), "long long");
        put(static_cast<uint64_t>(s));
        return s;
      }
      case TypeKind::uint64: {
        const uint64_t u =
            unsigned_in(v, std::numeric_limits<uint64_t>::max(), "unsigned long long");
        put(u);
        return static_cast<int64_t>(u);
      }
      case TypeKind::enumeration: {
        const Enumerator* e = nullptr;
        if (v.is_string()) e = t.enumeration->find(v.get_ref<const std::string&>());
        if (v.is_number_integer() && v.get<int64_t>() >= 0 &&
            v.get<int64_t>() <= std::numeric_limits<uint32_t>::max()) {
          e = t.enumeration->find(static_cast<uint32_t>(v.get<int64_t>()));
        }
        if (e == nullptr) fail(text(v) + " is not an enumerator of " + t.enumeration->name);
        put(e->value);
        return e->value;
      }
      default:
        fail(std::string("internal: not an integral type: ") + kind_name(t.kind));
    }
  }

  void encode(const Type& t, const Json& v, std::size_t depth) {
    if (depth >= kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    switch (t.kind) {
      case TypeKind::float32: {
        const double d = number(v);
        if (std::isfinite(d) && std::fabs(d) > std::numeric_limits<float>::max()) {
          fail(text(v) + " does not fit float");
        }
        const auto f = static_cast<float>(d);
        uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        put(bits);
        return;
      }
      case TypeKind::float64: {
        const double d = number(v);
        uint64_t bits;
        std::memcpy(&bits, &d, sizeof bits);
        put(bits);
        return;
      }
      case TypeKind::string: {
        if (!v.is_string()) fail("expected a string, found " + text(v));
        const auto& s = v.get_ref<const std::string&>();
        if (t.bound != 0 && s.size() > t.bound) {
          fail("string of " + std::to_string(s.size()) + " bytes exceeds its bound " +
               std::to_string(t.bound));
        }
        if (s.size() >= std::numeric_limits<uint32_t>::max()) fail("string too long for CDR");
        put(static_cast<uint32_t>(s.size() + 1));
        out_.insert(out_.end(), s.begin(), s.end());
        out_.push_back(0);
        return;
      }
      case TypeKind::sequence: {
        if (!v.is_array()) fail("expected an array, found " + text(v));
        if (t.bound != 0 && v.size() > t.bound) {
          fail("sequence of " + std::to_string(v.size()) + " elements exceeds its bound " +
               std::to_string(t.bound));
        }
        if (v.size() > std::numeric_limits<uint32_t>::max()) fail("sequence too long for CDR");
        put(static_cast<uint32_t>(v.size()));
        for (std::size_t i = 0; i < v.size(); ++i) {
          Scope s(*this, nullptr, i);
          encode(*t.element, v[i], depth + 1);
        }
        return;
      }
      case TypeKind::array:
        return array(t, v, 0, depth + 1);
      case TypeKind::structure: {
        if (!v.is_object()) fail("expected an object, found " + text(v));
        std::set<std::string> known;
        members(*t.structure, v, depth + 1, known);
        for (auto it = v.begin(); it != v.end(); ++it) {
          if (known.count(it.key()) == 0) {
            fail("unknown member '" + it.key() + "' of " + t.structure->name);
          }
        }
        return;
      }
      case TypeKind::union_type:
        return union_value(*t.union_def, v, depth + 1);
      default:
        integral(t, v);
        return;
    }
  }

  void array(const Type& t, const Json& v, std::size_t dim, std::size_t depth) {
    const uint32_t n = t.dims[dim];
    if (!v.is_array() || v.size() != n) {
      fail("expected an array of " + std::to_string(n) + " elements, found " + text(v));
    }
    for (uint32_t i = 0; i < n; ++i) {
      Scope s(*this, nullptr, i);
      if (dim + 1 < t.dims.size()) {
        array(t, v[i], dim + 1, depth);
      } else {
        encode(*t.element, v[i], depth);
      }
    }
  }

  void check_encodable(const std::string& name, bool defined, Extensibility ext) const {
    if (!defined) fail(name + " is only forward-declared in the schema");
    if (ext != Extensibility::final_type) {
      fail(name + " is not @final: only @final types in plain CDR (XCDR1) are encoded");
    }
  }

  void member(const Member& m, const Json& obj, std::size_t depth) {
    Scope s(*this, &m.name, 0);
    if (m.optional) fail("@optional members are not supported");
    const auto it = obj.find(m.name);
    if (it == obj.end()) fail("missing");
    encode(*m.type, *it, depth);
  }

  void members(const StructDef& def, const Json& obj, std::size_t depth,
               std::set<std::string>& known) {
    check_encodable(def.name, def.defined, def.extensibility);
    if (def.base != nullptr) members(*def.base, obj, depth, known);
    for (const auto& m : def.members) {
      if (m.non_serialized) continue;
      known.insert(m.name);
      member(m, obj, depth);
    }
  }

  void union_value(const UnionDef& def, const Json& v, std::size_t depth) {
    check_encodable(def.name, def.defined, def.extensibility);
    if (!v.is_object()) fail("expected an object with \"_d\", found " + text(v));
    const auto d = v.find("_d");
    if (d == v.end()) fail("union " + def.name + " needs its discriminator \"_d\"");
    int64_t label = 0;
    {
      static const std::string kD = "_d";
      Scope s(*this, &kD, 0);
      label = integral(*def.discriminator, *d);
    }
    const UnionCase* c = def.select(label);
    const std::size_t expected = c != nullptr ? 2 : 1;
    if (c != nullptr) member(c->member, v, depth);
    if (v.size() != expected) {
      fail(c != nullptr ? "union " + def.name + " with _d " + text(*d) + " holds only '" +
                              c->member.name + "'"
                        : "union " + def.name + " with _d " + text(*d) + " holds no member");
    }
  }

  std::string type_name_;
  bool swap_;
  std::vector<uint8_t> out_;
  std::vector<std::pair<const std::string*, std::size_t>> path_;
};

}  // namespace

std::vector<uint8_t> encode_cdr(const TypeRegistry& registry, std::string_view type_name,
                                const nlohmann::json& value, Endianness endianness) {
  const TypePtr type = registry.find_type(type_name);
  if (!type) throw SchemaError("no type '" + std::string(type_name) + "' in the schema");
  Encoder encoder(normalize_type_name(type_name), endianness);
  return encoder.run(*type, value);
}

}  // namespace sbnav::recorder::schema
