// Payloads of an older schema republished as the current one. sbnav's messages only ever grow
// at the end (idl/README.md: fields are appended, never removed or reordered), and Fast DDS 2.9's
// generated types refuse a payload shorter than their own layout: a reader of today's
// DvlVelocity drops every sample of a bag recorded before `water_track` was appended. So
// `sbnav bag play` and `sbnav replay` decode such a payload with the bag's own schema, give the
// appended members their zero value (0, false, "", empty sequences, the first enumerator) and
// encode it with the current schema.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/recorder/schema/cdr.hpp"
#include "sbnav/recorder/schema/types.hpp"

namespace sbnav::recorder::schema {

// How an older type relates to the current one.
enum class SchemaChange : uint8_t {
  same,      // the same members all the way down: payloads pass unchanged
  appended,  // the current type is the older one with members appended (at any depth)
};

// Compares `older` with `current` member by member (names and kinds, bounds of strings and
// sequences, array dimensions). Throws SchemaError naming the first member that is neither the
// same nor appended: a removed, renamed, retyped or reordered member.
SchemaChange compare_types(const Type& older, const Type& current);

// The zero value of `type` in the JSON mapping of cdr.hpp. Throws SchemaError for a union.
nlohmann::json zero_value(const Type& type);

// One channel's upgrade from the bag's schema (`older_idl`) to the current one, for
// `type_name`. Construction throws IdlError / SchemaError (a schema that does not parse, a type
// not in it, or a change that is not an append).
class PayloadUpgrade {
 public:
  PayloadUpgrade(std::string_view older_idl, std::string_view current_idl, std::string_view type_name);
  SchemaChange change() const { return change_; }
  // The payload in the current schema: a copy for `same`; throws CdrError when the payload
  // does not decode with the older schema.
  std::vector<uint8_t> operator()(const uint8_t* data, std::size_t size) const;

 private:
  MessageDecoder older_;
  TypeRegistry current_;
  std::string type_name_;
  TypePtr current_type_;
  SchemaChange change_ = SchemaChange::same;
};

}  // namespace sbnav::recorder::schema
