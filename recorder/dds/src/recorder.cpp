#include "sbnav/recorder/dds/recorder.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/raw.hpp"

namespace sbnav::recorder::dds {
using Clock = std::chrono::steady_clock;
using runtime::dds::Durability;
using runtime::dds::Reliability;

namespace {

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

nlohmann::json RecorderStats::to_json() const {
  nlohmann::json j;
  j["messages"] = messages;
  j["bytes"] = bytes;
  j["lost"] = lost;
  nlohmann::json topics_json = nlohmann::json::object();
  for (const auto& t : topics) {
    nlohmann::json w = nlohmann::json::array();
    for (const auto& x : t.writers)
      w.push_back({{"guid", x.guid}, {"received", x.received}, {"lost", x.lost},
                   {"first_sequence", x.first_sequence}, {"last_sequence", x.last_sequence}});
    topics_json[t.topic] = {{"type", t.type}, {"reliability", t.reliability},
                            {"durability", t.durability}, {"received", t.received},
                            {"lost", t.lost}, {"bytes", t.bytes}, {"writers", w}};
  }
  j["topics"] = topics_json;
  nlohmann::json r = nlohmann::json::object();
  for (const auto& [topic, why] : refused) r[topic] = why;
  j["refused"] = r;
  if (!storage_error.empty()) j["storage_error"] = storage_error;
  return j;
}

std::optional<std::int64_t> leading_int64(const uint8_t* data, std::size_t size) {
  if (size < 12 || data[0] != 0 || data[1] > 1) return std::nullopt;
  uint8_t b[8];
  std::memcpy(b, data + 4, 8);
  const bool little = data[1] == 1;
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[little ? i : 7 - i]) << (8 * i);
  return static_cast<std::int64_t>(v);
}

const char* to_string(BagClock c) { return c == BagClock::kMission ? "mission" : "utc"; }

BagClock parse_bag_clock(const std::string& s) {
  if (s == "utc") return BagClock::kUtc;
  if (s == "mission") return BagClock::kMission;
  throw std::invalid_argument("clock must be utc or mission, not '" + s + "'");
}

bool mission_stamped(const std::string& type_name) {
  return type_name.rfind("sbnav::msg::", 0) == 0 && type_name != "sbnav::msg::Health" &&
         builtin_schema(type_name).has_value();
}

struct Recorder::Impl {
  struct Writer {
    WriterCount count;
    bool seen = false;
  };
  struct Topic {
    std::string name, type;
    recorder::storage::ChannelId channel = 0;
    bool stamped = false;
    Reliability reliability = Reliability::kReliable;
    Durability durability = Durability::kVolatile;
    std::unique_ptr<runtime::dds::RawReader> reader;
    int matched = 0;
    std::uint64_t received = 0, bytes = 0;
    std::map<runtime::dds::Guid, Writer> writers;
    std::vector<std::uint8_t> sample;  // reused buffer
  };

  Impl(RecorderOptions o, recorder::storage::Writer& s) : opts(std::move(o)), storage(s) {
    if (!opts.schema_for) opts.schema_for = builtin_schema;
    if (!opts.exclude.empty()) exclude = std::regex(opts.exclude, std::regex::ECMAScript);
    wanted.insert(opts.topics.begin(), opts.topics.end());
    participant = std::make_unique<runtime::dds::Participant>(
        opts.participant_name, [this](const runtime::dds::WriterDiscovery& d) { on_writer(d); });
    worker = std::thread([this] { subscribe_loop(); });
  }

  ~Impl() { stop(); }

  // Discovery runs on Fast DDS's threads; creating entities there can deadlock, so the
  // subscriptions are made on the worker thread.
  void on_writer(const runtime::dds::WriterDiscovery& d) {
    if (d.removed) return;
    std::lock_guard<std::mutex> lock(mutex);
    pending.push_back(d);
    cv.notify_all();
  }

  void subscribe_loop() {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      cv.wait(lock, [&] { return stopping || !pending.empty(); });
      if (stopping) return;
      runtime::dds::WriterDiscovery d = std::move(pending.front());
      pending.pop_front();
      lock.unlock();
      try {
        subscribe(d);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> l2(mutex);
        refused[d.topic] = e.what();
      }
      lock.lock();
    }
  }

  void subscribe(const runtime::dds::WriterDiscovery& d) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopping) return;
      auto it = topics.find(d.topic);
      if (it != topics.end()) {
        if (it->second->type != d.type)
          refused[d.topic + " (writer " + runtime::dds::guid_string(d.guid) + ")"] =
              "type " + d.type + " differs from the recorded " + it->second->type;
        else if (it->second->reliability == Reliability::kReliable &&
                 d.reliability != Reliability::kReliable)
          refused[d.topic + " (writer " + runtime::dds::guid_string(d.guid) + ")"] =
              "best-effort writer on a topic recorded reliably: not matched";
        return;
      }
      if (refused.count(d.topic)) return;
      if (!wanted.empty() && !wanted.count(d.topic)) return;  // not asked for: silently ignored
      if (exclude && std::regex_search(d.topic, *exclude)) {
        refused[d.topic] = "excluded";
        return;
      }
      if (d.keyed) {
        refused[d.topic] = "keyed type " + d.type + ": raw recording of keyed topics is not supported";
        return;
      }
    }
    auto t = std::make_unique<Topic>();
    t->name = d.topic;
    t->type = d.type;
    t->reliability = d.reliability;
    t->durability = d.durability == Durability::kVolatile ? Durability::kVolatile
                                                          : Durability::kTransientLocal;
    t->stamped = mission_stamped(d.type);
    recorder::storage::Channel ch;
    ch.topic = d.topic;
    ch.message_encoding = "cdr";
    if (auto s = opts.schema_for(d.type)) {
      ch.schema = *s;
    } else {
      ch.schema.name = d.type;  // schemaless: the type name is kept, the IDL is unknown
    }
    ch.metadata["dds_type"] = d.type;
    ch.metadata["reliability"] = runtime::dds::to_string(t->reliability);
    ch.metadata["durability"] = runtime::dds::to_string(t->durability);
    {
      std::lock_guard<std::mutex> lock(storage_mutex);
      t->channel = storage.add_channel(ch);
    }
    runtime::dds::RawQos q;
    q.reliability = t->reliability;
    q.durability = t->durability;
    Topic* raw = t.get();
    {
      std::lock_guard<std::mutex> lock(mutex);
      topics[d.topic] = std::move(t);
      order.push_back(raw);
    }
    auto reader = std::make_unique<runtime::dds::RawReader>(
        *participant, d.topic, d.type, q, [this, raw](runtime::dds::RawReader& r) { take(*raw, r); },
        [this, raw](int matched) {
          std::lock_guard<std::mutex> lock(mutex);
          raw->matched = matched;
          cv.notify_all();
        });
    std::lock_guard<std::mutex> lock(storage_mutex);  // take() may already run on it
    raw->reader = std::move(reader);
  }

  void take(Topic& t, runtime::dds::RawReader& r) {
    std::lock_guard<std::mutex> lock(storage_mutex);
    runtime::dds::RawSampleInfo info;
    while (r.take(t.sample, info)) {
      const auto& bytes = t.sample;
      const auto& guid = info.writer;
      const std::int64_t seq = info.sequence;
      std::uint64_t lost_now = 0;
      {
        std::lock_guard<std::mutex> l2(mutex);
        Writer& w = t.writers[guid];
        if (!w.seen) {
          w.seen = true;
          w.count.guid = runtime::dds::guid_string(guid);
          w.count.first_sequence = seq;
          // A volatile reader that matched late misses the writer's earlier samples by design;
          // sbnav's writers wait for their readers, so the first sequence is 1 when nothing
          // was missed.
          if (seq > 1) lost_now = static_cast<std::uint64_t>(seq - 1);
        } else if (seq > w.count.last_sequence + 1) {
          lost_now = static_cast<std::uint64_t>(seq - w.count.last_sequence - 1);
        }
        w.count.lost += lost_now;
        w.count.last_sequence = std::max(w.count.last_sequence, seq);
        ++w.count.received;
        ++t.received;
        t.bytes += bytes.size();
        last_sample = Clock::now();
      }
      if (!failure.empty()) continue;  // counted above, but the storage is gone
      recorder::storage::MessageView m;
      m.channel = t.channel;
      m.sequence = static_cast<uint32_t>(seq);
      m.log_time_ns = wall_ns();
      m.publish_time_ns = info.source_time_ns;
      m.data = bytes.data();
      m.size = bytes.size();
      try {
        std::optional<std::int64_t> stamp;
        if (t.stamped) stamp = leading_int64(bytes.data(), bytes.size());
        if (stamp) {
          // The mission clock is the latest stamp seen: worlds simulated in parallel run at
          // different mission times, and the leading one drives the chunks.
          mission_clock_ns = std::max(mission_clock_ns.value_or(*stamp), *stamp);
          if (opts.chunk_mission_ns > 0) {
            if (!chunk_start_ns) {
              chunk_start_ns = mission_clock_ns;
            } else if (*mission_clock_ns >= *chunk_start_ns + opts.chunk_mission_ns) {
              storage.flush();
              chunk_start_ns = mission_clock_ns;
            }
          }
        }
        if (opts.clock == BagClock::kMission) {
          // The message's own mission stamp; without one (Health, foreign types) the mission
          // clock as far as it has come. Before 0 (never in sbnav's missions): 0.
          const std::int64_t mission = stamp ? *stamp : mission_clock_ns.value_or(0);
          m.log_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(mission, 0));
        }
        storage.write(m);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> l2(mutex);
        failure = e.what();
        cv.notify_all();
      }
    }
  }

  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopped) return;
      stopped = true;
      stopping = true;
      cv.notify_all();
    }
    if (worker.joinable()) worker.join();
    for (Topic* t : order) {
      if (!t->reader) continue;
      t->reader->stop_listening();
      take(*t, *t->reader);  // what arrived after the last callback
    }
    for (Topic* t : order) t->reader.reset();
    participant.reset();
  }

  RecorderOptions opts;
  recorder::storage::Writer& storage;
  std::optional<std::regex> exclude;
  std::set<std::string> wanted;
  std::unique_ptr<runtime::dds::Participant> participant;

  mutable std::mutex mutex;  // topics, counters, pending, refused
  mutable std::condition_variable cv;
  std::mutex storage_mutex;  // storage writes and chunk clock
  std::deque<runtime::dds::WriterDiscovery> pending;
  std::map<std::string, std::unique_ptr<Topic>> topics;
  std::vector<Topic*> order;
  std::map<std::string, std::string> refused;
  std::optional<std::int64_t> chunk_start_ns, mission_clock_ns;
  std::string failure;
  Clock::time_point last_sample = Clock::now();
  bool stopping = false, stopped = false;
  std::thread worker;
};

Recorder::Recorder(RecorderOptions options, recorder::storage::Writer& storage)
    : impl_(std::make_unique<Impl>(std::move(options), storage)) {}

Recorder::~Recorder() { impl_->stop(); }

void Recorder::stop() { impl_->stop(); }

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  RecorderStats s;
  for (const auto* t : impl_->order) {
    TopicCount c;
    c.topic = t->name;
    c.type = t->type;
    c.reliability = runtime::dds::to_string(t->reliability);
    c.durability = runtime::dds::to_string(t->durability);
    c.received = t->received;
    c.bytes = t->bytes;
    for (const auto& [g, w] : t->writers) {
      c.writers.push_back(w.count);
      c.lost += w.count.lost;
    }
    s.messages += c.received;
    s.bytes += c.bytes;
    s.lost += c.lost;
    s.topics.push_back(std::move(c));
  }
  std::sort(s.topics.begin(), s.topics.end(),
            [](const TopicCount& a, const TopicCount& b) { return a.topic < b.topic; });
  for (const auto& r : impl_->refused) s.refused.push_back(r);
  s.storage_error = impl_->failure;
  return s;
}

bool Recorder::wait_for_topics(std::size_t n, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->cv.wait_for(lock, timeout, [&] {
    std::size_t ready = 0;
    for (const auto* t : impl_->order) ready += t->matched > 0 ? 1 : 0;
    return ready >= n;
  });
}

bool Recorder::wait_quiet(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    Clock::time_point last;
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      last = impl_->last_sample;
    }
    const auto now = Clock::now();
    if (now - last >= quiet) return true;
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<Clock::duration>(quiet - (now - last), deadline - now));
  }
}

std::string Recorder::failure() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->failure;
}

}  // namespace sbnav::recorder::dds
