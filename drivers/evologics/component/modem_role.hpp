#pragma once
/// @file
/// What both modem roles share: the device link, the AT decoder, the packet keys and frame.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "modem_config.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::drivers::evologics {

using SysClock = std::chrono::system_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline std::int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SysClock::now().time_since_epoch())
      .count();
}

inline SysClock::time_point at_ns(std::int64_t ns) {
  return SysClock::time_point(
      std::chrono::duration_cast<SysClock::duration>(std::chrono::nanoseconds(ns)));
}

/// What the component counts itself (the parsers count the rest).
struct RoleCounters {
  std::uint64_t cycles_disconnected = 0;   ///< vehicle: a cycle due while the modem was away
  std::uint64_t replies_wrong_type = 0;    ///< authentic packet that is not a reply (or ping)
  std::uint64_t replies_wrong_sender = 0;  ///< authentic, from another sender id
  std::uint64_t replies_wrong_ping = 0;    ///< authentic reply to another ping
  std::uint64_t reply_position_invalid = 0;
  std::uint64_t ranges_published = 0;
  std::uint64_t failed_published = 0;
  std::uint64_t pings_answered = 0;       ///< beacon
  std::uint64_t replies_no_position = 0;  ///< beacon: no fix around the ping's arrival
  std::uint64_t foreign_messages = 0;     ///< beacon: instant messages from other addresses
  std::uint64_t modem_refusals = 0;       ///< ERROR / BUSY answers
  std::uint64_t gnss_fixes = 0;
  std::uint64_t gnss_rejected = 0;        ///< non-finite, no fix, or not newer than the last
  std::uint64_t estimates_received = 0;   ///< relay blocks in accepted pings
  std::uint64_t estimates_published = 0;  ///< beacon: relay blocks published on nav_relay
  std::uint64_t estimates_sent = 0;       ///< vehicle: pings that carried the estimate
  std::uint64_t relay_nav_received = 0;   ///< vehicle: NavEstimate of relay_estimator
  std::uint64_t relay_nav_older = 0;      ///< vehicle: NavEstimate older than the one held
  std::uint64_t relay_no_estimate = 0;    ///< vehicle: pings sent before any estimate came
  std::uint64_t relay_stale = 0;          ///< vehicle: estimate beyond relay_max_age_s, not sent
  std::uint64_t relay_invalid = 0;        ///< vehicle: uninitialised or unencodable, not sent

  template <typename F>
  void for_each(F&& f) const {
    f("cycles_disconnected", cycles_disconnected);
    f("replies_wrong_type", replies_wrong_type);
    f("replies_wrong_sender", replies_wrong_sender);
    f("replies_wrong_ping", replies_wrong_ping);
    f("reply_position_invalid", reply_position_invalid);
    f("ranges_published", ranges_published);
    f("failed_published", failed_published);
    f("pings_answered", pings_answered);
    f("replies_no_position", replies_no_position);
    f("foreign_messages", foreign_messages);
    f("modem_refusals", modem_refusals);
    f("gnss_fixes", gnss_fixes);
    f("gnss_rejected", gnss_rejected);
    f("estimates_received", estimates_received);
    f("estimates_published", estimates_published);
    f("estimates_sent", estimates_sent);
    f("relay_nav_received", relay_nav_received);
    f("relay_nav_older", relay_nav_older);
    f("relay_no_estimate", relay_no_estimate);
    f("relay_stale", relay_stale);
    f("relay_invalid", relay_invalid);
  }
};

/// One role of the modem driver (vehicle or beacon) on the component's I/O thread. The base
/// holds the modem link and the parsers both roles use; a role adds its timers, readers and
/// writers and handles the modem's events.
class ModemRole {
 public:
  /// Records a failure the component reports (ignored once stopping).
  using ReportFailure = std::function<void(const std::string&)>;

  ModemRole(const ModemConfig& cfg, runtime::dds::Participant& participant, ReportFailure report);
  virtual ~ModemRole() = default;
  ModemRole(const ModemRole&) = delete;
  ModemRole& operator=(const ModemRole&) = delete;

  /// Builds the link, parsers and the role's timers and readers on `io` (not yet running).
  void activate(boost::asio::io_context& io, const std::atomic<bool>& stop_flag);
  /// On the I/O thread: connects and starts the role's timers.
  void start();
  /// On the I/O thread: closes the link and cancels the role's timers; handlers that completed
  /// before the cancels must not re-arm.
  void stop();
  /// Readers go before the I/O thread stops (their callbacks post to it).
  virtual void drop_readers() {}
  /// After the I/O thread ended: the link and the timers go.
  void deactivate();
  /// The writers go (component release).
  virtual void release() {}

  bool activated() const { return decoder_.has_value(); }
  std::map<std::string, std::uint64_t> all_counters() const;
  /// Health state, counters and reason from the link, the parsers and the counters.
  void health(runtime::dds::HealthState& state, std::string& why) const;
  /// Adds the role's writers' published counts to `published` (stats file).
  virtual void add_published(nlohmann::json& published) const = 0;

 protected:
  virtual void on_activate() = 0;
  virtual void on_start() {}
  virtual void on_stop() {}
  virtual void on_deactivate() {}
  virtual void on_event(const evologics::Event& ev) = 0;
  /// Counters of the role's own parsers (cycle.*), and whether they saw faulty cycles.
  virtual void add_counters(std::map<std::string, std::uint64_t>& /*c*/) const {}
  virtual bool faulty() const { return false; }

  void write(const std::string& bytes, std::string_view awaited);

  template <class W, class M>
  bool send(W& writer, const M& m) {
    try {
      writer.write(m, stop_flag_);
      return true;
    } catch (const std::exception& e) {
      report_(std::string("modem: ") + e.what());
      return false;
    }
  }

  const ModemConfig& cfg_;
  runtime::dds::Participant& participant_;
  boost::asio::io_context* io_ = nullptr;
  const std::atomic<bool>* stop_flag_ = nullptr;
  bool stopping_ = false;  // io thread only
  std::unique_ptr<io::DeviceLink> link_;
  std::optional<LocalFrame> frame_;
  std::optional<evologics::Decoder> decoder_;
  std::optional<beacon_packet::Receiver> receiver_;
  std::optional<beacon_packet::Sender> sender_;
  RoleCounters counters_;

 private:
  void on_link(bool up);
  void on_bytes(std::string_view bytes);

  ReportFailure report_;
  std::uint64_t link_ups_ = 0;
};

std::unique_ptr<ModemRole> make_vehicle_role(const ModemConfig& cfg, runtime::dds::Participant& participant,
                                             ModemRole::ReportFailure report);
std::unique_ptr<ModemRole> make_beacon_role(const ModemConfig& cfg, runtime::dds::Participant& participant,
                                            ModemRole::ReportFailure report);

}  // namespace sbnav::drivers::evologics
