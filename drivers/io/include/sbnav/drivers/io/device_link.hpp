#pragma once
/// @file
/// A byte link to a device, TCP client or serial port (Boost.Asio), that reconnects by itself:
/// when the device vanishes (connection refused, reset, closed, serial port gone) it retries
/// with exponential back-off, from `backoff_initial_s` doubling up to `backoff_max_s`; the
/// back-off restarts from the initial value once a connection has lived for
/// `stable_after_s`. Every method runs on the io_context's thread (no locking inside):
/// callbacks too. Writes while disconnected are refused and counted, never queued for a
/// device that may come back with another state. A serial device is locked (flock) while
/// open: a second link on it fails to connect ("in use") instead of sharing its bytes.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace sbnav::drivers::io {

struct LinkConfig {
  std::string host;    ///< TCP: host name or address
  int port = 0;        ///< TCP: port
  std::string device;  ///< serial: device path (used instead of host/port when not empty)
  unsigned baud = 115200;
  double backoff_initial_s = 0.5;
  double backoff_max_s = 10.0;
  double connect_timeout_s = 5.0;
  double stable_after_s = 2.0;
  /// TCP: a connection whose sent bytes stay unacknowledged this long (TCP_USER_TIMEOUT), or
  /// that stays silent and does not answer keepalive probes (idle half of it, then 3 probes),
  /// is dropped as dead and reconnected. A cut cable or a vanished host otherwise goes
  /// unnoticed for the kernel's ~15 minutes of retransmissions. 0: off.
  double dead_peer_timeout_s = 10.0;
};

struct LinkCounters {
  std::uint64_t connects = 0;          ///< successful connections (the first included)
  std::uint64_t connect_failures = 0;  ///< refused, unreachable, timed out, no such device
  std::uint64_t disconnects = 0;       ///< established connections lost
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t writes_refused = 0;  ///< write() while disconnected

  template <typename F>
  void for_each(F&& f) const {
    f("connects", connects);
    f("connect_failures", connect_failures);
    f("disconnects", disconnects);
    f("bytes_in", bytes_in);
    f("bytes_out", bytes_out);
    f("writes_refused", writes_refused);
  }
};

class DeviceLink {
 public:
  using OnData = std::function<void(std::string_view bytes)>;
  using OnState = std::function<void(bool connected)>;

  /// Throws std::invalid_argument on a config without device nor host/port, or with a baud
  /// rate that is not a standard one (Boost.Asio sets B1200 ... B4000000 only).
  DeviceLink(boost::asio::io_context& io, LinkConfig cfg, OnData on_data, OnState on_state);
  ~DeviceLink();
  DeviceLink(const DeviceLink&) = delete;
  DeviceLink& operator=(const DeviceLink&) = delete;

  void start();
  /// Closes the connection and cancels every pending operation; no callback after it.
  void stop();

  /// Queues bytes for the device; false (counted) when not connected.
  bool write(std::string bytes);

  bool connected() const { return connected_; }
  const LinkCounters& counters() const { return counters_; }
  const std::string& last_error() const { return last_error_; }
  /// The delay before the next connection attempt.
  double backoff_s() const { return backoff_s_; }
  /// "host:port" or the device path.
  std::string endpoint() const;

 private:
  void connect();
  /// TCP keepalive and TCP_USER_TIMEOUT from dead_peer_timeout_s; false (failed) on error.
  bool set_dead_peer_detection();
  void on_connected();
  void read();
  void flush();
  void fail(const std::string& what, bool was_connected);
  void close();

  boost::asio::io_context& io_;
  LinkConfig cfg_;
  OnData on_data_;
  OnState on_state_;
  boost::asio::ip::tcp::resolver resolver_;
  boost::asio::ip::tcp::socket socket_;
  boost::asio::serial_port serial_;
  boost::asio::steady_timer retry_timer_;
  boost::asio::steady_timer connect_timer_;
  std::deque<std::string> out_;
  bool writing_ = false;
  bool connected_ = false;
  bool running_ = false;
  std::uint64_t generation_ = 0;  // bumps on every close: stale handlers return
  std::chrono::steady_clock::time_point connected_at_;
  double backoff_s_ = 0.0;
  std::string last_error_;
  LinkCounters counters_;
  std::array<char, 4096> buf_{};
};

}  // namespace sbnav::drivers::io
