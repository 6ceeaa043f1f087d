#include "bridge_component.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include "live_page.hpp"
#include "sbnav/bridge/derived.hpp"
#include "sbnav/common/version.hpp"
#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"
#include "sbnav/runtime/dds/raw.hpp"
#include "server.hpp"

namespace sbnav::bridge {
namespace {
using runtime::dds::Durability;
using runtime::dds::Reliability;

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

class BridgeComponent : public runtime::dds::Component {
 public:
  BridgeComponent() : Component("bridge") {}

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 protected:
  void on_configure(runtime::dds::Params& p) override {
    opts_.bind = p.string("bind", "0.0.0.0", "address to listen on (0.0.0.0: every interface; 127.0.0.1: this host only)");
    opts_.port = static_cast<std::uint16_t>(p.integer("port", 8765, 0, 65535, "TCP port of the WebSocket server (0: any free port)"));
    opts_.max_clients = static_cast<int>(p.integer("max_clients", 16, 1, 1024, "clients served at once; more are refused (HTTP 503)"));
    opts_.queue.max_messages = static_cast<std::size_t>(
        p.integer("client_queue_messages", 20000, 1, 10'000'000, "messages queued per client; when full the oldest is dropped and counted"));
    opts_.queue.max_bytes = static_cast<std::size_t>(
        1048576.0 * p.number("client_queue_mib", 64.0, "MiB", 0.01, 4096.0, "bytes queued per client, as above"));
    opts_.max_request_bytes = static_cast<std::size_t>(
        p.integer("max_request_bytes", 65536, 256, 1 << 26, "largest frame a client may send; larger closes the connection (1009)"));
    const std::string topics = p.string("topics", ".*", "ECMAScript regex: DDS topics served are those it matches whole");
    try {
      whitelist_ = std::regex(topics, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw runtime::dds::ParamError("topics: not a regex: " + std::string(e.what()));
    }
    wait_clients_ = static_cast<int>(p.integer(
        "wait_clients", 0, 0, 1024,
        "a topic's DDS reader is made only once this many clients subscribed to it (0: at discovery); its "
        "writers, which wait for their readers, then wait for the clients: nothing is missed"));
    derived_ = p.boolean("derived", true, "serve the derived Foxglove channels (LocationFix, SceneUpdate, Log)");
    Geodetic datum;
    datum.lat_deg = p.number("datum_lat_deg", 43.0, "deg", -90.0, 90.0, "mission datum (local NED origin): latitude");
    datum.lon_deg = p.number("datum_lon_deg", 131.9, "deg", -180.0, 180.0, "mission datum: longitude");
    datum.height_m = p.number("datum_alt_m", 0.0, "m", -1000.0, 10000.0, "mission datum: height above the ellipsoid");
    deriver_ = std::make_unique<Deriver>(datum);
    health_readers_ = static_cast<int>(p.integer("health_readers", 0, 0, 64, "readers (recorders) the Health topic must have before the first Health, for up to match_timeout_s"));
    match_timeout_ms_ = static_cast<int>(1000.0 * p.number("match_timeout_s", 10.0, "s", 0.1, 3600.0, "longest wait for those readers"));
    health_period_ms_ = static_cast<int>(1000.0 * p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period"));
    stats_file_ = p.string("stats_file", "", "where the counters go at release (JSON; empty: none)");
    const bool page = p.boolean("page", true, "serve the live map page at http://HOST:PORT/");
    opts_.name = p.string("name", "sbnav bridge", "server name shown by the client");
    opts_.metadata = {{"sbnav_version", sbnav::version::full()},
                      {"datum", std::to_string(datum.lat_deg) + "," + std::to_string(datum.lon_deg)}};
    if (page) opts_.pages["/"] = {"text/html; charset=utf-8", live_page_html()};
    health_participant_ = std::make_unique<runtime::dds::Participant>("bridge_health");
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*health_participant_, "bridge");
  }

  void on_activate() override {
    stop_ = false;
    // Listening here, not in configure: `--check` validates a file on a host where the bridge
    // runs, and a taken port is a failure of the run (exit 1), with the reason.
    server_ = std::make_unique<Server>(opts_);
    server_->start([this] {
      std::lock_guard<std::mutex> lock(mutex_);
      cv_.notify_all();  // gated topics: subscriptions changed
    });
    spdlog::info("bridge: listening on {}:{} (ws://, subprotocol {}), {} client(s) at most", opts_.bind, server_->port(),
                 kSubprotocol, opts_.max_clients);
    participant_ = std::make_unique<runtime::dds::Participant>(
        "sbnav_bridge", [this](const runtime::dds::WriterDiscovery& d) { on_writer(d); });
    worker_ = std::thread([this] { work(); });
    health_thread_ = std::thread([this] { health_loop(); });
  }

  void on_deactivate() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      cv_.notify_all();
    }
    if (worker_.joinable()) worker_.join();
    if (health_thread_.joinable()) health_thread_.join();
    // The last Health first, while the recorder and this bridge's own reader still take it.
    publish_health();
    if (health_) health_->wait_for_acknowledgments(std::chrono::seconds(2));
    for (auto& [name, t] : topics_) {
      if (!t->reader) continue;
      t->reader->stop_listening();
      take(*t, *t->reader);  // what arrived after the last callback
    }
    server_->stop(5000);  // the clients get what is queued
    for (auto& [name, t] : topics_) t->reader.reset();
    participant_.reset();
    write_stats();
  }

  void on_release() override {
    topics_.clear();
    participant_.reset();
    server_.reset();
    health_.reset();
    health_participant_.reset();
  }

 private:
  struct Topic {
    std::string name, type;
    Reliability reliability = Reliability::kReliable;
    Durability durability = Durability::kVolatile;
    ChannelId channel = 0;
    bool advertised = false;
    std::set<runtime::dds::Guid> writers;
    std::unique_ptr<runtime::dds::RawReader> reader;
    std::optional<recorder::schema::MessageDecoder> decoder;
    std::vector<std::uint8_t> sample;
    // Guarded by the take mutex:
    std::uint64_t received = 0, undecodable = 0, lost = 0;
    std::map<runtime::dds::Guid, std::int64_t> last_sequence;
  };

  // Fast DDS's discovery thread: handed to the worker (creating entities here can deadlock).
  void on_writer(const runtime::dds::WriterDiscovery& d) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(d);
    cv_.notify_all();
  }

  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      cv_.wait_for(lock, std::chrono::milliseconds(200));
      if (stop_) return;
      std::deque<runtime::dds::WriterDiscovery> events;
      events.swap(pending_);
      lock.unlock();
      try {
        for (const auto& d : events) discovered(d);
        open_readers();
      } catch (const std::exception& e) {
        spdlog::error("bridge: {}", e.what());
        std::lock_guard<std::mutex> l2(mutex_);
        failure_ = e.what();
      }
      lock.lock();
    }
  }

  void discovered(const runtime::dds::WriterDiscovery& d) {
    if (!std::regex_match(d.topic, whitelist_)) return;
    auto it = topics_.find(d.topic);
    if (d.removed) {
      if (it == topics_.end()) return;
      it->second->writers.erase(d.guid);
      if (it->second->writers.empty() && it->second->advertised) {
        // Every writer left: the channel goes, and comes back with the same id if one returns.
        server_->unadvertise(d.topic);
        it->second->advertised = false;
        spdlog::info("bridge: {} has no writer left: unadvertised", d.topic);
      }
      return;
    }
    if (it == topics_.end()) {
      if (d.keyed) {
        if (refused_.insert(d.topic).second)
          server_->broadcast_status(StatusLevel::kWarning, d.topic + ": keyed type " + d.type + " cannot be bridged");
        return;
      }
      auto t = std::make_unique<Topic>();
      t->name = d.topic;
      t->type = d.type;
      t->reliability = d.reliability;
      t->durability = d.durability == Durability::kVolatile ? Durability::kVolatile : Durability::kTransientLocal;
      const std::string* idl = recorder::schema::find_builtin_idl(d.type);
      if (derived_ && idl && feeds_derived(d.type)) t->decoder.emplace(*idl, d.type);
      Channel c{0, d.topic, "cdr", d.type, idl ? *idl : std::string(), "omgidl"};
      t->channel = server_->advertise(c);
      t->advertised = true;
      if (!idl) server_->broadcast_status(StatusLevel::kWarning, d.topic + ": type " + d.type + " has no IDL schema here");
      std::lock_guard<std::mutex> lock(take_mutex_);  // publish_health() reads the table
      it = topics_.emplace(d.topic, std::move(t)).first;
      spdlog::info("bridge: advertised {} ({}) as channel {}", d.topic, d.type, it->second->channel);
    } else if (it->second->type != d.type) {
      server_->broadcast_status(StatusLevel::kWarning, d.topic + ": writer of type " + d.type + " ignored (the topic is " +
                                                           it->second->type + ")");
      return;
    }
    Topic& t = *it->second;
    if (!t.advertised) {
      const std::string* idl = recorder::schema::find_builtin_idl(d.type);
      t.channel = server_->advertise({0, d.topic, "cdr", d.type, idl ? *idl : std::string(), "omgidl"});
      t.advertised = true;
    }
    t.writers.insert(d.guid);
  }

  // Readers are made at discovery, or (wait_clients) once enough clients subscribed.
  void open_readers() {
    for (auto& [name, tp] : topics_) {
      Topic& t = *tp;
      if (t.reader || !t.advertised) continue;
      if (wait_clients_ > 0 && server_->subscribers(t.channel) < wait_clients_) continue;
      runtime::dds::RawQos q;
      q.reliability = t.reliability;
      q.durability = t.durability;
      Topic* raw = &t;
      auto reader = std::make_unique<runtime::dds::RawReader>(
          *participant_, t.name, t.type, q, [this, raw](runtime::dds::RawReader& r) { take(*raw, r); });
      std::lock_guard<std::mutex> lock(take_mutex_);  // take() may already run on it
      t.reader = std::move(reader);
    }
  }

  // Fast DDS's listener thread: copy, hand to the server's queues, derive. Never waits on a client.
  void take(Topic& t, runtime::dds::RawReader& r) {
    std::lock_guard<std::mutex> lock(take_mutex_);
    runtime::dds::RawSampleInfo info;
    while (r.take(t.sample, info)) {
      const std::uint64_t now = wall_ns();
      ++t.received;
      auto& last = t.last_sequence[info.writer];
      if (last > 0 && info.sequence > last + 1) t.lost += static_cast<std::uint64_t>(info.sequence - last - 1);
      last = std::max(last, info.sequence);
      if (server_->wanted(t.channel)) server_->publish(t.channel, now, std::make_shared<const std::vector<std::uint8_t>>(t.sample));
      if (!t.decoder) continue;
      nlohmann::json m;
      try {
        m = t.decoder->decode(t.sample.data(), t.sample.size());
      } catch (const std::exception& e) {
        if (t.undecodable++ == 0) spdlog::warn("bridge: {}: cannot decode: {}", t.name, e.what());
        continue;
      }
      for (auto& dm : deriver_->on_message(t.name, t.type, m)) publish_derived(dm, now);
    }
  }

  void publish_derived(const DerivedMessage& dm, std::uint64_t now) {
    auto it = derived_channels_.find(dm.topic);
    if (it == derived_channels_.end()) {
      const auto schema = derived_schema(dm.schema_name);
      const ChannelId id = server_->advertise({0, dm.topic, "json", dm.schema_name, schema.value_or(""), "jsonschema"});
      it = derived_channels_.emplace(dm.topic, id).first;
      spdlog::info("bridge: derived channel {} ({}) as channel {}", dm.topic, dm.schema_name, id);
    }
    ++derived_published_;
    if (!server_->wanted(it->second)) return;
    const std::string text = dm.message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    server_->publish(it->second, now, std::make_shared<const std::vector<std::uint8_t>>(text.begin(), text.end()));
  }

  void health_loop() {
    // A recorder records every Health from the first: wait (briefly) until it has matched.
    // In short waits, so that a stop during it is not held up.
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(match_timeout_ms_);
    while (health_readers_ > 0 && !health_->wait_for_readers(health_readers_, std::chrono::milliseconds(100)) &&
           std::chrono::steady_clock::now() < until) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      lock.unlock();
      publish_health();
      lock.lock();
      cv_.wait_for(lock, std::chrono::milliseconds(health_period_ms_), [&] { return stop_; });
    }
  }

  void publish_health() {
    if (!health_ || !server_) return;
    const ServerStats s = server_->stats();
    std::uint64_t received = 0, lost = 0, undecodable = 0, topics = 0, derived_rejected = 0;
    {
      std::lock_guard<std::mutex> lock(take_mutex_);
      topics = topics_.size();
      derived_rejected = deriver_->rejected();
      for (const auto& [n, t] : topics_) {
        received += t->received;
        lost += t->lost;
        undecodable += t->undecodable;
      }
    }
    std::map<std::string, std::uint64_t> c{{"clients", s.clients.size()}, {"clients_total", s.clients_total},
                                           {"refused", s.refused}, {"received", received}, {"dds_lost", lost},
                                           {"sent", s.sent}, {"dropped", s.dropped},
                                           {"requests_rejected", s.requests_rejected}, {"undecodable", undecodable},
                                           {"topics", topics}, {"derived_rejected", derived_rejected}};
    const std::string f = failure();
    if (s.dropped > dropped_logged_) {
      spdlog::warn("bridge: {} message(s) dropped for slow clients ({} in all)", s.dropped - dropped_logged_, s.dropped);
      dropped_logged_ = s.dropped;
    }
    try {
      health_->publish(!f.empty() ? runtime::dds::HealthState::kError
                       : s.dropped > 0 || lost > 0 ? runtime::dds::HealthState::kDegraded
                                                   : runtime::dds::HealthState::kNormal,
                       c, !f.empty() ? f : s.dropped > 0 ? "slow clients: " + std::to_string(s.dropped) + " dropped" : "");
    } catch (const std::exception&) {
      // best effort, as the recorder's
    }
  }

  void write_stats() {
    if (stats_file_.empty()) return;
    const ServerStats s = server_->stats();
    nlohmann::json j;
    j["component"] = "bridge";
    // The launcher's loss accounting sums "received" over processes: the bridge's own counts go
    // under "bridge", so that a late-joining bridge never hides another reader's loss.
    j["published"] = nlohmann::json::object();
    j["received"] = nlohmann::json::object();
    nlohmann::json topics = nlohmann::json::object();
    std::uint64_t lost = 0;
    {
      std::lock_guard<std::mutex> lock(take_mutex_);
      for (const auto& [n, t] : topics_) {
        topics[n] = {{"type", t->type}, {"received", t->received}, {"lost", t->lost}, {"undecodable", t->undecodable},
                     {"channel", t->channel}};
        lost += t->lost;
      }
    }
    nlohmann::json derived = nlohmann::json::object();
    for (const auto& [n, id] : derived_channels_) derived[n] = id;
    j["bridge"] = {{"port", server_->port()}, {"topics", topics}, {"derived_channels", derived},
                   {"derived_messages", derived_published_}, {"dds_lost", lost}, {"clients_total", s.clients_total},
                   {"refused", s.refused}, {"sent", s.sent}, {"dropped", s.dropped},
                   {"requests_rejected", s.requests_rejected}, {"closed_by_error", s.closed_by_error}};
    std::ofstream(stats_file_) << j.dump(2) << "\n";
  }

  ServerOptions opts_;
  std::regex whitelist_;
  int wait_clients_ = 0;
  bool derived_ = true;
  int health_period_ms_ = 1000, health_readers_ = 0, match_timeout_ms_ = 10000;
  std::string stats_file_;
  std::unique_ptr<Deriver> deriver_;  // used under take_mutex_
  std::unique_ptr<Server> server_;
  std::unique_ptr<runtime::dds::Participant> participant_, health_participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::map<std::string, std::unique_ptr<Topic>> topics_;  // the worker's; counters under take_mutex_
  std::set<std::string> refused_;
  std::map<std::string, ChannelId> derived_channels_;  // under take_mutex_
  std::uint64_t derived_published_ = 0, dropped_logged_ = 0;
  std::mutex take_mutex_;
  mutable std::mutex mutex_;  // pending_, stop_, failure_
  std::condition_variable cv_;
  std::deque<runtime::dds::WriterDiscovery> pending_;
  bool stop_ = false;
  std::string failure_;
  std::thread worker_, health_thread_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_bridge_component() { return std::make_unique<BridgeComponent>(); }

}  // namespace sbnav::bridge
