// TEMPORARY until the embedded-schema library lands: reads sbnav's IDL from the source tree.
#include <fstream>
#include <sstream>

#include "sbnav/recorder/recorder.hpp"

namespace sbnav::recorder {

std::optional<bag::Schema> builtin_schema(const std::string& type_name) {
  const std::string prefix = "sbnav::msg::";
  if (type_name.rfind(prefix, 0) != 0) return std::nullopt;
  std::ifstream in(std::string(SBNAV_IDL_DIR) + "/" + type_name.substr(prefix.size()) + ".idl");
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return bag::Schema{type_name, "omgidl", s.str()};
}

}  // namespace sbnav::recorder
