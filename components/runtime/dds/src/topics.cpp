#include "sbnav/runtime/dds/topics.hpp"

#include <vector>

namespace sbnav::runtime::dds {

std::string topic_name(const std::string& ns, const std::string& vehicle,
                       const std::string& stream) {
  return kTopicPrefix + (ns.empty() ? "" : ns + "/") + vehicle + "/" + stream;
}

std::optional<TopicName> parse_topic_name(const std::string& topic) {
  const std::string prefix = kTopicPrefix;
  if (topic.rfind(prefix, 0) != 0) return std::nullopt;
  std::vector<std::string> parts;
  std::size_t start = prefix.size();
  for (;;) {
    const auto k = topic.find('/', start);
    parts.push_back(topic.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 1;
  }
  if (parts.size() < 2 || parts.size() > 3) return std::nullopt;
  TopicName t;
  t.stream = parts.back();
  t.vehicle = parts[parts.size() - 2];
  if (parts.size() == 3) t.ns = parts[0];
  return t;
}

}  // namespace sbnav::runtime::dds
