#pragma once
// The recorder component: every topic (or a list) into an MCAP bag, with Health and a stats
// file. `sbnav run` and the vehicle launch files start it; `sbnav bag record` runs it alone.

#include <cstdint>
#include <memory>
#include <string>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::recorder {

std::unique_ptr<runtime::dds::Component> make_recorder_component();

/// `path` if it does not exist, else the first free `<stem>.<k><ext>` (k = 1, 2, ...): a
/// restarted recorder continues in a second file and never overwrites the first.
std::string next_free_path(const std::string& path);

/// `pattern` with every `{date}` replaced by the UTC date of `unix_s` (YYYY-MM-DD): a
/// vehicle's recorder writes `/var/lib/sbnav/bags/{date}/auv/mission.mcap`, one folder a day,
/// which `sbnav bag prune` removes oldest first. The date is taken when the recorder starts.
std::string expand_date(const std::string& pattern, std::int64_t unix_s);

}  // namespace sbnav::recorder
