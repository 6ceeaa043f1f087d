// Fuzz target: CDR payloads of sbnav's own types. The first byte picks the type (in the
// order of builtin_idl()), the rest is the payload with its encapsulation header. Bad bytes
// may only raise CdrError; whatever decodes must dump as JSON and survive an encode/decode
// round trip unchanged.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/cdr.hpp"

namespace sch = sbnav::recorder::schema;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<std::pair<std::string, sch::TypeRegistry>> types = [] {
    std::vector<std::pair<std::string, sch::TypeRegistry>> v;
    for (const auto& [name, idl] : sch::builtin_idl()) {
      v.emplace_back(name, sch::TypeRegistry::from_idl(idl));
    }
    return v;
  }();
  if (size < 1 || types.empty()) return 0;
  const auto& [name, registry] = types[data[0] % types.size()];
  nlohmann::json value;
  try {
    value = sch::decode_cdr(registry, name, data + 1, size - 1);
  } catch (const sch::CdrError&) {
    return 0;
  }
  const std::string text = value.dump();
  if (text.find("\xEF\xBF\xBD") != std::string::npos) return 0;  // U+FFFD: bytes replaced
  const auto endianness = size > 2 && data[2] == 0 ? sch::Endianness::big : sch::Endianness::little;
  const auto bytes = sch::encode_cdr(registry, name, value, endianness);
  if (sch::decode_cdr(registry, name, bytes.data(), bytes.size()) != value) std::abort();
  return 0;
}
