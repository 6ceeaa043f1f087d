#include "sbnav/recorder/recorder.hpp"
#include "sbnav/schema/builtin.hpp"

namespace sbnav::recorder {

std::optional<bag::Schema> builtin_schema(const std::string& type_name) {
  const std::string* idl = schema::find_builtin_idl(type_name);
  if (!idl) return std::nullopt;
  return bag::Schema{type_name, "omgidl", *idl};
}

}  // namespace sbnav::recorder
