#include "sbnav/recorder/player.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <thread>

#include "sbnav/recorder/raw_type.hpp"
#include "sbnav/runtime/dds.hpp"

namespace sbnav::recorder {
namespace dds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::map<std::string, std::string> parse_remaps(const std::vector<std::string>& args) {
  std::map<std::string, std::string> out;
  for (const auto& a : args) {
    const auto k = a.find(":=");
    if (k == std::string::npos || k == 0 || k + 2 >= a.size())
      throw std::invalid_argument("--remap '" + a + "': expected FROM:=TO");
    const std::string from = a.substr(0, k), to = a.substr(k + 2);
    if (out.count(from)) throw std::invalid_argument("--remap: '" + from + "' remapped twice");
    out[from] = to;
  }
  return out;
}

namespace {

struct Output {
  struct Listener : dds::DataWriterListener {
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      std::lock_guard<std::mutex> lock(m);
      matched = s.current_count;
      cv.notify_all();
    }
    std::mutex m;
    std::condition_variable cv;
    int matched = 0;
  };
  std::string topic;
  dds::DataWriter* writer = nullptr;
  Listener listener;
  std::uint64_t published = 0;
  bool reliable = true;
};

}  // namespace

PlayStats play(bag::Reader& reader, const PlayOptions& o, const std::atomic<bool>* stop) {
  if (!(o.rate > 0.0) && !o.fast) throw std::invalid_argument("play: rate must be > 0");
  if (o.start_s < 0.0) throw std::invalid_argument("play: start must be >= 0");
  std::optional<std::regex> exclude;
  if (!o.exclude.empty()) exclude = std::regex(o.exclude, std::regex::ECMAScript);
  const std::set<std::string> wanted(o.topics.begin(), o.topics.end());

  rt::Participant participant(o.participant_name);
  auto* dp = participant.get();
  const auto channels = reader.channels();
  std::vector<std::unique_ptr<Output>> owned;
  std::map<bag::ChannelId, Output*> route;
  std::set<std::string> registered;
  std::map<std::string, Output*> by_topic;
  uint64_t first_log_ns = std::numeric_limits<uint64_t>::max();
  std::set<std::string> found;
  for (const auto& c : channels) {
    const std::string& topic = c.channel.topic;
    found.insert(topic);
    if (!wanted.empty() && !wanted.count(topic)) continue;
    if (exclude && std::regex_search(topic, *exclude)) continue;
    if (c.message_count > 0) first_log_ns = std::min(first_log_ns, c.first_log_time_ns);
    const auto md = c.channel.metadata;
    const std::string type = md.count("dds_type") ? md.at("dds_type") : c.channel.schema.name;
    if (type.empty())
      throw std::runtime_error("channel " + topic + " has no type name: it cannot be published");
    if (c.channel.message_encoding != "cdr")
      throw std::runtime_error("channel " + topic + " is '" + c.channel.message_encoding +
                               "', not cdr: it cannot be published on DDS");
    const std::string out_topic = o.remap.count(topic) ? o.remap.at(topic) : topic;
    if (by_topic.count(out_topic)) {  // two channels remapped onto one topic: one writer
      route[c.id] = by_topic[out_topic];
      continue;
    }
    owned.push_back(std::make_unique<Output>());
    Output* out = owned.back().get();
    out->topic = out_topic;
    by_topic[out_topic] = out;
    route[c.id] = out;
    if (!registered.count(type)) {
      dds::TypeSupport ts(new RawPubSubType(type, 64u << 20));
      if (ts.register_type(dp) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("cannot register type " + type);
      registered.insert(type);
    }
    auto* t = dp->create_topic(out_topic, type, dds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("cannot create topic " + out_topic + " (" + type + ")");
    dds::DataWriterQos q;
    if (participant.publisher()->get_datawriter_qos_from_profile("sbnav_reliable_writer", q) !=
        ReturnCode_t::RETCODE_OK)
      q = dds::DATAWRITER_QOS_DEFAULT;
    out->reliable = !(md.count("reliability") && md.at("reliability") == "best_effort");
    q.reliability().kind = out->reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = md.count("durability") && md.at("durability") == "transient_local"
                              ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                              : dds::VOLATILE_DURABILITY_QOS;
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    out->writer = participant.publisher()->create_datawriter(t, q, &out->listener);
    if (!out->writer) throw std::runtime_error("cannot create a writer on " + out_topic);
  }
  for (const auto& t : wanted)
    if (!found.count(t)) throw std::runtime_error("topic " + t + " is not in the bag");
  for (const auto& [from, to] : o.remap)
    if (!found.count(from)) throw std::runtime_error("--remap: topic " + from + " is not in the bag");

  PlayStats stats;
  if (o.wait_for_readers > 0) {
    for (auto& [topic, out] : by_topic) {
      std::unique_lock<std::mutex> lock(out->listener.m);
      if (!out->listener.cv.wait_for(lock, o.wait_timeout,
                                     [&] { return out->listener.matched >= o.wait_for_readers; }))
        throw std::runtime_error("play: no reader on " + topic + " within the timeout");
    }
  }
  const auto wall0 = Clock::now();
  const uint64_t skip_before = first_log_ns == std::numeric_limits<uint64_t>::max()
                                   ? 0
                                   : first_log_ns + static_cast<uint64_t>(o.start_s * 1e9);
  RawSample sample;
  bool stopped = false;
  for (;;) {
    const auto loop_wall0 = Clock::now();
    std::optional<uint64_t> t0;
    reader.read([&](const bag::MessageView& m) {
      if (stop && stop->load()) {
        stopped = true;
        return false;
      }
      auto it = route.find(m.channel);
      if (it == route.end()) return true;
      if (m.log_time_ns < skip_before) {
        ++stats.skipped;
        return true;
      }
      if (!t0) t0 = m.log_time_ns;
      if (!o.fast) {
        const auto due = loop_wall0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                          static_cast<double>(m.log_time_ns - *t0) / o.rate));
        const auto now = Clock::now();
        if (due > now) {
          std::this_thread::sleep_until(due);
        } else {
          stats.max_late_s = std::max(stats.max_late_s, std::chrono::duration<double>(now - due).count());
        }
      }
      Output* out = it->second;
      sample.bytes.assign(m.data, m.data + m.size);
      // A reliable writer blocks while a reader's history is full (max_blocking_time, then
      // false): retry, so nothing is dropped, until stopped.
      while (!out->writer->write(&sample)) {
        if (!out->reliable) break;  // best effort: a refused sample is gone, as on the wire
        if (stop && stop->load()) {
          stopped = true;
          return false;
        }
      }
      ++out->published;
      ++stats.published;
      return true;
    });
    if (stopped || !o.loop || (stop && stop->load())) break;
    ++stats.loops;
  }
  if (o.wait_for_acks) {
    for (auto& out : owned) {
      if (out->reliable) out->writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    }
  }
  for (auto& out : owned) stats.per_topic[out->topic] = out->published;
  for (auto& out : owned) participant.publisher()->delete_datawriter(out->writer);
  stats.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return stats;
}

}  // namespace sbnav::recorder
