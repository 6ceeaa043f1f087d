#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/types.hpp"

namespace sbnav::recorder::schema {

const std::string* find_builtin_idl(std::string_view dds_type_name) {
  const auto& table = builtin_idl();
  const auto it = table.find(normalize_type_name(dds_type_name));
  return it == table.end() ? nullptr : &it->second;
}

}  // namespace sbnav::recorder::schema
