#include "sbnav/schema/builtin.hpp"
#include "sbnav/schema/types.hpp"

namespace sbnav::schema {

const std::string* find_builtin_idl(std::string_view dds_type_name) {
  const auto& table = builtin_idl();
  const auto it = table.find(normalize_type_name(dds_type_name));
  return it == table.end() ? nullptr : &it->second;
}

}  // namespace sbnav::schema
