#include "sbnav/recorder/dds/player.hpp"

#include <algorithm>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>
#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/upgrade.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/raw.hpp"

namespace sbnav::recorder::dds {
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
  std::string topic;
  std::unique_ptr<runtime::dds::RawWriter> writer;
  std::uint64_t published = 0;
  bool reliable = true;
};

/// The upgrade of a channel whose bag schema is an older version of one of sbnav's types
/// (upgrade.hpp): null when the payloads can go out as recorded (the same type, a type that is
/// not sbnav's, or a schema that is not an older version of ours: a newer sbnav's appended
/// members are ignored by our readers, so its payloads are passed on, with a warning).
std::unique_ptr<recorder::schema::PayloadUpgrade> upgrade_for(const recorder::storage::Channel& c,
                                                             const std::string& type) {
  if (c.schema.encoding != "omgidl" || c.schema.data.empty()) return nullptr;
  const std::string* current = recorder::schema::find_builtin_idl(type);
  if (!current || *current == c.schema.data) return nullptr;
  try {
    auto u = std::make_unique<recorder::schema::PayloadUpgrade>(c.schema.data, *current, type);
    if (u->change() == recorder::schema::SchemaChange::same) return nullptr;
    spdlog::info("play: {} was recorded with an older {}: its payloads get the appended members (zero)",
                 c.topic, type);
    return u;
  } catch (const recorder::schema::SchemaError& e) {
    spdlog::warn("play: {}: the bag's schema of {} is not an older version of this sbnav's ({}); "
                 "its payloads are published as recorded", c.topic, type, e.what());
    return nullptr;
  }
}

}  // namespace

PlayStats play(recorder::storage::Reader& reader, const PlayOptions& o, const std::atomic<bool>* stop) {
  if (!(o.rate > 0.0) && !o.fast) throw std::invalid_argument("play: rate must be > 0");
  if (o.start_s < 0.0) throw std::invalid_argument("play: start must be >= 0");
  std::optional<std::regex> exclude;
  if (!o.exclude.empty()) exclude = std::regex(o.exclude, std::regex::ECMAScript);
  const std::set<std::string> wanted(o.topics.begin(), o.topics.end());

  runtime::dds::Participant participant(o.participant_name);
  const auto channels = reader.channels();
  std::vector<std::unique_ptr<Output>> owned;
  std::map<recorder::storage::ChannelId, Output*> route;
  std::map<recorder::storage::ChannelId, std::unique_ptr<recorder::schema::PayloadUpgrade>> upgrades;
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
    if (auto u = upgrade_for(c.channel, type)) upgrades[c.id] = std::move(u);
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
    out->reliable = !(md.count("reliability") && md.at("reliability") == "best_effort");
    runtime::dds::RawQos q;
    q.reliability = out->reliable ? runtime::dds::Reliability::kReliable : runtime::dds::Reliability::kBestEffort;
    // sbnav's latched types go out transient-local even from a bag that recorded them volatile
    // (older sbnav): their readers ask for the history (transient-local), which a volatile
    // writer cannot match, and a transient-local writer matches volatile readers too.
    const bool latched = type == "sbnav::msg::SoundSpeedProfile" || type == "sbnav::msg::Health";
    q.durability = latched || (md.count("durability") && md.at("durability") == "transient_local")
                       ? runtime::dds::Durability::kTransientLocal
                       : runtime::dds::Durability::kVolatile;
    // A transient-local KEEP_ALL writer keeps every sample for late joiners and blocks once
    // its history is full (Fast DDS 2.9): such channels (Health) replay with a bounded history.
    if (q.durability == runtime::dds::Durability::kTransientLocal)
      q.profile = "sbnav_transient_local_writer";
    q.max_sample_bytes = 64u << 20;
    try {
      out->writer = std::make_unique<runtime::dds::RawWriter>(participant, out_topic, type, q);
    } catch (const runtime::dds::DdsError& e) {
      throw std::runtime_error(std::string(e.what()) + " (" + type + ")");
    }
  }
  for (const auto& t : wanted)
    if (!found.count(t)) throw std::runtime_error("topic " + t + " is not in the bag");
  for (const auto& [from, to] : o.remap)
    if (!found.count(from)) throw std::runtime_error("--remap: topic " + from + " is not in the bag");

  PlayStats stats;
  if (o.wait_for_readers > 0) {
    for (auto& [topic, out] : by_topic) {
      if (!out->writer->wait_for_readers(o.wait_for_readers, o.wait_timeout))
        throw std::runtime_error("play: no reader on " + topic + " within the timeout");
    }
  }
  const auto wall0 = Clock::now();
  const uint64_t skip_before = first_log_ns == std::numeric_limits<uint64_t>::max()
                                   ? 0
                                   : first_log_ns + static_cast<uint64_t>(o.start_s * 1e9);
  bool stopped = false;
  for (;;) {
    const auto loop_wall0 = Clock::now();
    std::optional<uint64_t> t0;
    reader.read([&](const recorder::storage::MessageView& m) {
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
      if (auto u = upgrades.find(m.channel); u != upgrades.end()) {
        try {
          out->writer->buffer() = (*u->second)(m.data, m.size);
        } catch (const recorder::schema::SchemaError& e) {
          // The bag's own schema does not decode it: a damaged message, counted, not sent.
          ++stats.undecodable;
          if (stats.undecodable == 1) spdlog::warn("play: {}: a message does not decode with its schema: {}", out->topic, e.what());
          return true;
        }
        ++stats.upgraded;
      } else {
        out->writer->buffer().assign(m.data, m.data + m.size);
      }
      // A reliable writer blocks while a reader's history is full (max_blocking_time, then
      // false): retry, so nothing is dropped, until stopped.
      while (!out->writer->write()) {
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
      if (out->reliable) out->writer->wait_for_acknowledgments(std::chrono::seconds(10));
    }
  }
  for (auto& out : owned) stats.per_topic[out->topic] = out->published;
  for (auto& out : owned) out->writer.reset();
  stats.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return stats;
}

}  // namespace sbnav::recorder::dds
