#include "sbnav/sim/emulators/modem/modem_emulator.hpp"

#include <array>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "sbnav/common/rng.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"

namespace sbnav::sim::emulators::modem {

namespace asio = boost::asio;
using asio::ip::tcp;
using boost::system::error_code;

namespace {

struct Position {
  double x_m = 0.0, y_m = 0.0, depth_m = 0.0;
};

struct Session : std::enable_shared_from_this<Session> {
  explicit Session(tcp::socket s) : socket(std::move(s)) {}
  tcp::socket socket;
  drivers::evologics::CommandDecoder decoder;
  std::array<char, 2048> buf{};
  std::deque<std::string> out;
  bool writing = false;
  bool open = true;
  bool data_mode = true;
  std::uint64_t rejected_seen = 0;
};

std::uint64_t rejected(const drivers::evologics::CommandCounters& c) {
  return c.bad_command + c.oversize_length + c.bad_terminator + c.line_too_long;
}

}  // namespace

struct ModemEmulator::Impl {
  struct Modem {
    ModemSpec spec;
    int bound_port = 0;
    std::unique_ptr<tcp::acceptor> acceptor;
    std::shared_ptr<Session> session;
    std::int64_t last_time_us = 0;
  };

  std::vector<Modem> modems;
  ChannelConfig cfg;
  Rng rng;

  mutable std::mutex mutex;  // positions, counters, mute, running
  std::map<std::string, Position> positions;
  ModemEmulatorCounters counters;
  bool mute = false;
  bool running = false;

  std::unique_ptr<asio::io_context> io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::thread thread;
  std::set<std::shared_ptr<asio::steady_timer>> timers;

  template <class F>
  void count(F&& f) {
    std::lock_guard<std::mutex> lock(mutex);
    f(counters);
  }

  void accept(std::size_t i) {
    Modem& m = modems[i];
    m.acceptor->async_accept([this, i](const error_code& ec, tcp::socket s) {
      if (ec) return;  // closed by stop()
      Modem& mm = modems[i];
      if (mm.session) close(*mm.session);  // the newest host connection wins
      error_code oec;
      s.set_option(tcp::no_delay(true), oec);
      mm.session = std::make_shared<Session>(std::move(s));
      count([](auto& c) { ++c.connections; });
      read(i, mm.session);
      accept(i);
    });
  }

  void close(Session& s) {
    s.open = false;
    error_code ec;
    s.socket.shutdown(tcp::socket::shutdown_both, ec);
    s.socket.close(ec);
  }

  void read(std::size_t i, std::shared_ptr<Session> s) {
    s->socket.async_read_some(
        asio::buffer(s->buf), [this, i, s](const error_code& ec, std::size_t n) {
          if (ec || !s->open) {
            if (modems[i].session == s) modems[i].session.reset();
            return;
          }
          s->decoder.feed(std::string_view(s->buf.data(), n),
                          [&](const drivers::evologics::Command& c) { command(i, *s, c); });
          const std::uint64_t r = rejected(s->decoder.counters());
          if (r != s->rejected_seen) {
            count([&](auto& c) { c.bad_commands += r - s->rejected_seen; });
            s->rejected_seen = r;
          }
          read(i, s);
        });
  }

  void write(Session& s, std::string bytes) {
    if (!s.open) return;
    s.out.push_back(std::move(bytes));
    if (!s.writing) flush(s.shared_from_this());
  }

  void flush(std::shared_ptr<Session> s) {
    if (s->out.empty() || !s->open) {
      s->writing = false;
      return;
    }
    s->writing = true;
    asio::async_write(s->socket, asio::buffer(s->out.front()),
                      [this, s](const error_code& ec, std::size_t) {
                        if (ec) {
                          close(*s);
                          s->writing = false;
                          return;
                        }
                        s->out.pop_front();
                        flush(s);
                      });
  }

  /// Writes a notification to modem i's host, if connected; false if nobody is there.
  bool notify(std::size_t i, const std::string& text) {
    auto& s = modems[i].session;
    if (!s || !s->open) return false;
    write(*s, drivers::evologics::frame_notification(text, s->data_mode));
    return true;
  }

  void after(double mission_s, std::function<void()> f) {
    auto t = std::make_shared<asio::steady_timer>(*io);
    t->expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(mission_s / cfg.time_scale)));
    timers.insert(t);
    t->async_wait([this, t, f = std::move(f)](const error_code& ec) {
      timers.erase(t);
      if (!ec) f();
    });
  }

  std::optional<std::size_t> find(int address) const {
    for (std::size_t j = 0; j < modems.size(); ++j)
      if (modems[j].spec.address == address) return j;
    return std::nullopt;
  }

  void command(std::size_t i, Session& s, const drivers::evologics::Command& c) {
    s.data_mode = c.data_mode;
    count([](auto& k) { ++k.commands; });
    const std::string name(c.name);
    if (name == "AT*SENDIM") {
      if (c.destination == modems[i].spec.address || c.data.empty()) {
        count([](auto& k) { ++k.bad_commands; });
        write(s, drivers::evologics::frame_reply(name, "ERROR WRONG FORMAT", c.data_mode));
        return;
      }
      write(s, drivers::evologics::frame_reply(name, "OK", c.data_mode));
      send(i, c.destination, std::string(c.data), c.ack);
    } else if (name == "AT?T") {
      write(s, drivers::evologics::frame_reply(name, std::to_string(modems[i].last_time_us), c.data_mode));
    } else if (name.size() >= 2 && name.compare(0, 2, "AT") == 0) {
      write(s, drivers::evologics::frame_reply(name, "OK", c.data_mode));
    } else {
      count([](auto& k) { ++k.bad_commands; });
      write(s, drivers::evologics::frame_reply(name, "ERROR WRONG FORMAT", c.data_mode));
    }
  }

  void send(std::size_t i, int destination, std::string data, bool ack) {
    // The same number of draws for every message, whatever happens to it.
    const double u_loss = rng.uniform();
    const double u_false = rng.uniform();
    const double u_multipath = rng.uniform();
    const double noise = rng.normal();
    const double false_fraction = rng.uniform();
    const double multipath_fraction = rng.uniform();
    std::optional<Position> a, b;
    bool muted = false;
    const auto j = find(destination);
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.sent;
      muted = mute;
      auto pa = positions.find(modems[i].spec.vehicle);
      if (pa != positions.end()) a = pa->second;
      if (j) {
        auto pb = positions.find(modems[*j].spec.vehicle);
        if (pb != positions.end()) b = pb->second;
      }
    }
    if (muted) return;
    const int source = modems[i].spec.address;
    double d_m = 0.0;
    bool lost = !j || !a || !b;
    if (lost) {
      count([](auto& k) { ++k.unknown_position; });
    } else {
      const double dx = a->x_m - b->x_m, dy = a->y_m - b->y_m, dz = a->depth_m - b->depth_m;
      d_m = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (d_m > cfg.max_range_m) {
        lost = true;
        count([](auto& k) { ++k.out_of_range; });
      } else if (u_loss < cfg.loss_probability) {
        lost = true;
        count([](auto& k) { ++k.lost; });
      }
    }
    if (lost) {
      if (ack)
        after(cfg.ack_timeout_s,
              [this, i, destination] { notify(i, drivers::evologics::format_failed_im(destination)); });
      return;
    }
    const double t_s = d_m / cfg.sound_speed_mps;
    drivers::evologics::InstantMessage im;
    im.source = source;
    im.destination = destination;
    im.ack = ack;
    im.duration_us = static_cast<std::int64_t>(std::llround(cfg.im_duration_s * 1e6));
    im.rssi_db = -60;
    im.integrity = 120;
    const std::size_t dst = *j;
    after(t_s + cfg.im_duration_s, [this, dst, im, data = std::move(data)]() mutable {
      im.data = data;
      const bool ok = notify(dst, drivers::evologics::format_recvim(im));
      count([ok](auto& k) { ok ? ++k.delivered : ++k.undelivered; });
    });
    if (!ack) return;
    double measured_s = t_s + cfg.time_noise_s * noise;
    if (u_false < cfg.false_probability) {
      measured_s = false_fraction * cfg.max_range_m / cfg.sound_speed_mps;
      count([](auto& k) { ++k.false_responses; });
    } else if (u_multipath < cfg.multipath_probability) {
      measured_s +=
          (cfg.multipath_min_m + multipath_fraction * (cfg.multipath_max_m - cfg.multipath_min_m)) /
          cfg.sound_speed_mps;
      count([](auto& k) { ++k.multipath; });
    }
    const std::int64_t time_us = std::max<std::int64_t>(1, std::llround(measured_s * 1e6));
    after(2.0 * t_s + cfg.im_duration_s, [this, i, destination, time_us] {
      modems[i].last_time_us = time_us;
      notify(i, drivers::evologics::format_delivered_im(destination));
    });
  }
};

ModemEmulator::ModemEmulator(std::vector<ModemSpec> modems, ChannelConfig channel)
    : impl_(std::make_unique<Impl>()) {
  if (modems.empty()) throw std::invalid_argument("modem emulator: no modems");
  std::set<int> seen;
  for (const auto& m : modems) {
    if (m.address < 1 || m.address > 254)
      throw std::invalid_argument("modem emulator: address outside 1..254");
    if (!seen.insert(m.address).second)
      throw std::invalid_argument("modem emulator: duplicate address " + std::to_string(m.address));
    if (m.port < 0 || m.port > 65535)
      throw std::invalid_argument("modem emulator: port outside 0..65535");
  }
  auto prob = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!(channel.time_scale > 0.0) || !(channel.sound_speed_mps > 0.0) ||
      !prob(channel.loss_probability) || !prob(channel.false_probability) ||
      !prob(channel.multipath_probability) || !(channel.time_noise_s >= 0.0) ||
      !(channel.multipath_max_m >= channel.multipath_min_m) || !(channel.ack_timeout_s >= 0.0) ||
      !(channel.im_duration_s >= 0.0))
    throw std::invalid_argument("modem emulator: bad channel configuration");
  impl_->cfg = channel;
  impl_->rng.reseed(stream_seed(channel.seed, "modem_emulator"));
  for (auto& m : modems) impl_->modems.push_back({std::move(m), 0, nullptr, nullptr, 0});
}

ModemEmulator::~ModemEmulator() { stop(); }

void ModemEmulator::start() {
  Impl& d = *impl_;
  if (running()) return;
  d.io = std::make_unique<asio::io_context>();
  try {
    const auto address = asio::ip::make_address(d.cfg.bind_address);
    for (auto& m : d.modems) {
      const int port = m.bound_port ? m.bound_port : m.spec.port;
      m.acceptor = std::make_unique<tcp::acceptor>(*d.io);
      const tcp::endpoint ep(address, static_cast<unsigned short>(port));
      m.acceptor->open(ep.protocol());
      m.acceptor->set_option(tcp::acceptor::reuse_address(true));
      m.acceptor->bind(ep);
      m.acceptor->listen();
      m.bound_port = m.acceptor->local_endpoint().port();
    }
  } catch (const std::exception& e) {
    for (auto& m : d.modems) m.acceptor.reset();
    d.io.reset();
    throw std::runtime_error(std::string("modem emulator: cannot listen: ") + e.what());
  }
  for (std::size_t i = 0; i < d.modems.size(); ++i) d.accept(i);
  d.work.emplace(d.io->get_executor());
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    d.running = true;
  }
  d.thread = std::thread([&d] { d.io->run(); });
}

void ModemEmulator::stop() {
  Impl& d = *impl_;
  if (!running()) return;
  asio::post(*d.io, [&d] {
    for (auto& m : d.modems) {
      error_code ec;
      if (m.acceptor) m.acceptor->close(ec);
      if (m.session) d.close(*m.session);
    }
    for (auto& t : d.timers) t->cancel();
    d.work.reset();
  });
  d.thread.join();
  for (auto& m : d.modems) {
    m.session.reset();
    m.acceptor.reset();
  }
  d.timers.clear();
  d.io.reset();
  std::lock_guard<std::mutex> lock(d.mutex);
  d.running = false;
}

bool ModemEmulator::running() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->running;
}

int ModemEmulator::port(std::size_t i) const { return impl_->modems.at(i).bound_port; }
std::size_t ModemEmulator::size() const { return impl_->modems.size(); }

void ModemEmulator::set_position(const std::string& vehicle, double x_m, double y_m,
                                 double depth_m) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->positions[vehicle] = Position{x_m, y_m, depth_m};
}

void ModemEmulator::inject(std::size_t i, std::string bytes) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mutex);
  if (!d.running || i >= d.modems.size()) return;
  d.counters.injected_bytes += bytes.size();
  asio::post(*d.io, [&d, i, b = std::move(bytes)]() mutable {
    auto& s = d.modems[i].session;
    if (s) d.write(*s, std::move(b));
  });
}

void ModemEmulator::set_mute(bool mute) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->mute = mute;
}

ModemEmulatorCounters ModemEmulator::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace sbnav::sim::emulators::modem
