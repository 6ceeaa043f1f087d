// Fuzz target: IDL text. Bad text may only raise IdlError; every message type of a schema
// that parses is decoded from two payloads (zeros, and the input itself) and re-encoded,
// where only SchemaError may come out.
#include <algorithm>
#include <cstdint>
#include <string_view>
#include <vector>

#include "sbnav/recorder/schema/cdr.hpp"

namespace sch = sbnav::recorder::schema;

namespace {
void exercise(const sch::TypeRegistry& registry, const std::string& name,
              const std::vector<uint8_t>& payload) {
  try {
    const auto value = sch::decode_cdr(registry, name, payload.data(), payload.size());
    (void)value.dump();
    (void)sch::encode_cdr(registry, name, value);
  } catch (const sch::SchemaError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto registry = sch::TypeRegistry::from_idl(text);
    std::vector<uint8_t> zeros(72, 0);
    zeros[1] = 0x01;
    std::vector<uint8_t> own{0x00, 0x01, 0x00, 0x00};
    own.insert(own.end(), data, data + std::min<size_t>(size, 256));
    const auto names = registry.message_type_names();
    for (std::size_t i = 0; i < names.size() && i < 16; ++i) {
      exercise(registry, names[i], zeros);
      exercise(registry, names[i], own);
    }
  } catch (const sch::IdlError&) {
  }
  return 0;
}
