#include "sbnav/sim/emulators/nmea/emulator.hpp"

#include <algorithm>
#include <array>
#include <boost/asio.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <list>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

namespace sbnav::sim::emulators::nmea {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace {

struct Position {
  double lat_deg, lon_deg, alt_m;
  std::int64_t time_ns;
};

struct Client {
  explicit Client(tcp::socket s) : socket(std::move(s)) {}
  tcp::socket socket;
  std::deque<std::shared_ptr<const std::string>> queue;
  std::size_t backlog_bytes = 0;
  bool writing = false;
  bool closed = false;
  std::array<char, 512> rbuf{};
};

}  // namespace

struct NmeaEmulator::Impl {
  explicit Impl(EmulatorConfig c) : cfg(std::move(c)), acceptor(io), timer(io) {}

  EmulatorConfig cfg;
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer timer;
  std::thread thread;
  std::uint16_t port = 0;
  bool started = false;
  std::list<std::shared_ptr<Client>> clients;  // I/O thread only

  mutable std::mutex mutex;  // guards position and counters
  std::optional<Position> position;
  EmulatorCounters counters;
  std::size_t n_clients = 0;

  void accept() {
    acceptor.async_accept([this](const boost::system::error_code& ec, tcp::socket s) {
      if (ec == asio::error::operation_aborted) return;
      if (ec) {
        std::lock_guard<std::mutex> lock(mutex);
        ++counters.accept_errors;
      } else {
        boost::system::error_code ignored;
        s.set_option(tcp::no_delay(true), ignored);
        auto c = std::make_shared<Client>(std::move(s));
        clients.push_back(c);
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++counters.clients_accepted;
          n_clients = clients.size();
        }
        read(c);
      }
      accept();
    });
  }

  // Whatever the client sends (gpsd may probe) is discarded; EOF closes it.
  void read(const std::shared_ptr<Client>& c) {
    c->socket.async_read_some(asio::buffer(c->rbuf),
                              [this, c](const boost::system::error_code& ec, std::size_t) {
                                if (ec) {
                                  close(c, false);
                                  return;
                                }
                                read(c);
                              });
  }

  void close(const std::shared_ptr<Client>& c, bool slow) {
    if (c->closed) return;
    c->closed = true;
    boost::system::error_code ignored;
    c->socket.shutdown(tcp::socket::shutdown_both, ignored);
    c->socket.close(ignored);
    clients.remove(c);
    std::lock_guard<std::mutex> lock(mutex);
    ++(slow ? counters.clients_dropped_slow : counters.clients_closed);
    n_clients = clients.size();
  }

  void write(const std::shared_ptr<Client>& c) {
    if (c->writing || c->closed || c->queue.empty()) return;
    c->writing = true;
    auto text = c->queue.front();
    asio::async_write(c->socket, asio::buffer(*text),
                      [this, c, text](const boost::system::error_code& ec, std::size_t n) {
                        c->writing = false;
                        if (ec) {
                          close(c, false);
                          return;
                        }
                        c->queue.pop_front();
                        c->backlog_bytes -= text->size();
                        {
                          std::lock_guard<std::mutex> lock(mutex);
                          counters.bytes += n;
                        }
                        write(c);
                      });
  }

  void tick(std::chrono::steady_clock::time_point due) {
    timer.expires_at(due);
    timer.async_wait([this, due](const boost::system::error_code& ec) {
      if (ec) return;
      epoch();
      const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(cfg.period_s));
      auto next = due + period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now + period;  // late (suspended): skip, never burst
      tick(next);
    });
  }

  void epoch() {
    std::optional<Position> p;
    {
      std::lock_guard<std::mutex> lock(mutex);
      p = position;
      if (!p) {
        ++counters.epochs_without_position;
        return;
      }
      ++counters.epochs;
    }
    auto text = std::make_shared<const std::string>(
        epoch_text(cfg, p->lat_deg, p->lon_deg, p->alt_m, p->time_ns));
    const std::uint64_t n_sentences = cfg.gst ? 4 : 3;
    for (auto it = clients.begin(); it != clients.end();) {
      auto c = *it++;  // close() erases c from the list
      if (c->backlog_bytes + text->size() > cfg.max_backlog_bytes) {
        close(c, true);
        continue;
      }
      c->queue.push_back(text);
      c->backlog_bytes += text->size();
      {
        std::lock_guard<std::mutex> lock(mutex);
        counters.sentences += n_sentences;
      }
      write(c);
    }
  }
};

NmeaEmulator::NmeaEmulator(EmulatorConfig cfg) {
  if (!(cfg.period_s >= 0.01 && cfg.period_s <= 3600.0))
    throw std::invalid_argument("nmea emulator: period_s must be in 0.01..3600");
  if (cfg.satellites < 0 || cfg.satellites > 99)
    throw std::invalid_argument("nmea emulator: satellites must be in 0..99");
  if (!(cfg.hdop >= 0.0 && cfg.hdop <= 99.0))
    throw std::invalid_argument("nmea emulator: hdop must be in 0..99");
  if (!(cfg.sigma_h_m >= 0.0 && cfg.sigma_h_m <= 1e4))
    throw std::invalid_argument("nmea emulator: sigma_h_m must be in 0..1e4");
  if (cfg.max_backlog_bytes < 1024)
    throw std::invalid_argument("nmea emulator: max_backlog_bytes must be >= 1024");
  (void)epoch_text(cfg, 0.0, 0.0, 0.0, 0);  // validates the generator configuration
  impl_ = std::make_unique<Impl>(std::move(cfg));
}

NmeaEmulator::~NmeaEmulator() { stop(); }

void NmeaEmulator::start() {
  Impl& m = *impl_;
  if (m.started) throw std::logic_error("nmea emulator: already started");
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(m.cfg.bind_address, ec);
  if (ec) throw std::runtime_error("nmea emulator: bad bind address '" + m.cfg.bind_address + "'");
  const tcp::endpoint ep(address, m.cfg.port);
  m.acceptor.open(ep.protocol(), ec);
  if (!ec) m.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(ep, ec);
  if (!ec) m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    boost::system::error_code ignored;
    m.acceptor.close(ignored);
    throw std::runtime_error("nmea emulator: cannot listen on " + m.cfg.bind_address + ":" +
                             std::to_string(m.cfg.port) + ": " + ec.message());
  }
  m.port = m.acceptor.local_endpoint().port();
  m.accept();
  m.tick(std::chrono::steady_clock::now());
  m.started = true;
  m.thread = std::thread([&m] { m.io.run(); });
}

void NmeaEmulator::stop() {
  if (!impl_ || !impl_->started) return;
  Impl& m = *impl_;
  asio::post(m.io, [&m] {
    boost::system::error_code ignored;
    m.acceptor.close(ignored);
    m.timer.cancel();
    while (!m.clients.empty()) m.close(m.clients.front(), false);
    m.io.stop();  // aborted handlers are not waited for
  });
  if (m.thread.joinable()) m.thread.join();
  m.started = false;
}

std::uint16_t NmeaEmulator::port() const { return impl_->port; }

void NmeaEmulator::set_position(double lat_deg, double lon_deg, double alt_m,
                                std::int64_t time_ns) {
  if (!(std::fabs(lat_deg) <= 90.0) || !(std::fabs(lon_deg) <= 180.0) ||
      !(std::fabs(alt_m) <= 1e5) || time_ns < 0)
    throw std::invalid_argument("nmea emulator: position out of range or not finite");
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->position = Position{lat_deg, lon_deg, alt_m, time_ns};
}

EmulatorCounters NmeaEmulator::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

std::size_t NmeaEmulator::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->n_clients;
}

std::string NmeaEmulator::epoch_text(const EmulatorConfig& cfg, double lat_deg, double lon_deg,
                                     double alt_m, std::int64_t time_ns) {
  sim::emulators::nmea::generator::Fix f;
  f.time_ns = time_ns;
  f.quality = 1;
  f.lat_deg = lat_deg;
  f.lon_deg = lon_deg;
  f.alt_m = alt_m;
  f.geoid_separation_m = 0.0;
  f.satellites = cfg.satellites;
  f.hdop = cfg.hdop;
  f.sigma_lat_m = cfg.sigma_h_m;
  f.sigma_lon_m = cfg.sigma_h_m;
  f.range_rms_m = cfg.sigma_h_m;
  f.pdop = cfg.hdop;  // a 2-D geometry: gpsd reports DOPs from GSA only
  f.vdop = cfg.hdop;
  for (int i = 0; i < std::min(cfg.satellites, 12); ++i) f.prns[i] = i + 1;
  std::string s = sim::emulators::nmea::generator::gga(f, cfg.generator);
  s += sim::emulators::nmea::generator::gsa(f, cfg.generator);
  s += sim::emulators::nmea::generator::rmc(f, cfg.generator);
  if (cfg.gst) s += sim::emulators::nmea::generator::gst(f, cfg.generator);
  return s;
}

}  // namespace sbnav::sim::emulators::nmea
