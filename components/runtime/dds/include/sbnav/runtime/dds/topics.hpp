#pragma once
/// @file
/// sbnav's topic names, built and parsed in one place: "rt/sbnav/[<ns>/]<vehicle>/<stream>"
/// (ROS 2 naming: the "rt/" prefix is what ROS 2 gives its topics on DDS). `ns` is a world
/// (the simulator's per-estimator worlds) or empty; `stream` is dvl, attitude, depth, range,
/// gnss, nav, nav_relay, truth or sound_speed. Health, shared by every component, is `kHealthTopic`.

#include <optional>
#include <string>

namespace sbnav::runtime::dds {

inline constexpr const char* kTopicPrefix = "rt/sbnav/";
inline constexpr const char* kHealthTopic = "rt/sbnav/health";
/// QoS profiles of the latched topics (Health, sound_speed): the writer keeps its last samples
/// for readers that match later, and such a reader asks for them (sbnav_qos.xml).
inline constexpr const char* kLatchedWriterProfile = "sbnav_transient_local_writer";
inline constexpr const char* kLatchedReaderProfile = "sbnav_transient_local_reader";

/// The parts of a topic name.
struct TopicName {
  std::string ns;  ///< empty without a namespace
  std::string vehicle;
  std::string stream;
};

/// "rt/sbnav/[<ns>/]<vehicle>/<stream>" (`ns` may be empty).
std::string topic_name(const std::string& ns, const std::string& vehicle,
                       const std::string& stream);

/// The parts of a name topic_name() builds: the prefix, then two or three '/'-separated parts;
/// nullopt for any other name (health, other software's topics).
std::optional<TopicName> parse_topic_name(const std::string& topic);

}  // namespace sbnav::runtime::dds
