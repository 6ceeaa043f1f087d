#pragma once
// NavEstimate and GroundTruth from a bag, whatever version of their schema recorded it.
//
// Fields are only ever appended to sbnav's messages (idl/README.md). A bag recorded before an
// append has the shorter message, which the generated type cannot read; the channel's own
// embedded schema can. So: the generated type first (this build's schema, the usual case),
// else the bag's schema through the dynamic decoder (recorder/schema), the missing fields at
// their "none" value (no extra states; NaN truths).

#include <sbnav/msg/GroundTruth.h>
#include <sbnav/msg/NavEstimate.h>

#include <map>
#include <memory>
#include <string>

#include "sbnav/recorder/storage/storage.hpp"
#include "sbnav/runtime/dds/cdr.hpp"
#include "sbnav/recorder/schema/cdr.hpp"

namespace sbnav::cli {

class BagMessages {
 public:
  /// The channels of the bag the messages come from (for their schemas).
  explicit BagMessages(const std::vector<recorder::storage::ChannelStats>& channels);
  /// False when the bytes decode with neither schema, or (counted in over_bound()) when they
  /// hold more extra states than NavEstimate's bound: the generated type does not check it.
  bool nav(const recorder::storage::MessageView& m, msg::NavEstimate& out);
  bool truth(const recorder::storage::MessageView& m, msg::GroundTruth& out);
  /// Messages read through their bag's own schema (an older version of the type).
  std::uint64_t old_schema_messages() const { return old_schema_; }
  std::uint64_t over_bound() const { return over_bound_; }

 private:
  const recorder::schema::MessageDecoder* embedded(recorder::storage::ChannelId id);
  runtime::dds::CdrDecoder cdr_;
  std::map<recorder::storage::ChannelId, recorder::storage::Schema> schemas_;
  std::map<recorder::storage::ChannelId, std::unique_ptr<recorder::schema::MessageDecoder>> decoders_;  // null: unusable
  std::uint64_t old_schema_ = 0, over_bound_ = 0;
};

/// NavEstimate's bound on extra states (idl/sbnav/msg/NavEstimate.idl).
inline constexpr std::size_t kMaxExtraStates = 8;

/// The fields `j` (a decoded NavEstimate of any version) has; those it lacks keep their value.
void nav_from_json(const nlohmann::json& j, msg::NavEstimate& out);
void truth_from_json(const nlohmann::json& j, msg::GroundTruth& out);

}  // namespace sbnav::cli
