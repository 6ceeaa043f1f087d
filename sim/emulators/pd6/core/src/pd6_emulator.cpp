#include "sbnav/sim/emulators/pd6/pd6_emulator.hpp"

#include <array>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <list>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "sbnav/common/rng.hpp"

namespace sbnav::sim::emulators::pd6 {

namespace asio = boost::asio;
using asio::ip::tcp;
using boost::system::error_code;

namespace {
constexpr double kPi = 3.14159265358979323846;

long mm(double v_mps) { return std::lround(v_mps * 1000.0); }

struct Client : std::enable_shared_from_this<Client> {
  explicit Client(tcp::socket s) : socket(std::move(s)) {}
  tcp::socket socket;
  std::deque<std::string> out;
  bool writing = false;
  bool open = true;
  std::array<char, 256> sink{};
};
}  // namespace

std::string format_pd6_ensemble(std::int64_t utc_ns, double speed_mps, double heading_rad,
                                double depth_m, double altitude_m, double east_m, double north_m) {
  double heading_deg = std::fmod(heading_rad * 180.0 / kPi, 360.0);
  if (heading_deg < 0.0) heading_deg += 360.0;
  if (heading_deg >= 359.995) heading_deg = 0.0;  // would print as 360.00
  const std::time_t secs = static_cast<std::time_t>(utc_ns / 1'000'000'000);
  const int hundredths = static_cast<int>((utc_ns % 1'000'000'000) / 10'000'000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  const double ve = speed_mps * std::sin(heading_rad);
  const double vn = speed_mps * std::cos(heading_rad);
  char b[512];
  const int n = std::snprintf(b, sizeof b,
                              ":SA,%+6.2f,%+6.2f,%6.2f\r\n"
                              ":TS,%02d%02d%02d%02d%02d%02d%02d,%4.1f,%+5.1f,%7.1f,%6.1f,%3d\r\n"
                              ":BI,%+6ld,%+6ld,%+6ld,%+6ld,A\r\n"
                              ":BS,%+6ld,%+6ld,%+6ld,A\r\n"
                              ":BE,%+6ld,%+6ld,%+6ld,A\r\n"
                              ":BD,%+12.2f,%+12.2f,%+12.2f,%7.2f,%6.2f\r\n",
                              0.0, 0.0, heading_deg, tm.tm_year % 100, tm.tm_mon + 1, tm.tm_mday,
                              tm.tm_hour, tm.tm_min, tm.tm_sec, hundredths, 35.0, 10.0, depth_m,
                              1500.0, 0, 0L, mm(speed_mps), 0L, 0L, 0L, mm(speed_mps), 0L, mm(ve),
                              mm(vn), 0L, east_m, north_m, 0.0, altitude_m, 0.0);
  return std::string(b, n > 0 ? static_cast<std::size_t>(n) : 0);
}

struct Pd6Emulator::Impl {
  Pd6Config cfg;
  Rng rng;
  int bound_port = 0;
  mutable std::mutex mutex;  // truth, counters, running
  struct Truth {
    double speed_mps, heading_rad, depth_m;
  };
  std::optional<Truth> truth;
  Pd6EmulatorCounters counters;
  bool running = false;

  std::unique_ptr<asio::io_context> io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::unique_ptr<tcp::acceptor> acceptor;
  std::unique_ptr<asio::steady_timer> timer;
  std::list<std::shared_ptr<Client>> clients;
  std::thread thread;
  double east_m = 0.0, north_m = 0.0;
  bool stopping = false;  // io thread only
  std::chrono::steady_clock::time_point next;

  void accept() {
    acceptor->async_accept([this](const error_code& ec, tcp::socket s) {
      if (ec) return;
      auto c = std::make_shared<Client>(std::move(s));
      clients.push_back(c);
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++counters.connections;
      }
      drain(c);
      accept();
    });
  }

  void drain(std::shared_ptr<Client> c) {  // reads and ignores what clients send; sees closes
    c->socket.async_read_some(asio::buffer(c->sink), [this, c](const error_code& ec, std::size_t) {
      if (ec) {
        drop(*c);
        return;
      }
      drain(c);
    });
  }

  void drop(Client& c) {
    c.open = false;
    error_code ec;
    c.socket.close(ec);
    clients.remove_if([&](const std::shared_ptr<Client>& p) { return p.get() == &c; });
  }

  void write_all(const std::string& text) {
    for (auto& c : clients) {
      if (!c->open) continue;
      c->out.push_back(text);
      if (!c->writing) flush(c);
    }
  }

  void flush(std::shared_ptr<Client> c) {
    if (c->out.empty() || !c->open) {
      c->writing = false;
      return;
    }
    c->writing = true;
    asio::async_write(c->socket, asio::buffer(c->out.front()),
                      [this, c](const error_code& ec, std::size_t) {
                        if (ec) {
                          c->writing = false;
                          drop(*c);
                          return;
                        }
                        c->out.pop_front();
                        flush(c);
                      });
  }

  void tick() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / cfg.rate_hz));
    next += period;
    timer->expires_at(next);
    timer->async_wait([this](const error_code& ec) {
      if (ec || stopping) return;
      ensemble();
      tick();
    });
  }

  void ensemble() {
    const double dn = rng.normal(), hn = rng.normal(), zn = rng.normal();
    std::optional<Truth> t;
    {
      std::lock_guard<std::mutex> lock(mutex);
      t = truth;
      if (!t) ++counters.ticks_without_truth;
    }
    if (!t) return;
    const double speed = t->speed_mps + cfg.speed_bias_mps + cfg.speed_noise_mps * dn;
    const double heading = t->heading_rad + cfg.heading_bias_rad + cfg.heading_noise_rad * hn;
    const double depth = t->depth_m + cfg.depth_bias_m + cfg.depth_noise_m * zn;
    const double dt_s = 1.0 / cfg.rate_hz;
    east_m += speed * std::sin(heading) * dt_s;
    north_m += speed * std::cos(heading) * dt_s;
    const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
    write_all(format_pd6_ensemble(now_ns, speed, heading, depth, cfg.altitude_m, east_m, north_m));
    if (!clients.empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.ensembles;
    }
  }
};

Pd6Emulator::Pd6Emulator(Pd6Config cfg) : impl_(std::make_unique<Impl>()) {
  if (!(cfg.rate_hz > 0.0 && cfg.rate_hz <= 100.0))
    throw std::invalid_argument("pd6 emulator: rate_hz outside (0, 100]");
  if (cfg.port < 0 || cfg.port > 65535)
    throw std::invalid_argument("pd6 emulator: port outside 0..65535");
  if (!(cfg.speed_noise_mps >= 0.0) || !(cfg.heading_noise_rad >= 0.0) ||
      !(cfg.depth_noise_m >= 0.0) || !(cfg.altitude_m >= 0.0 && cfg.altitude_m < 10000.0))
    throw std::invalid_argument("pd6 emulator: noise must be >= 0, altitude in [0, 10000) m");
  impl_->rng.reseed(stream_seed(cfg.seed, "pd6_emulator"));
  impl_->cfg = std::move(cfg);
}

Pd6Emulator::~Pd6Emulator() { stop(); }

void Pd6Emulator::start() {
  Impl& d = *impl_;
  if (running()) return;
  d.io = std::make_unique<asio::io_context>();
  try {
    const tcp::endpoint ep(asio::ip::make_address(d.cfg.bind_address),
                           static_cast<unsigned short>(d.bound_port ? d.bound_port : d.cfg.port));
    d.acceptor = std::make_unique<tcp::acceptor>(*d.io);
    d.acceptor->open(ep.protocol());
    d.acceptor->set_option(tcp::acceptor::reuse_address(true));
    d.acceptor->bind(ep);
    d.acceptor->listen();
    d.bound_port = d.acceptor->local_endpoint().port();
  } catch (const std::exception& e) {
    d.acceptor.reset();
    d.io.reset();
    throw std::runtime_error(std::string("pd6 emulator: cannot listen: ") + e.what());
  }
  d.timer = std::make_unique<asio::steady_timer>(*d.io);
  d.stopping = false;
  d.next = std::chrono::steady_clock::now();
  d.accept();
  d.tick();
  d.work.emplace(d.io->get_executor());
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    d.running = true;
  }
  d.thread = std::thread([&d] { d.io->run(); });
}

void Pd6Emulator::stop() {
  Impl& d = *impl_;
  if (!running()) return;
  asio::post(*d.io, [&d] {
    d.stopping = true;  // a tick that completed before the cancel must not re-arm
    error_code ec;
    d.acceptor->close(ec);
    d.timer->cancel();
    for (auto& c : d.clients) {
      c->open = false;
      c->socket.close(ec);
    }
    d.work.reset();
  });
  d.thread.join();
  d.clients.clear();
  d.timer.reset();
  d.acceptor.reset();
  d.io.reset();
  std::lock_guard<std::mutex> lock(d.mutex);
  d.running = false;
}

bool Pd6Emulator::running() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->running;
}

int Pd6Emulator::port() const { return impl_->bound_port; }

void Pd6Emulator::set_truth(double speed_mps, double heading_rad, double depth_m) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->truth = Impl::Truth{speed_mps, heading_rad, depth_m};
}

void Pd6Emulator::inject(std::string bytes) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mutex);
  if (!d.running) return;
  d.counters.injected_bytes += bytes.size();
  asio::post(*d.io, [&d, b = std::move(bytes)] { d.write_all(b); });
}

Pd6EmulatorCounters Pd6Emulator::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace sbnav::sim::emulators::pd6
