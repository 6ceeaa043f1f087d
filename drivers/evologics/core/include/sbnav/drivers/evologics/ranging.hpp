#pragma once
/// @file
/// The vehicle (AUV) role's ranging cycle as pure logic, driven by decoded modem events and a
/// clock value, without threads or I/O:
///
///   start()      -> AT*SENDIM,<len>,<beacon>,ack,<ping>   (the caller writes it)
///   DELIVEREDIM  -> AT?T                                  (returned by on_event())
///   AT?T answer  -> range = c * t
///   RECVIM from the beacon, accepted by the reply filter  -> the cycle is measured
///
/// FAILEDIM, an ERROR/BUSY answer, an implausible time, or a deadline passing (on_time())
/// end the cycle as failed, with its reason; a failed cycle never carries a made-up range.
///
/// One-way or two-way: the modem measures the round trip of the instant message and its
/// acoustic acknowledgement and reports, in AT?T, the one-way propagation time (the USBLLONG
/// sample of drivers-usbl_evologics, 9377 us at 1500 m/s = 14.07 m for |x, y, z| = 14.06 m,
/// confirms it). So range = c * t, not c * t / 2, and the cycle reports `two_way` false.
/// The range is stamped at transmit + t, the instant the ping reached the beacon, which is
/// also the instant the beacon's reply describes its own position at.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/drivers/evologics/decoder.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"

namespace sbnav::drivers::evologics {

struct RangingConfig {
  int beacon_address = 1;
  double sound_speed_mps = 1500.0;
  std::int64_t cycle_timeout_ns = 10'000'000'000;  ///< from the ping to the beacon's reply
  std::int64_t query_timeout_ns = 2'000'000'000;   ///< from AT?T to its answer
  double max_range_m = 10'000.0;                   ///< longer ranges are implausible
  CommandFraming framing;
};

enum class CycleOutcome : std::uint8_t {
  kMeasured,
  kSendRejected,        ///< AT*SENDIM answered ERROR or BUSY
  kFailedIm,            ///< FAILEDIM: the beacon did not acknowledge the ping
  kDeliveryTimeout,     ///< neither DELIVEREDIM nor FAILEDIM before the cycle deadline
  kQueryRejected,       ///< AT?T answered ERROR or BUSY
  kQueryTimeout,        ///< no answer to AT?T
  kBadPropagationTime,  ///< zero, or a range above max_range_m
  kNoReply,             ///< range measured, but no accepted reply from the beacon
  kOverrun,             ///< the next cycle started before this one ended
};

const char* to_string(CycleOutcome outcome);

struct CycleResult {
  std::uint32_t cycle = 0;  ///< 0, 1, 2, ... in start() order
  CycleOutcome outcome = CycleOutcome::kMeasured;
  std::int64_t transmit_ns = 0;    ///< start(): the ping command handed out
  std::int64_t delivered_ns = -1;  ///< DELIVEREDIM received; -1 if not
  std::int64_t stamp_ns = -1;      ///< transmit_ns + travel time; -1 if no time
  std::int64_t reply_ns = -1;      ///< the beacon's accepted reply received; -1 if none
  double travel_time_s = std::numeric_limits<double>::quiet_NaN();  ///< one-way
  double range_m = std::numeric_limits<double>::quiet_NaN();        ///< set with travel_time_s
  std::array<char, kMaxImBytes> reply{};
  std::size_t reply_size = 0;

  bool measured() const { return outcome == CycleOutcome::kMeasured; }
  std::string_view reply_data() const { return {reply.data(), reply_size}; }
};

struct RangingCounters {
  std::uint64_t cycles = 0;
  std::uint64_t measured = 0;
  std::uint64_t send_rejected = 0;
  std::uint64_t failed_im = 0;
  std::uint64_t delivery_timeouts = 0;
  std::uint64_t query_rejected = 0;
  std::uint64_t query_timeouts = 0;
  std::uint64_t bad_propagation_time = 0;
  std::uint64_t no_reply = 0;
  std::uint64_t overruns = 0;
  std::uint64_t replies_rejected = 0;   ///< beacon messages the reply filter refused
  std::uint64_t foreign_messages = 0;   ///< messages from others, or outside a cycle
  std::uint64_t unexpected_events = 0;  ///< DELIVEREDIM/FAILEDIM/time not belonging to a cycle

  std::uint64_t faulty() const { return cycles - measured; }

  template <typename F>
  void for_each(F&& f) const {
    f("cycles", cycles);
    f("measured", measured);
    f("send_rejected", send_rejected);
    f("failed_im", failed_im);
    f("delivery_timeouts", delivery_timeouts);
    f("query_rejected", query_rejected);
    f("query_timeouts", query_timeouts);
    f("bad_propagation_time", bad_propagation_time);
    f("no_reply", no_reply);
    f("overruns", overruns);
    f("replies_rejected", replies_rejected);
    f("foreign_messages", foreign_messages);
    f("unexpected_events", unexpected_events);
  }
};

class RangingCycle {
 public:
  /// Decides whether an instant message from the beacon is the reply to the current ping
  /// (e.g. a beacon packet with a good MAC answering this ping's sequence). Without a filter
  /// every message from the beacon is.
  using ReplyFilter = std::function<bool(std::string_view data)>;

  explicit RangingCycle(RangingConfig cfg, ReplyFilter accept_reply = nullptr);

  /// Begins a cycle at now_ns with `ping` as the message data (at most 64 bytes, else
  /// std::invalid_argument); returns the AT*SENDIM command to write. A cycle still running
  /// ends as kOverrun.
  std::string start(std::int64_t now_ns, std::string_view ping);

  /// One decoded modem event at now_ns; returns the bytes to write now (AT?T) or "".
  std::string on_event(const Event& ev, std::int64_t now_ns);

  /// Ends the running cycle if its deadline is past.
  void on_time(std::int64_t now_ns);

  /// Cycles ended since the last call, in order.
  std::vector<CycleResult> take_results();

  bool busy() const { return state_ != State::kIdle; }
  /// When on_time() must run next: the current deadline, or INT64_MAX when idle.
  std::int64_t deadline_ns() const;
  /// Command mode: the command whose bare answer is awaited ("AT*SENDIM", "AT?T"), to pass to
  /// Decoder::expect_reply() after writing; empty when none.
  std::string_view awaited_reply() const;

  const RangingCounters& counters() const { return counters_; }
  const RangingConfig& config() const { return cfg_; }

 private:
  enum class State { kIdle, kAwaitDelivery, kAwaitTime, kAwaitReply };
  void end(CycleOutcome outcome);
  bool answers(const Event& ev, std::string_view command) const;

  RangingConfig cfg_;
  ReplyFilter accept_reply_;
  State state_ = State::kIdle;
  CycleResult cur_;
  std::uint32_t next_cycle_ = 0;
  std::int64_t cycle_deadline_ns_ = 0;
  std::int64_t query_deadline_ns_ = 0;
  std::vector<CycleResult> done_;
  RangingCounters counters_;
};

}  // namespace sbnav::drivers::evologics
