#pragma once
/// @file
/// The channels the bridge derives for Foxglove's own panels, in the schemas Foxglove defines
/// (JSON encoding): foxglove.LocationFix for every vehicle's position (the Map panel),
/// foxglove.SceneUpdate with the 95 % ellipses and the beacon-AUV range lines (the 3D panel),
/// foxglove.Log for Health transitions (the Log panel).
///
/// Input is a message decoded from its IDL by recorder/schema's dynamic CDR decoder, so this
/// code knows sbnav's types by their field names only. Positions become latitude and longitude
/// through the mission datum (sbnav::LocalFrame); the 3D scene is drawn in the frame
/// `kSceneFrame`, the local frame turned to x east, y north, z up, as the 3D panel expects
/// (z up), so that it needs no map tiles and no transform.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/common/local_frame.hpp"

namespace sbnav::bridge {

inline constexpr const char* kSceneFrame = "sbnav_local_enu";
inline constexpr const char* kSceneTopic = "foxglove/scene";
inline constexpr const char* kLogTopic = "foxglove/log";

/// One derived message.
struct DerivedMessage {
  std::string topic;
  std::string schema_name;  ///< foxglove.LocationFix, foxglove.SceneUpdate or foxglove.Log
  nlohmann::json message;
};

/// A JSON schema of ours for each of the Foxglove types the bridge writes (the fields it
/// fills, with Foxglove's names and meanings), or nullopt for another name.
std::optional<std::string> derived_schema(const std::string& schema_name);

/// The derived topic of a LocationFix: "foxglove/<vehicle path>/<source>/fix", where the
/// vehicle path is the DDS topic's "[<ns>/]<vehicle>" and the source is an estimator name,
/// "gnss" or "truth".
std::string fix_topic(const std::string& vehicle_path, const std::string& source);

/// "[<ns>/]<vehicle>" and the stream of "rt/sbnav/[<ns>/]<vehicle>/<stream>", or nullopt.
std::optional<std::pair<std::string, std::string>> split_sbnav_topic(const std::string& topic);

/// Does a type feed a derived channel (NavEstimate, GnssFix, GroundTruth, AcousticRange,
/// Health)? The bridge decodes only those.
bool feeds_derived(const std::string& type_name);

class Deriver {
 public:
  explicit Deriver(const Geodetic& datum) : frame_(datum) {}

  /// The derived messages of one decoded DDS message. Throws nothing: a message with missing
  /// or ill-typed fields is counted in rejected() and gives nothing.
  std::vector<DerivedMessage> on_message(const std::string& topic, const std::string& type_name,
                                         const nlohmann::json& message);
  std::uint64_t rejected() const { return rejected_; }
  const LocalFrame& frame() const { return frame_; }

 private:
  struct RangeSeen {
    double beacon_x_m, beacon_y_m, beacon_z_m, range_m;
  };
  std::vector<DerivedMessage> nav(const std::string& vehicle, const nlohmann::json& m);
  std::vector<DerivedMessage> gnss(const std::string& vehicle, const nlohmann::json& m);
  std::vector<DerivedMessage> truth(const std::string& vehicle, const nlohmann::json& m);
  void range(const std::string& vehicle, const nlohmann::json& m);
  std::vector<DerivedMessage> health(const nlohmann::json& m);

  LocalFrame frame_;
  /// The last few delivered ranges of each vehicle path, by reception stamp: an estimate names
  /// the stamp of the last range it saw, and its range line is drawn from that range's beacon.
  std::map<std::string, std::map<std::int64_t, RangeSeen>> ranges_;
  std::map<std::string, int> health_state_;  ///< component -> last state
  std::uint64_t rejected_ = 0;
};

}  // namespace sbnav::bridge
