#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/recorder/schema/builtin.hpp"

namespace sbnav::recorder::dds {

std::optional<recorder::storage::Schema> builtin_schema(const std::string& type_name) {
  const std::string* idl = recorder::schema::find_builtin_idl(type_name);
  if (!idl) return std::nullopt;
  return recorder::storage::Schema{type_name, "omgidl", *idl};
}

}  // namespace sbnav::recorder::dds
