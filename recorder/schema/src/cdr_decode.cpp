// Plain CDR (XCDR1) to JSON, walking a TypeRegistry's types.
#include <cmath>
#include <cstring>

#include "cdr_common.hpp"
#include "registry_impl.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "utf8.hpp"

namespace sbnav::recorder::schema {

CdrError::CdrError(const std::string& what, std::size_t offset, std::string field_path)
    : SchemaError(what), offset_(offset), field_path_(std::move(field_path)) {}

namespace {

template <class Json>
class Decoder {
 public:
  Decoder(std::string type_name, const uint8_t* data, std::size_t size,
          const DecodeOptions& options)
      : type_name_(std::move(type_name)), data_(data), size_(size), options_(options) {}

  Json run(const Type& root) {
    if (size_ < 4) {
      fail_at("payload of " + std::to_string(size_) +
                  " bytes is shorter than the 4-byte encapsulation header",
              0);
    }
    const unsigned id = (static_cast<unsigned>(data_[0]) << 8) | data_[1];
    if (id == 0x0000 || id == 0x0001) {
      swap_ = (id == 0x0001) != kHostLittleEndian;
    } else if (id == 0x0002 || id == 0x0003) {
      fail_at(
          "PL_CDR encapsulation (parameter list, @mutable types) is not supported; only "
          "plain CDR (CDR_BE 00 00, CDR_LE 00 01)",
          0);
    } else if (id >= 0x0006 && id <= 0x000b) {
      fail_at("XCDR2 encapsulation " + hex16(id) +
                  " is not supported; only plain CDR (XCDR1: CDR_BE 00 00, CDR_LE 00 01)",
              0);
    } else {
      fail_at("unknown encapsulation " + hex16(id) + " (plain CDR is 00 00 or 00 01)", 0);
    }
    pos_ = 4;
    Json value = decode(root, 0);
    const std::size_t left = size_ - pos_;
    if (left > options_.max_trailing_bytes) {
      fail_at(std::to_string(left) + " bytes left after the end of the value (wrong type, or " +
                  "not CDR?)",
              pos_);
    }
    return value;
  }

 private:
  struct Segment {
    const std::string* name;  // nullptr: an index
    std::size_t index;
  };
  class Scope {
   public:
    Scope(std::vector<Segment>& path, Segment s) : path_(path) { path_.push_back(s); }
    ~Scope() { path_.pop_back(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    std::vector<Segment>& path_;
  };

  std::string path() const {
    std::string p;
    for (const auto& s : path_) {
      if (s.name != nullptr) {
        if (!p.empty()) p += '.';
        p += *s.name;
      } else {
        p += "[" + std::to_string(s.index) + "]";
      }
    }
    return p;
  }
  std::string where() const {
    const std::string p = path();
    return p.empty() ? type_name_ : type_name_ + "." + p;
  }
  [[noreturn]] void fail_at(const std::string& problem, std::size_t offset) const {
    throw CdrError(where() + ": " + problem + " (byte " + std::to_string(offset) + ")", offset,
                   path());
  }
  [[noreturn]] void fail(const std::string& problem) const { fail_at(problem, pos_); }
  [[noreturn]] void unsupported(const std::string& problem) const {
    throw SchemaError(where() + ": " + problem);
  }

  std::size_t left() const { return size_ - pos_; }
  void need(std::size_t n) const {
    if (n > left()) {
      fail("truncated: " + std::to_string(n) + " bytes needed, " + std::to_string(left()) +
           " left");
    }
  }
  void align(std::size_t n) {
    const std::size_t pad = (n - (pos_ - 4) % n) % n;
    need(pad);
    pos_ += pad;
  }
  template <class U>
  U raw() {
    align(sizeof(U));
    need(sizeof(U));
    U v;
    std::memcpy(&v, data_ + pos_, sizeof(U));
    pos_ += sizeof(U);
    return swap_ ? byte_swap(v) : v;
  }
  void enter(std::size_t depth) const {
    if (depth >= options_.max_depth) {
      fail("nesting deeper than " + std::to_string(options_.max_depth) + " levels");
    }
  }

  static Json floating(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
    return v;
  }

  // Booleans, characters, integers and enums: the JSON value and, for union labels, the
  // integer (uint64 keeps its bits).
  int64_t integral(const Type& t, Json& out) {
    switch (t.kind) {
      case TypeKind::boolean: {
        const std::size_t at = pos_;
        const uint8_t b = raw<uint8_t>();
        if (b > 1) fail_at("boolean byte is " + std::to_string(b) + ", not 0 or 1", at);
        out = b == 1;
        return b;
      }
      case TypeKind::char8: {
        const uint8_t c = raw<uint8_t>();
        std::string s;
        append_utf8(s, c);  // Latin-1
        out = s;
        return c;
      }
      case TypeKind::wchar: {
        const uint32_t c = raw<uint32_t>();
        std::string s;
        append_utf8(s, c);
        out = s;
        return c;
      }
      case TypeKind::octet:
      case TypeKind::uint8: {
        const uint8_t v = raw<uint8_t>();
        out = v;
        return v;
      }
      case TypeKind::int8: {
        const auto v = static_cast<int8_t>(raw<uint8_t>());
        out = v;
        return v;
      }
      case TypeKind::int16: {
        const auto v = static_cast<int16_t>(raw<uint16_t>());
        out = v;
        return v;
      }
      case TypeKind::uint16: {
        const uint16_t v = raw<uint16_t>();
        out = v;
        return v;
      }
      case TypeKind::int32: {
        const auto v = static_cast<int32_t>(raw<uint32_t>());
        out = v;
        return v;
      }
      case TypeKind::uint32: {
        const uint32_t v = raw<uint32_t>();
        out = v;
        return v;
      }
      case TypeKind::int64: {
        const auto v = static_cast<int64_t>(raw<uint64_t>());
        out = v;
        return v;
      }
      case TypeKind::uint64: {
        const uint64_t v = raw<uint64_t>();
        out = v;
        return static_cast<int64_t>(v);
      }
      case TypeKind::enumeration: {
        align(4);
        const std::size_t at = pos_;
        const uint32_t v = raw<uint32_t>();
        const Enumerator* e = t.enumeration->find(v);
        if (e == nullptr) {
          fail_at(std::to_string(v) + " is not an enumerator of " + t.enumeration->name, at);
        }
        out = e->name;
        return v;
      }
      default:
        unsupported(std::string("internal: not an integral type: ") + kind_name(t.kind));
    }
  }

  Json decode(const Type& t, std::size_t depth) {
    switch (t.kind) {
      case TypeKind::float32: {
        const uint32_t bits = raw<uint32_t>();
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return floating(static_cast<double>(f));
      }
      case TypeKind::float64: {
        const uint64_t bits = raw<uint64_t>();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return floating(d);
      }
      case TypeKind::string:
        return string(t);
      case TypeKind::sequence:
        return sequence(t, depth);
      case TypeKind::array: {
        enter(depth);
        const std::size_t cost = std::max<std::size_t>(1, min_wire_size(*t.element));
        if (t.element_count > left() / cost) {
          fail("array of " + std::to_string(t.element_count) + " elements needs at least " +
               std::to_string(saturating_mul(t.element_count, cost)) + " bytes, " +
               std::to_string(left()) + " left");
        }
        return array(t, 0, depth + 1);
      }
      case TypeKind::structure: {
        enter(depth);
        Json obj = Json::object();
        members(*t.structure, obj, depth + 1);
        return obj;
      }
      case TypeKind::union_type:
        return union_value(*t.union_def, depth);
      default: {
        Json out;
        integral(t, out);
        return out;
      }
    }
  }

  Json string(const Type& t) {
    align(4);
    const std::size_t at = pos_;
    const uint32_t length = raw<uint32_t>();
    if (length == 0) return std::string();  // some writers send 0 for ""
    if (length > left()) {
      fail_at("string length " + std::to_string(length) + " exceeds the " + std::to_string(left()) +
                  " bytes left",
              at);
    }
    const auto* chars = reinterpret_cast<const char*>(data_ + pos_);
    if (chars[length - 1] != '\0') fail_at("string is not NUL-terminated", at);
    const std::size_t n = length - 1;
    if (t.bound != 0 && n > t.bound) {
      fail_at(
          "string of " + std::to_string(n) + " bytes exceeds its bound " + std::to_string(t.bound),
          at);
    }
    pos_ += length;
    return sanitize_utf8(chars, n);
  }

  Json sequence(const Type& t, std::size_t depth) {
    enter(depth);
    align(4);
    const std::size_t at = pos_;
    const uint32_t n = raw<uint32_t>();
    if (t.bound != 0 && n > t.bound) {
      fail_at("sequence of " + std::to_string(n) + " elements exceeds its bound " +
                  std::to_string(t.bound),
              at);
    }
    const std::size_t cost = std::max<std::size_t>(1, min_wire_size(*t.element));
    if (n > left() / cost) {
      fail_at("sequence of " + std::to_string(n) + " elements needs at least " +
                  std::to_string(saturating_mul(n, cost)) + " bytes, " + std::to_string(left()) +
                  " left",
              at);
    }
    Json arr = Json::array();
    arr.template get_ref<typename Json::array_t&>().reserve(n);
    for (uint32_t i = 0; i < n; ++i) {
      Scope s(path_, {nullptr, i});
      arr.push_back(decode(*t.element, depth + 1));
    }
    return arr;
  }

  Json array(const Type& t, std::size_t dim, std::size_t depth) {
    Json arr = Json::array();
    const uint32_t n = t.dims[dim];
    arr.template get_ref<typename Json::array_t&>().reserve(n);
    for (uint32_t i = 0; i < n; ++i) {
      Scope s(path_, {nullptr, i});
      arr.push_back(dim + 1 < t.dims.size() ? array(t, dim + 1, depth) : decode(*t.element, depth));
    }
    return arr;
  }

  void check_decodable(const std::string& name, bool defined, Extensibility ext) const {
    if (!defined) unsupported(name + " is only forward-declared in the schema");
    if (ext != Extensibility::final_type) {
      unsupported(name + " is " + (ext == Extensibility::appendable ? "@appendable" : "@mutable") +
                  ": only @final types in plain CDR (XCDR1) are decoded");
    }
  }

  void member(const Member& m, Json& obj, std::size_t depth) {
    if (m.non_serialized) return;
    Scope s(path_, {&m.name, 0});
    if (m.optional) unsupported("@optional members are not supported");
    obj[m.name] = decode(*m.type, depth);
  }

  void members(const StructDef& def, Json& obj, std::size_t depth) {
    check_decodable(def.name, def.defined, def.extensibility);
    if (def.base != nullptr) members(*def.base, obj, depth);
    for (const auto& m : def.members) member(m, obj, depth);
  }

  Json union_value(const UnionDef& def, std::size_t depth) {
    enter(depth);
    check_decodable(def.name, def.defined, def.extensibility);
    Json obj = Json::object();
    Json d;
    int64_t label = 0;
    {
      static const std::string kD = "_d";
      Scope s(path_, {&kD, 0});
      label = integral(*def.discriminator, d);
    }
    obj["_d"] = std::move(d);
    if (const UnionCase* c = def.select(label)) member(c->member, obj, depth + 1);
    return obj;
  }

  std::string type_name_;
  const uint8_t* data_;
  std::size_t size_;
  const DecodeOptions& options_;
  std::size_t pos_ = 0;
  bool swap_ = false;
  std::vector<Segment> path_;
};

TypePtr resolve(const TypeRegistry& registry, std::string_view type_name) {
  TypePtr t = registry.find_type(type_name);
  if (t) return t;
  std::string known;
  const auto names = registry.message_type_names();
  for (std::size_t i = 0; i < names.size() && i < 8; ++i) known += (i ? ", " : "") + names[i];
  if (names.size() > 8) known += ", ...";
  throw SchemaError("no type '" + std::string(type_name) + "' in the schema" +
                    (known.empty() ? " (it declares no struct)" : " (it has " + known + ")"));
}

template <class Json>
Json decode_type(const Type& type, std::string_view type_name, const uint8_t* data,
                 std::size_t size, const DecodeOptions& options) {
  static const uint8_t empty = 0;
  Decoder<Json> decoder(normalize_type_name(type_name), data != nullptr ? data : &empty,
                        data != nullptr ? size : 0, options);
  return decoder.run(type);
}

template <class Json>
const Json* find_field_in(const Json& message, std::string_view path) {
  const Json* node = &message;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string_view::npos || close == i + 1) return nullptr;
      std::size_t index = 0;
      for (std::size_t k = i + 1; k < close; ++k) {
        if (path[k] < '0' || path[k] > '9' || index > (static_cast<std::size_t>(-1) / 10) - 9) {
          return nullptr;
        }
        index = index * 10 + static_cast<std::size_t>(path[k] - '0');
      }
      if (!node->is_array() || index >= node->size()) return nullptr;
      node = &(*node)[index];
      i = close + 1;
      continue;
    }
    if (path[i] == '.') {
      if (i == 0) return nullptr;
      ++i;
    }
    std::size_t end = i;
    while (end < path.size() && path[end] != '.' && path[end] != '[') ++end;
    if (end == i || !node->is_object()) return nullptr;
    const auto it = node->find(std::string(path.substr(i, end - i)));
    if (it == node->end()) return nullptr;
    node = &*it;
    i = end;
  }
  return node;
}

template <class Json>
double as_double_of(const Json& v) {
  if (v.is_number()) return v.template get<double>();
  if (v.is_string()) {
    const auto& s = v.template get_ref<const std::string&>();
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  throw SchemaError("not a number: " + v.dump(-1, ' ', false, Json::error_handler_t::replace));
}

}  // namespace

nlohmann::json decode_cdr(const TypeRegistry& registry, std::string_view type_name,
                          const uint8_t* data, std::size_t size, const DecodeOptions& options) {
  return decode_type<nlohmann::json>(*resolve(registry, type_name), type_name, data, size, options);
}

nlohmann::ordered_json decode_cdr_ordered(const TypeRegistry& registry, std::string_view type_name,
                                          const uint8_t* data, std::size_t size,
                                          const DecodeOptions& options) {
  return decode_type<nlohmann::ordered_json>(*resolve(registry, type_name), type_name, data, size,
                                             options);
}

MessageDecoder::MessageDecoder(std::string_view idl_text, std::string_view type_name,
                               DecodeOptions options)
    : registry_(TypeRegistry::from_idl(idl_text)),
      type_name_(normalize_type_name(type_name)),
      type_(resolve(registry_, type_name)),
      options_(options) {}

nlohmann::json MessageDecoder::decode(const uint8_t* data, std::size_t size) const {
  return decode_type<nlohmann::json>(*type_, type_name_, data, size, options_);
}

nlohmann::ordered_json MessageDecoder::decode_ordered(const uint8_t* data, std::size_t size) const {
  return decode_type<nlohmann::ordered_json>(*type_, type_name_, data, size, options_);
}

double as_double(const nlohmann::json& value) { return as_double_of(value); }
double as_double(const nlohmann::ordered_json& value) { return as_double_of(value); }

const nlohmann::json* find_field(const nlohmann::json& message, std::string_view path) {
  return find_field_in(message, path);
}
const nlohmann::ordered_json* find_field(const nlohmann::ordered_json& message,
                                         std::string_view path) {
  return find_field_in(message, path);
}

}  // namespace sbnav::recorder::schema
