#include "sbnav/drivers/io/device_link.hpp"

#include <sys/file.h>
#include <termios.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sbnav::drivers::io {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {
std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}
}  // namespace

DeviceLink::DeviceLink(asio::io_context& io, LinkConfig cfg, OnData on_data, OnState on_state)
    : io_(io),
      cfg_(std::move(cfg)),
      on_data_(std::move(on_data)),
      on_state_(std::move(on_state)),
      resolver_(io),
      socket_(io),
      serial_(io),
      retry_timer_(io),
      connect_timer_(io) {
  if (cfg_.device.empty() && (cfg_.host.empty() || cfg_.port < 1 || cfg_.port > 65535))
    throw std::invalid_argument("device link: give a serial device, or a host and a port 1..65535");
  if (!(cfg_.backoff_initial_s > 0.0) || !(cfg_.backoff_max_s >= cfg_.backoff_initial_s))
    throw std::invalid_argument("device link: need 0 < backoff_initial_s <= backoff_max_s");
  if (!cfg_.device.empty()) {
    // Boost.Asio sets standard rates only (B1200 ... B4000000): refuse others here, as bad
    // configuration, instead of failing every connection attempt with EINVAL.
    termios t{};
    error_code ec;
    asio::serial_port_base::baud_rate(cfg_.baud).store(t, ec);
    if (ec)
      throw std::invalid_argument("device link " + cfg_.device + ": baud rate " +
                                  std::to_string(cfg_.baud) +
                                  " is not a standard rate (e.g. 9600, 19200, 115200)");
  }
  if (!(cfg_.dead_peer_timeout_s == 0.0 ||
        (cfg_.dead_peer_timeout_s >= 1.0 && cfg_.dead_peer_timeout_s <= 86400.0)))
    throw std::invalid_argument("device link: dead_peer_timeout_s must be 0 (off) or 1..86400 s");
  backoff_s_ = cfg_.backoff_initial_s;
}

DeviceLink::~DeviceLink() {
  running_ = false;
  close();
}

std::string DeviceLink::endpoint() const {
  return cfg_.device.empty() ? cfg_.host + ":" + std::to_string(cfg_.port) : cfg_.device;
}

void DeviceLink::start() {
  if (running_) return;
  running_ = true;
  connect();
}

void DeviceLink::stop() {
  running_ = false;
  retry_timer_.cancel();
  close();
}

void DeviceLink::close() {
  ++generation_;
  error_code ec;
  connect_timer_.cancel();
  resolver_.cancel();
  if (socket_.is_open()) {
    socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ec);
    socket_.close(ec);
  }
  if (serial_.is_open()) serial_.close(ec);
  out_.clear();
  writing_ = false;
  const bool was = connected_;
  connected_ = false;
  if (was && on_state_ && running_) on_state_(false);
}

void DeviceLink::connect() {
  if (!running_) return;
  const std::uint64_t gen = generation_;
  if (!cfg_.device.empty()) {
    error_code ec;
    serial_.open(cfg_.device, ec);
    if (ec) {
      // open() also puts the line in raw mode: ENOTTY means a file that is no terminal.
      fail("cannot open " + cfg_.device + ": " +
               (ec == error_code(ENOTTY, boost::system::system_category())
                    ? std::string("not a serial device (tty)")
                    : ec.message()),
           false);
      return;
    }
    // One link per device: a second process (or a driver whose device number was reused)
    // would silently split the bytes with the first. flock, unlike TIOCEXCL, binds root too.
    if (::flock(serial_.native_handle(), LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      serial_.close(ec);
      fail("cannot open " + cfg_.device + ": " +
               (e == EWOULDBLOCK ? std::string("in use by another program (locked)")
                                 : std::string(std::strerror(e))),
           false);
      return;
    }
    serial_.set_option(asio::serial_port_base::baud_rate(cfg_.baud), ec);
    if (!ec) serial_.set_option(asio::serial_port_base::character_size(8), ec);
    if (ec) {
      fail("cannot set " + std::to_string(cfg_.baud) + " baud, 8 bits on " + cfg_.device + ": " +
               ec.message(),
           false);
      return;
    }
    on_connected();
    return;
  }
  connect_timer_.expires_after(seconds(cfg_.connect_timeout_s));
  connect_timer_.async_wait([this, gen](const error_code& ec) {
    if (ec || gen != generation_ || connected_) return;
    fail("connection to " + endpoint() + " timed out", false);
  });
  resolver_.async_resolve(
      cfg_.host, std::to_string(cfg_.port),
      [this, gen](const error_code& ec, const asio::ip::tcp::resolver::results_type& results) {
        if (gen != generation_ || !running_) return;
        if (ec) {
          fail("cannot resolve " + cfg_.host + ": " + ec.message(), false);
          return;
        }
        asio::async_connect(
            socket_, results, [this, gen](const error_code& cec, const asio::ip::tcp::endpoint&) {
              if (gen != generation_ || !running_) return;
              if (cec) {
                fail("cannot connect to " + endpoint() + ": " + cec.message(), false);
                return;
              }
              connect_timer_.cancel();
              error_code oec;
              socket_.set_option(asio::ip::tcp::no_delay(true), oec);
              if (!set_dead_peer_detection()) return;
              on_connected();
            });
      });
}

bool DeviceLink::set_dead_peer_detection() {
  if (!(cfg_.dead_peer_timeout_s > 0.0)) return true;
  const int fd = socket_.native_handle();
  const int on = 1;
  const auto timeout_ms = static_cast<unsigned>(std::lround(cfg_.dead_peer_timeout_s * 1000.0));
  // Keepalive for a silent connection: the first probe after half the timeout, then three
  // probes; TCP_USER_TIMEOUT bounds both unacknowledged data and unanswered probes.
  const int idle_s = std::max(1, static_cast<int>(cfg_.dead_peer_timeout_s / 2.0));
  const int interval_s = std::max(1, static_cast<int>(cfg_.dead_peer_timeout_s / 8.0));
  const int probes = 3;
  if (::setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on) != 0 ||
      ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s) != 0 ||
      ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s) != 0 ||
      ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes) != 0 ||
      ::setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &timeout_ms, sizeof timeout_ms) != 0) {
    const int e = errno;
    fail("cannot set dead-peer detection on " + endpoint() + ": " + std::strerror(e), false);
    return false;
  }
  return true;
}

void DeviceLink::on_connected() {
  connected_ = true;
  connected_at_ = std::chrono::steady_clock::now();
  ++counters_.connects;
  if (on_state_) on_state_(true);
  if (connected_) read();
}

void DeviceLink::read() {
  const std::uint64_t gen = generation_;
  auto handler = [this, gen](const error_code& ec, std::size_t n) {
    if (gen != generation_ || !running_) return;
    if (ec) {
      // A serial device that hangs up or is unplugged reads as EOF or EIO, whichever the
      // kernel's hang-up gets to first: one message for both.
      const bool serial_gone =
          !cfg_.device.empty() &&
          (ec == asio::error::eof || ec == error_code(EIO, boost::system::system_category()));
      fail(serial_gone              ? endpoint() + " hung up or was removed"
           : ec == asio::error::eof ? endpoint() + " closed the connection"
                                    : "read from " + endpoint() + ": " + ec.message(),
           true);
      return;
    }
    counters_.bytes_in += n;
    if (on_data_) on_data_(std::string_view(buf_.data(), n));
    if (gen == generation_ && running_) read();
  };
  if (cfg_.device.empty()) {
    socket_.async_read_some(asio::buffer(buf_), handler);
  } else {
    serial_.async_read_some(asio::buffer(buf_), handler);
  }
}

bool DeviceLink::write(std::string bytes) {
  if (!connected_) {
    ++counters_.writes_refused;
    return false;
  }
  out_.push_back(std::move(bytes));
  if (!writing_) flush();
  return true;
}

void DeviceLink::flush() {
  if (out_.empty()) {
    writing_ = false;
    return;
  }
  writing_ = true;
  const std::uint64_t gen = generation_;
  auto handler = [this, gen](const error_code& ec, std::size_t n) {
    if (gen != generation_ || !running_) return;
    if (ec) {
      fail("write to " + endpoint() + ": " + ec.message(), true);
      return;
    }
    counters_.bytes_out += n;
    out_.pop_front();
    flush();
  };
  if (cfg_.device.empty()) {
    asio::async_write(socket_, asio::buffer(out_.front()), handler);
  } else {
    asio::async_write(serial_, asio::buffer(out_.front()), handler);
  }
}

void DeviceLink::fail(const std::string& what, bool was_connected) {
  last_error_ = what;
  if (was_connected) {
    ++counters_.disconnects;
    if (std::chrono::steady_clock::now() - connected_at_ >= seconds(cfg_.stable_after_s))
      backoff_s_ = cfg_.backoff_initial_s;
  } else {
    ++counters_.connect_failures;
  }
  close();
  if (!running_) return;
  const double delay_s = backoff_s_;
  backoff_s_ = std::min(cfg_.backoff_max_s, 2.0 * backoff_s_);
  retry_timer_.expires_after(seconds(delay_s));
  retry_timer_.async_wait([this](const error_code& ec) {
    if (ec || !running_) return;
    connect();
  });
}

}  // namespace sbnav::drivers::io
