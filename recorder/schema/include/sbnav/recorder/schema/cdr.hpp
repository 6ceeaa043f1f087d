// Dynamic CDR: plain CDR (XCDR1, what Fast DDS 2.9 writes) of any type of a TypeRegistry
// to JSON and back, without compile-time types.
//
// JSON mapping (decode and encode):
//   integers             JSON integers (int64 and uint64 exact)
//   float, double        JSON numbers; NaN and infinities as the strings "NaN", "Infinity",
//                        "-Infinity" (as the protobuf JSON mapping does); as_double() reads both
//   boolean              true / false
//   char, wchar          a string of one character
//   string               the bytes as UTF-8; an invalid UTF-8 byte becomes U+FFFD, so dump()
//                        never throws
//   octet sequences      arrays of integers, like every sequence
//   T x[N][M]            nested arrays
//   enum                 the enumerator's name
//   struct               an object, members in declaration order (base struct's first)
//   union                {"_d": discriminator, "<member>": value}; no member when no case
//                        (and no default) is selected
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/recorder/schema/types.hpp"

namespace sbnav::recorder::schema {

// Bad CDR bytes for the type. what() names the type, the field path ("counters[3].name"),
// the byte offset (from the start of the payload, the encapsulation header included) and the
// problem.
class CdrError : public SchemaError {
 public:
  CdrError(const std::string& what, std::size_t offset, std::string field_path);
  std::size_t offset() const { return offset_; }
  const std::string& field_path() const { return field_path_; }

 private:
  std::size_t offset_;
  std::string field_path_;
};

struct DecodeOptions {
  // Nesting of structs, unions, sequences and arrays a payload may have.
  std::size_t max_depth = 64;
  // Bytes after the last field that are accepted (alignment padding of the sample).
  std::size_t max_trailing_bytes = 7;
};

// Decodes a serialized payload: the 4-byte encapsulation header (CDR_BE 00 00 or CDR_LE
// 00 01; PL_CDR and XCDR2 are refused) and the value of `type_name`. Throws CdrError for bad
// bytes and SchemaError for a type it cannot decode (unknown, forward-declared only,
// @appendable / @mutable, @optional members). Every length is checked against the bytes
// left before anything is allocated.
nlohmann::json decode_cdr(const TypeRegistry& registry, std::string_view type_name,
                          const uint8_t* data, std::size_t size, const DecodeOptions& options = {});
// The same with object members in declaration order (for output people read).
nlohmann::ordered_json decode_cdr_ordered(const TypeRegistry& registry, std::string_view type_name,
                                          const uint8_t* data, std::size_t size,
                                          const DecodeOptions& options = {});

enum class Endianness : uint8_t { little, big };

// Serializes `value` (the JSON mapping above; every member present, no unknown member) as a
// payload with its encapsulation header; padding bytes are zero. Throws SchemaError naming
// the field for a value that does not fit the type.
std::vector<uint8_t> encode_cdr(const TypeRegistry& registry, std::string_view type_name,
                                const nlohmann::json& value,
                                Endianness endianness = Endianness::little);

// One schema's type, parsed once, for decoding many messages (a bag channel).
class MessageDecoder {
 public:
  // Parses `idl_text` and looks `type_name` up in it: IdlError / SchemaError if either fails.
  MessageDecoder(std::string_view idl_text, std::string_view type_name, DecodeOptions options = {});
  nlohmann::json decode(const uint8_t* data, std::size_t size) const;
  nlohmann::ordered_json decode_ordered(const uint8_t* data, std::size_t size) const;
  const TypeRegistry& registry() const { return registry_; }
  const std::string& type_name() const { return type_name_; }

 private:
  TypeRegistry registry_;
  std::string type_name_;
  TypePtr type_;
  DecodeOptions options_;
};

// A decoded number as double: JSON numbers, and "NaN", "Infinity", "-Infinity". Throws
// SchemaError for anything else.
double as_double(const nlohmann::json& value);
double as_double(const nlohmann::ordered_json& value);

// The value at `path` in a decoded message ("pose.position.x_m", "counters[2].value",
// "cov[1][0]"), or nullptr when there is none.
const nlohmann::json* find_field(const nlohmann::json& message, std::string_view path);
const nlohmann::ordered_json* find_field(const nlohmann::ordered_json& message,
                                         std::string_view path);

}  // namespace sbnav::recorder::schema
