// The IDL texts of sbnav's own messages (idl/sbnav/msg/*.idl), embedded at build time: what
// the recorder writes as each channel's omgidl schema.
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace sbnav::recorder::schema {

// Every struct of sbnav's IDL files, by fully scoped name ("sbnav::msg::NavEstimate"), to the
// self-contained IDL text of the file that defines it (includes inlined).
const std::map<std::string, std::string>& builtin_idl();

// The embedded IDL text for a DDS type name (fastddsgen 2.x names are the scoped names,
// "sbnav::msg::NavEstimate"; "::sbnav::msg::X", "sbnav/msg/X" and ROS 2's
// "sbnav::msg::dds_::X_" are accepted too), or nullptr when sbnav has no such type.
const std::string* find_builtin_idl(std::string_view dds_type_name);

}  // namespace sbnav::recorder::schema
