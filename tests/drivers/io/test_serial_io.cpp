// The serial path of the device link and of the DVL and modem driver components, for real:
// each test opens a pseudo-terminal pair (posix_openpt), plays the device on the master side,
// and the component opens the slave path as its serial `device` (Boost.Asio serial_port: raw
// termios, the configured baud rate). The same components as over TCP (test_pd6_io.cpp,
// test_modem_io.cpp), through the serial branch of DeviceLink.
//
// A pty cannot come back at the same path: closing the master removes /dev/pts/N. The
// reconnection tests therefore check what a vanished device gives (reported disconnection and
// failed attempts with back-off, no crash, a clean stop), and a device behind a symlink (as
// /dev/serial/by-id/... is) that points to a new pty later.
#include <fcntl.h>
#include <poll.h>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <future>
#include <stdexcept>

#include "pd6_component.hpp"
#include "dvl_outputs.hpp"
#include "io_test_util.hpp"
#include "evologics_component.hpp"
#include "sbnav/drivers/beacon_packet/packet.hpp"
#include "sbnav/drivers/io/device_link.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"
#include "sbnav/common/local_frame.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::iotest;
namespace fs = std::filesystem;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// A pseudo-terminal pair; the test holds the master, slave_path() is the component's device.
class Pty {
 public:
  Pty() {
    fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error(std::string("posix_openpt: ") + std::strerror(errno));
    char name[128] = {};
    if (::grantpt(fd_) != 0 || ::unlockpt(fd_) != 0 || ::ptsname_r(fd_, name, sizeof name) != 0) {
      const int e = errno;
      ::close(fd_);
      throw std::runtime_error(std::string("pty slave: ") + std::strerror(e));
    }
    path_ = name;
  }
  ~Pty() { close(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  const std::string& slave_path() const { return path_; }
  /// The device vanishes: the slave side sees a hang-up and /dev/pts/N disappears.
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool open() const { return fd_ >= 0; }

  void write(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw std::runtime_error(std::string("pty write: ") + std::strerror(errno));
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }

  /// What the component wrote, waiting up to `timeout` for the first byte; "" if nothing (or
  /// no slave open: EIO).
  std::string read_some(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0 || !(p.revents & POLLIN)) {
      if (p.revents & POLLHUP) std::this_thread::sleep_for(timeout);  // no slave open yet
      return {};
    }
    char buf[1024];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  int fd_ = -1;
  std::string path_;
};

/// The termios the component left on the line, read through a second slave descriptor.
std::optional<termios> slave_termios(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  termios t{};
  const int r = ::tcgetattr(fd, &t);
  ::close(fd);
  if (r != 0) return std::nullopt;
  return t;
}

void expect_raw_8n1(const termios& t, speed_t speed, const std::string& what) {
  EXPECT_EQ(::cfgetospeed(&t), speed) << what;
  EXPECT_EQ(::cfgetispeed(&t), speed) << what;
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u) << what;
  EXPECT_EQ(t.c_iflag & (ICRNL | INLCR | IGNCR | IXON | ISTRIP), 0u) << what;
  EXPECT_EQ(t.c_oflag & OPOST, 0u) << what;
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8)) << what;
  EXPECT_EQ(t.c_cflag & PARENB, 0u) << what;
}

/// A fresh temporary folder of the test's own.
fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("sbnav_serial_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Points `link` at `target` in one step (rename over the old link), as udev does.
void repoint_symlink(const fs::path& link, const std::string& target) {
  const fs::path tmp = link.string() + ".new";
  fs::remove(tmp);
  fs::create_symlink(target, tmp);
  fs::rename(tmp, link);
}

/// A pty reached through a symlink in a private folder (as /dev/serial/by-id/... reach
/// /dev/ttyUSBn). vanish() removes the link before it closes the master: the kernel gives
/// /dev/pts/N to the next pty anybody opens, and a driver retrying the bare path would open
/// that one (parallel ctest runs did: a test's DVL read another test's device).
class LinkedPty {
 public:
  explicit LinkedPty(const std::string& name)
      : dir_(temp_dir(name)), link_(dir_ / "tty"), pty_(std::make_unique<Pty>()) {
    fs::create_symlink(pty_->slave_path(), link_);
  }
  ~LinkedPty() {
    vanish();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  LinkedPty(const LinkedPty&) = delete;
  LinkedPty& operator=(const LinkedPty&) = delete;

  std::string path() const { return link_.string(); }
  Pty& pty() { return *pty_; }
  /// The device is gone: no link, master closed.
  void vanish() {
    std::error_code ec;
    fs::remove(link_, ec);
    pty_.reset();
  }
  /// The device is back: a new pty behind the same link.
  void come_back() {
    pty_ = std::make_unique<Pty>();
    repoint_symlink(link_, pty_->slave_path());
  }

 private:
  fs::path dir_, link_;
  std::unique_ptr<Pty> pty_;
};

std::string missing_device() { return "/dev/sbnav-no-such-tty-" + std::to_string(::getpid()); }

// --- DeviceLink alone -------------------------------------------------------------------------

/// A DeviceLink on an io_context thread of its own; calls go through post(), as the link
/// requires.
class LinkRunner {
 public:
  explicit LinkRunner(drivers::io::LinkConfig cfg)
      : work_(io_.get_executor()),
        link_(
            io_, std::move(cfg),
            [this](std::string_view b) {
              std::lock_guard<std::mutex> lock(m_);
              in_.append(b);
              cv_.notify_all();
            },
            nullptr),
        thread_([this] { io_.run(); }) {}
  ~LinkRunner() {
    on_io([this] { link_.stop(); });
    work_.reset();
    thread_.join();
  }
  template <class F>
  auto on_io(F f) -> decltype(f()) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }
  drivers::io::DeviceLink& link() { return link_; }
  /// Waits until `n` bytes came in and returns them.
  std::string wait_in(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait_for(lock, timeout, [&] { return in_.size() >= n; });
    return in_;
  }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::mutex m_;
  std::condition_variable cv_;
  std::string in_;
  drivers::io::DeviceLink link_;
  std::thread thread_;
};

drivers::io::LinkConfig serial_config(const std::string& device, unsigned baud) {
  drivers::io::LinkConfig c;
  c.device = device;
  c.baud = baud;
  c.backoff_initial_s = 0.05;
  c.backoff_max_s = 0.2;
  return c;
}

// Every standard rate from 1200 to 4 000 000 baud is set on the line (a pty keeps the termios
// it is given), in raw 8N1 mode.
TEST(SerialLink, evologics_pd6_link_sets_every_standard_baud_rate_on_a_pty_in_raw_8n1) {
  const std::vector<std::pair<unsigned, speed_t>> rates = {
      {1200, B1200},     {2400, B2400},     {4800, B4800},     {9600, B9600},
      {19200, B19200},   {38400, B38400},   {57600, B57600},   {115200, B115200},
      {230400, B230400}, {460800, B460800}, {921600, B921600}, {4000000, B4000000}};
  for (const auto& [baud, speed] : rates) {
    Pty pty;
    LinkRunner r(serial_config(pty.slave_path(), baud));
    ASSERT_TRUE(r.on_io([&] {
      r.link().start();  // the serial open is synchronous
      return r.link().connected();
    })) << baud
        << ": " << r.on_io([&] { return r.link().last_error(); });
    const auto t = slave_termios(pty.slave_path());
    ASSERT_TRUE(t) << baud;
    expect_raw_8n1(*t, speed, std::to_string(baud) + " baud");
    EXPECT_EQ(r.on_io([&] { return r.link().counters().connect_failures; }), 0u) << baud;
  }
}

// Raw mode both ways: CR, LF, NUL and 0xff pass unchanged (no CR->LF, no LF->CRLF, no echo),
// and the counters count every byte.
TEST(SerialLink, evologics_pd6_link_passes_every_byte_unchanged_both_ways) {
  Pty pty;
  LinkRunner r(serial_config(pty.slave_path(), 19200));
  ASSERT_TRUE(r.on_io([&] {
    r.link().start();
    return r.link().connected();
  }));
  std::string down;  // device -> host
  for (int i = 0; i < 256; ++i) down.push_back(static_cast<char>(i));
  down += "\r\n\r\r\n\n+++AT:2:OK\r\n";
  pty.write(down);
  EXPECT_EQ(r.wait_in(down.size(), 3s), down);
  const std::string up = std::string("+++AT?T\r", 8) + std::string("\n\0\xff\r\n", 5);
  ASSERT_TRUE(r.on_io([&] { return r.link().write(up); }));
  std::string got;
  for (int i = 0; i < 50 && got.size() < up.size(); ++i) got += pty.read_some(100ms);
  EXPECT_EQ(got, up);
  EXPECT_EQ(r.on_io([&] { return r.link().counters().bytes_in; }), down.size());
  EXPECT_EQ(r.on_io([&] { return r.link().counters().bytes_out; }), up.size());
}

// The master closed: the link sees the hang-up (EOF or EIO, racing in the kernel: one message),
// reports it (disconnects, last_error), refuses writes, and its next attempt finds no device.
TEST(SerialLink, evologics_pd6_link_reports_the_hang_up_and_the_vanished_device) {
  LinkedPty dev("hangup");
  const std::string path = dev.path();
  drivers::io::LinkConfig cfg = serial_config(path, 9600);
  cfg.backoff_initial_s = 0.5;
  cfg.backoff_max_s = 1.0;
  LinkRunner r(cfg);
  ASSERT_TRUE(r.on_io([&] {
    r.link().start();
    return r.link().connected();
  }));
  dev.vanish();
  for (int i = 0; i < 100 && r.on_io([&] { return r.link().connected(); }); ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(r.on_io([&] { return r.link().connected(); }));
  EXPECT_EQ(r.on_io([&] { return r.link().counters().disconnects; }), 1u);
  EXPECT_EQ(r.on_io([&] { return r.link().last_error(); }), path + " hung up or was removed");
  EXPECT_FALSE(r.on_io([&] { return r.link().write("AT?T\r"); }));
  EXPECT_EQ(r.on_io([&] { return r.link().counters().writes_refused; }), 1u);
  std::this_thread::sleep_for(700ms);  // the retry after 0.5 s
  EXPECT_EQ(r.on_io([&] { return r.link().counters().connect_failures; }), 1u);
  EXPECT_EQ(r.on_io([&] { return r.link().last_error(); }),
            "cannot open " + path + ": No such file or directory");
  EXPECT_DOUBLE_EQ(r.on_io([&] { return r.link().backoff_s(); }), 1.0);
}

// Two links on one device: the second is refused ("in use", retrying with back-off) and the
// first keeps every byte; when the first lets go, the second gets the device.
TEST(SerialLink, evologics_pd6_second_link_on_a_device_is_refused_not_sharing_its_bytes) {
  Pty pty;
  auto first = std::make_unique<LinkRunner>(serial_config(pty.slave_path(), 9600));
  LinkRunner second(serial_config(pty.slave_path(), 9600));
  ASSERT_TRUE(first->on_io([&] {
    first->link().start();
    return first->link().connected();
  }));
  EXPECT_FALSE(second.on_io([&] {
    second.link().start();
    return second.link().connected();
  }));
  EXPECT_EQ(second.on_io([&] { return second.link().last_error(); }),
            "cannot open " + pty.slave_path() + ": in use by another program (locked)");
  const std::string bytes = ":SA, -2.50, +1.25,338.00\r\n";
  pty.write(bytes);
  EXPECT_EQ(first->wait_in(bytes.size(), 3s), bytes);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(second.wait_in(1, 1ms), "");
  first.reset();  // stops and closes: the lock goes with the descriptor
  for (int i = 0; i < 100 && !second.on_io([&] { return second.link().connected(); }); ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(second.on_io([&] { return second.link().connected(); }));
  pty.write(bytes);
  EXPECT_EQ(second.wait_in(bytes.size(), 3s), bytes);
  EXPECT_GE(second.on_io([&] { return second.link().counters().connect_failures; }), 1u);
}

// A baud rate Boost.Asio cannot set is bad configuration: refused when the link is made, with
// the rate in the message, not retried forever as a device failure.
TEST(SerialLink, evologics_pd6_link_refuses_a_non_standard_baud_rate_with_its_value) {
  boost::asio::io_context io;
  try {
    drivers::io::DeviceLink link(io, serial_config("/dev/ttyUSB0", 123456), nullptr, nullptr);
    FAIL() << "baud 123456 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("baud rate 123456"), std::string::npos) << e.what();
  }
}

// A regular file is no serial device: the error says so, attempts back off, no crash.
TEST(SerialLink, evologics_pd6_link_reports_a_file_that_is_not_a_tty) {
  const fs::path dir = temp_dir("notatty");
  const fs::path file = dir / "plain_file";
  std::ofstream(file) << "not a terminal\n";
  {
    LinkRunner r(serial_config(file.string(), 9600));
    r.on_io([&] {
      r.link().start();
      return 0;
    });
    std::this_thread::sleep_for(600ms);
    const std::string why = r.on_io([&] { return r.link().last_error(); });
    EXPECT_NE(why.find(file.string()), std::string::npos) << why;
    EXPECT_NE(why.find("not a serial device"), std::string::npos) << why;
    const auto failures = r.on_io([&] { return r.link().counters().connect_failures; });
    EXPECT_GE(failures, 3u);  // 0, 50, 150, 350, 550 ms
    EXPECT_LE(failures, 7u);  // backing off, not spinning
    EXPECT_FALSE(r.on_io([&] { return r.link().connected(); }));
    EXPECT_DOUBLE_EQ(r.on_io([&] { return r.link().backoff_s(); }), 0.2);
  }
  fs::remove_all(dir);
}

// --- DVL (PD6) over a pty ---------------------------------------------------------------------

// One hand-written PD6 ensemble: pitch -2.50 deg, roll +1.25 deg, heading 338.00 deg, depth
// 35.5 m, bottom track (ship frame) 0.150 m/s starboard, 1.200 m/s forward, -0.030 m/s normal
// (towards the bottom), altitude 12.50 m, at 2024-05-17 12:34:56 + k tenths of a second.
std::string pd6_ensemble(int k, bool bottom_lock = true) {
  char ts[32];
  std::snprintf(ts, sizeof ts, "240517123%03d", 456 + k / 10);  // mmss up to 56 + k/10
  char b[512];
  std::snprintf(b, sizeof b,
                ":SA, -2.50, +1.25,338.00\r\n"
                ":TS,%s%02d,35.0,+10.0,   35.5,1500.0,  0\r\n"
                ":BI, +0150, +1200,  -030,   +00,A\r\n"
                ":BS,%s\r\n"
                ":BE,  -305, +1057,  -030,A\r\n"
                ":BD,       +0.00,       +0.00,       +0.00,  12.50,  0.00\r\n",
                ts, (k % 10) * 10,
                bottom_lock ? " +0150, +1200,  -030,A" : "-32768,-32768,-32768,V");
  return b;
}
std::int64_t pd6_stamp_ns(int k) {
  std::tm tm{};
  tm.tm_year = 124;
  tm.tm_mon = 4;
  tm.tm_mday = 17;
  tm.tm_hour = 12;
  tm.tm_min = 34;
  tm.tm_sec = 56;
  return static_cast<std::int64_t>(::timegm(&tm)) * 1'000'000'000 + k * 100'000'000LL;
}

class SerialPd6 : public DvlOutputsTest {
 protected:
  void SetUp() override { open("serial_pd6_test"); }
  std::string yaml(const std::string& device, const std::string& extra = "") const {
    return "vehicle: auv1\nns: " + ns_ + "\ndevice: " + device +
           "\nstamp_source: device\nhealth_period_s: 0.1\nbackoff_initial_s: 0.1\n"
           "backoff_max_s: 0.4\n" +
           extra;
  }
  std::string who() const { return "dvl/" + ns_ + "/auv1"; }
  std::uint64_t count(const std::string& name) { return health_->counter(who(), name).value_or(0); }
};

// PD6 over the pty at 115200 baud: every ensemble gives DvlVelocity, Attitude and Depth with
// the sentence's values and the :TS stamp; one without bottom lock is published not valid
// with zero speeds; garbage between ensembles is counted and loses no ensemble; every byte
// written arrives (link.bytes_in).
TEST_F(SerialPd6, pd6_ensembles_over_a_pty_publish_velocity_attitude_depth_with_their_values) {
  Pty pty;
  Running dvl(drivers::pd6::make_component(), yaml(pty.slave_path(), "baud: 115200\n"));
  ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 1, 5s)) << health_->last_error(who());
  const auto t = slave_termios(pty.slave_path());
  ASSERT_TRUE(t);
  expect_raw_8n1(*t, B115200, "dvl line");

  constexpr int kEnsembles = 12;
  constexpr int kNoLock = 7;
  const std::string garbage = "garbage\r\n:XX,1,2\r\n:BS,+1,+2\r\n";
  std::size_t written = 0;
  for (int k = 0; k < kEnsembles; ++k) {
    const std::string e = pd6_ensemble(k, k != kNoLock);
    if (k % 3 == 1) {
      for (std::size_t i = 0; i < e.size(); i += 7) pty.write(e.substr(i, 7));  // split reads
    } else {
      pty.write(e);
    }
    written += e.size();
    if (k == 4) {
      pty.write(garbage);
      written += garbage.size();
    }
  }
  ASSERT_EQ(wait_dvl(kEnsembles, 10s), static_cast<std::size_t>(kEnsembles));
  att_.wait([](const auto& v) { return v.size() >= kEnsembles; }, 3s);
  depth_.wait([](const auto& v) { return v.size() >= kEnsembles; }, 3s);
  const auto v = dvl_.all();
  const auto a = att_.all();
  const auto d = depth_.all();
  ASSERT_EQ(a.size(), static_cast<std::size_t>(kEnsembles));
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kEnsembles));
  for (int k = 0; k < kEnsembles; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_EQ(v[i].stamp_ns(), pd6_stamp_ns(k)) << k;
    EXPECT_EQ(a[i].stamp_ns(), pd6_stamp_ns(k)) << k;
    EXPECT_EQ(d[i].stamp_ns(), pd6_stamp_ns(k)) << k;
    if (k == kNoLock) {
      EXPECT_FALSE(v[i].valid());
      EXPECT_EQ(v[i].vx_mps(), 0.0);
      EXPECT_EQ(v[i].vy_mps(), 0.0);
      EXPECT_EQ(v[i].vz_mps(), 0.0);
    } else {
      EXPECT_TRUE(v[i].valid()) << k;
      EXPECT_NEAR(v[i].vx_mps(), 1.200, 1e-12) << k;  // longitudinal: forward
      EXPECT_NEAR(v[i].vy_mps(), 0.150, 1e-12) << k;  // transverse: starboard
      EXPECT_NEAR(v[i].vz_mps(), 0.030, 1e-12) << k;  // normal -0.030 up: 0.030 down
    }
    EXPECT_NEAR(v[i].bottom_range_m(), 12.5, 1e-12) << k;
    EXPECT_NEAR(a[i].heading_rad(), 338.0 * kDegToRad, 1e-12) << k;
    EXPECT_NEAR(a[i].pitch_rad(), -2.5 * kDegToRad, 1e-12) << k;
    EXPECT_NEAR(a[i].roll_rad(), 1.25 * kDegToRad, 1e-12) << k;
    EXPECT_NEAR(d[i].depth_m(), 35.5, 1e-12) << k;
  }
  ASSERT_TRUE(health_->wait_counter(who(), "link.bytes_in", written, 3s))
      << count("link.bytes_in") << " of " << written;
  EXPECT_EQ(count("link.bytes_in"), written);
  EXPECT_EQ(count("published"), static_cast<std::uint64_t>(kEnsembles));
  EXPECT_EQ(count("no_bottom_lock"), 1u);
  EXPECT_GE(count("pd6.garbage"), 1u);
  EXPECT_GE(count("pd6.unknown_sentence"), 1u);
  EXPECT_GE(count("pd6.bad_field_count"), 1u);
  EXPECT_EQ(count("link.connect_failures"), 0u);
  EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kDegraded));
}

// The DVL vanishes (master closed, its link removed): the driver reports the disconnection,
// keeps trying with back-off (Health error with the path and the reason), publishes nothing
// made up, and stops cleanly.
TEST_F(SerialPd6, pd6_device_closed_gives_reported_reconnect_attempts_and_no_crash) {
  LinkedPty dev("dvl_closed");
  const std::string path = dev.path();
  Running dvl(drivers::pd6::make_component(), yaml(path));
  ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 1, 5s)) << health_->last_error(who());
  dev.pty().write(pd6_ensemble(0) + pd6_ensemble(1));
  ASSERT_EQ(wait_dvl(2, 5s), 2u);
  dev.vanish();
  ASSERT_TRUE(health_->wait_counter(who(), "link.connect_failures", 3, 5s))
      << health_->last_error(who());
  EXPECT_EQ(count("link.disconnects"), 1u);
  EXPECT_EQ(count("link.connected"), 0u);
  EXPECT_EQ(count("link.connects"), 1u);
  EXPECT_GE(count("link.backoff_ms"), 400u);  // 100, 200, then the 400 ms cap
  EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kError));
  const std::string why = health_->last_error(who());
  EXPECT_NE(why.find("not connected"), std::string::npos) << why;
  EXPECT_NE(why.find("cannot open " + path), std::string::npos) << why;
  EXPECT_NE(why.find("retry in"), std::string::npos) << why;
  EXPECT_EQ(dvl_.all().size(), 2u);
  const auto t0 = std::chrono::steady_clock::now();
  dvl.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
}

// A device behind a symlink (as /dev/serial/by-id/...) that comes back on a new pty: the
// driver reconnects by itself and publishes again, nothing of the old line carried over.
TEST_F(SerialPd6, pd6_device_behind_a_symlink_comes_back_on_a_new_pty) {
  LinkedPty dev("comeback");
  {
    Running dvl(drivers::pd6::make_component(), yaml(dev.path()));
    ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 1, 5s)) << health_->last_error(who());
    const std::string e = pd6_ensemble(0);
    dev.pty().write(e + e.substr(0, 40));  // the next ensemble cut short by the disconnection
    ASSERT_EQ(wait_dvl(1, 5s), 1u);
    dev.vanish();
    ASSERT_TRUE(health_->wait_counter(who(), "link.connect_failures", 1, 5s));
    dev.come_back();
    ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 2, 5s)) << health_->last_error(who());
    dev.pty().write(pd6_ensemble(1) + pd6_ensemble(2));
    ASSERT_EQ(wait_dvl(3, 5s), 3u);
    const auto v = dvl_.all();
    EXPECT_EQ(v[1].stamp_ns(), pd6_stamp_ns(1));
    EXPECT_EQ(v[2].stamp_ns(), pd6_stamp_ns(2));
    EXPECT_NEAR(v[2].vx_mps(), 1.2, 1e-12);
    EXPECT_EQ(count("link.disconnects"), 1u);
    ASSERT_TRUE(health_->wait_counter(who(), "published", 3, 3s));
    EXPECT_EQ(count("ensembles"), 3u);  // the cut one was dropped with the old line
    EXPECT_EQ(count("pd6.run_together"), 0u);
    EXPECT_EQ(count("missing_timing"), 0u);
    EXPECT_EQ(count("link.connected"), 1u);
    EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kNormal));
  }
}

// No such device: a clear error (the path, "No such file"), attempts backing off to the cap,
// nothing published, a clean stop.
TEST_F(SerialPd6, pd6_missing_device_gives_a_clear_error_with_backoff) {
  const std::string path = missing_device();
  Running dvl(drivers::pd6::make_component(), yaml(path));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(health_->wait_counter(who(), "link.connect_failures", 4, 5s));
  // 4 attempts need 0 + 0.1 + 0.2 + 0.4 s: back-off, not a busy loop.
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 650ms);
  std::this_thread::sleep_for(1s);
  EXPECT_LE(count("link.connect_failures"), 9u);  // 1.7 s + 1 s at most 0.4 s apart
  EXPECT_EQ(count("link.backoff_ms"), 400u);
  EXPECT_EQ(count("link.connects"), 0u);
  EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kError));
  const std::string why = health_->last_error(who());
  EXPECT_NE(why.find("cannot open " + path + ": No such file or directory"), std::string::npos)
      << why;
  EXPECT_TRUE(dvl_.all().empty());
  dvl.stop();
}

// A baud rate the serial port cannot take stops the activation with the rate in the message.
TEST_F(SerialPd6, pd6_non_standard_baud_rate_fails_activation_with_a_clear_message) {
  Pty pty;
  auto c = drivers::pd6::make_component();
  runtime::dds::Params p = runtime::dds::Params::from_text(yaml(pty.slave_path(), "baud: 123456\n"), "t");
  c->configure(p);
  try {
    c->activate();
    ADD_FAILURE() << "activated with baud 123456";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("baud rate 123456"), std::string::npos) << e.what();
  }
  c->release();
}

// --- EvoLogics modem (vehicle role) over a pty -----------------------------------------------

const std::string kKey = "00112233445566778899aabbccddeeff";
constexpr double kDatumLatDeg = 43.1;
constexpr double kDatumLonDeg = 131.9;
constexpr double kBeaconXm = 120.0;  // local NED of the beacon's reply
constexpr double kBeaconYm = -80.0;
constexpr std::int64_t kOneWayUs = 333333;

/// Plays an S2C modem in data mode on the pty's master: answers AT*SENDIM with OK and
/// DELIVEREDIM, AT?T with kOneWayUs, then delivers the beacon's reply (an authentic beacon
/// packet answering the ping's sequence, the position of kBeaconXm, kBeaconYm) as RECVIM.
class ScriptedModem {
 public:
  explicit ScriptedModem(Pty& pty)
      : pty_(pty),
        beacon_(drivers::beacon_packet::Key::from_hex(kKey), 2,
                static_cast<std::uint32_t>(utc_now_ns() / 1'000'000'000)),
        thread_([this] { run(); }) {}
  ~ScriptedModem() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  struct Ping {
    std::string data;  ///< the AT*SENDIM data bytes
    drivers::beacon_packet::Packet packet;
  };
  std::vector<Ping> pings() {
    std::lock_guard<std::mutex> lock(m_);
    return pings_;
  }
  std::uint64_t time_queries() {
    std::lock_guard<std::mutex> lock(m_);
    return time_queries_;
  }
  std::string raw() {
    std::lock_guard<std::mutex> lock(m_);
    return raw_;
  }
  std::string failure() {
    std::lock_guard<std::mutex> lock(m_);
    return failure_;
  }

 private:
  void run() {
    drivers::evologics::CommandDecoder dec;
    pty_.write("noise before the first frame\r\n");  // stray bytes: counted by the driver
    while (!stop_) {
      const std::string in = pty_.read_some(50ms);
      if (in.empty()) continue;
      {
        std::lock_guard<std::mutex> lock(m_);
        raw_ += in;
      }
      dec.feed(in, [&](const drivers::evologics::Command& c) { on_command(c); });
    }
  }

  void on_command(const drivers::evologics::Command& c) {
    if (c.name == "AT*SENDIM") {
      Ping p;
      p.data = std::string(c.data);
      if (drivers::beacon_packet::decode(c.data, drivers::beacon_packet::Key::from_hex(kKey), p.packet) !=
              drivers::beacon_packet::Verdict::kAccepted ||
          c.destination != 2 || !c.ack || !c.data_mode) {
        fail("bad ping command");
        return;
      }
      {
        std::lock_guard<std::mutex> lock(m_);
        pings_.push_back(p);
      }
      last_ping_seq_ = p.packet.sequence;
      pty_.write("+++AT*SENDIM:2:OK\r\n");
      pty_.write("+++AT:13:DELIVEREDIM,2\r\n");
    } else if (c.name == "AT?T") {
      {
        std::lock_guard<std::mutex> lock(m_);
        ++time_queries_;
      }
      pty_.write("+++AT?T:6:" + std::to_string(kOneWayUs) + "\r\n");
      drivers::beacon_packet::Packet reply;
      reply.type = drivers::beacon_packet::MessageType::kReply;
      reply.flags = drivers::beacon_packet::flags::kPositionValid;
      reply.time_ns = utc_now_ns();
      reply.ping_sequence = last_ping_seq_;
      const Geodetic g =
          LocalFrame(Geodetic{kDatumLatDeg, kDatumLonDeg, 0.0}).to_geodetic_2d({kBeaconXm, kBeaconYm});
      reply.lat_deg = g.lat_deg;
      reply.lon_deg = g.lon_deg;
      reply.depth_m = 1.5;
      reply.accuracy_m = 0.3;
      const drivers::beacon_packet::Encoded enc = beacon_.send(reply);
      drivers::evologics::InstantMessage im;
      im.source = 2;
      im.destination = 1;
      im.duration_us = 300000;
      im.rssi_db = -40;
      im.integrity = 180;
      im.data = enc.view();
      pty_.write(drivers::evologics::frame_notification(drivers::evologics::format_recvim(im), true));
    } else {
      fail("unexpected command " + std::string(c.name));
    }
  }
  void fail(const std::string& why) {
    std::lock_guard<std::mutex> lock(m_);
    if (failure_.empty()) failure_ = why;
  }

  Pty& pty_;
  drivers::beacon_packet::Sender beacon_;
  std::uint32_t last_ping_seq_ = 0;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::vector<Ping> pings_;
  std::uint64_t time_queries_ = 0;
  std::string raw_, failure_;
  std::thread thread_;
};

class SerialEvologics : public ::testing::Test {
 protected:
  void SetUp() override {
    ns_ = private_namespace();
    p_ = std::make_unique<runtime::dds::Participant>("serial_modem_test");
    health_ = std::make_unique<HealthWatch>(*p_);
    reader_ = std::make_unique<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "range"),
        [this](const msg::AcousticRange& r) { ranges_.push(r); });
  }
  std::string yaml(const std::string& device) const {
    return "role: vehicle\nvehicle: auv1\nns: " + ns_ + "\ndevice: " + device +
           "\nbaud: 19200\nown_address: 1\npeer_address: 2\nbeacon_id: 7\nperiod_s: 0.5\n"
           "reply_timeout_s: 0.45\nquery_timeout_s: 0.2\nsound_speed_mps: 1500\npsk_hex: \"" +
           kKey + "\"\ndatum_lat_deg: " + std::to_string(kDatumLatDeg) +
           "\ndatum_lon_deg: " + std::to_string(kDatumLonDeg) +
           "\nhealth_period_s: 0.1\nbackoff_initial_s: 0.1\nbackoff_max_s: 0.4\n";
  }
  std::string who() const { return "modem/" + ns_ + "/auv1"; }
  std::uint64_t count(const std::string& name) { return health_->counter(who(), name).value_or(0); }
  std::vector<msg::AcousticRange> wait_ranges(int status, std::size_t n,
                                              std::chrono::milliseconds timeout) {
    return iotest::wait_ranges(ranges_, status, n, timeout);
  }

  std::string ns_;
  std::unique_ptr<runtime::dds::Participant> p_;
  std::unique_ptr<HealthWatch> health_;
  Inbox<msg::AcousticRange> ranges_;
  std::unique_ptr<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>> reader_;
};

// Vehicle role over the pty: AT*SENDIM (CR-terminated, the serial framing) with an authentic
// ping, OK + DELIVEREDIM, AT?T, the time answer, RECVIM with the beacon's reply; each cycle
// publishes an AcousticRange with c * t, the ping's transmit time and the reply's position.
TEST_F(SerialEvologics, evologics_vehicle_ranges_over_a_pty_against_a_scripted_modem) {
  Pty pty;
  Running vehicle(drivers::evologics::make_component(), yaml(pty.slave_path()));
  ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 1, 5s)) << health_->last_error(who());
  const auto t = slave_termios(pty.slave_path());
  ASSERT_TRUE(t);
  expect_raw_8n1(*t, B19200, "modem line");
  ScriptedModem device(pty);
  const auto measured = wait_ranges(0, 3, 10s);
  ASSERT_GE(measured.size(), 3u) << "cycles " << count("cycle.cycles") << ", failure "
                                 << device.failure();
  device.stop();
  EXPECT_EQ(device.failure(), "");
  const auto pings = device.pings();
  ASSERT_GE(pings.size(), measured.size());
  const std::string raw = device.raw();
  for (const auto& p : pings) {
    // The exact bytes, CR-terminated: the serial framing (LF over TCP).
    const std::string command = "+++AT*SENDIM,24,2,ack," + p.data + "\r";
    EXPECT_NE(raw.find(command), std::string::npos);
    EXPECT_EQ(raw.find(command + "\n"), std::string::npos);
    EXPECT_EQ(p.data.size(), drivers::beacon_packet::kPingBytes);
    EXPECT_EQ(p.packet.type, drivers::beacon_packet::MessageType::kPing);
    EXPECT_EQ(p.packet.sender_id, 1);
  }
  EXPECT_NE(raw.find("+++AT?T\r"), std::string::npos);
  EXPECT_EQ(raw.find("+++AT?T\r\n"), std::string::npos);
  for (const auto& r : measured) {
    const auto ping = std::find_if(pings.begin(), pings.end(), [&](const auto& p) {
      return p.packet.time_ns == r.transmit_ns();
    });
    ASSERT_NE(ping, pings.end()) << "no ping sent at " << r.transmit_ns();
    EXPECT_EQ(r.beacon_id(), 7);
    EXPECT_FALSE(r.two_way());
    EXPECT_NEAR(r.travel_time_s(), 0.333333, 1e-12);
    EXPECT_NEAR(r.range_m(), 1500.0 * 0.333333, 1e-9);
    EXPECT_EQ(r.stamp_ns() - r.transmit_ns(), kOneWayUs * 1000);
    EXPECT_NEAR(r.beacon_x_m(), kBeaconXm, 0.02);  // 1e-7 deg steps
    EXPECT_NEAR(r.beacon_y_m(), kBeaconYm, 0.02);
    EXPECT_NEAR(r.beacon_z_m(), 1.5, 1e-3);
    EXPECT_NEAR(r.beacon_sigma_m(), 0.3, 0.005);
    EXPECT_GT(r.next_ping_ns(), r.transmit_ns());
    EXPECT_LE(r.next_ping_ns() - r.transmit_ns(), 500'000'000);
  }
  EXPECT_GE(device.time_queries(), measured.size());
  ASSERT_TRUE(health_->wait_counter(who(), "cycle.measured", measured.size(), 3s));
  EXPECT_GE(count("pkt.accepted"), measured.size());
  EXPECT_EQ(count("pkt.bad_mac"), 0u);
  EXPECT_GE(count("dec.stray_bytes"), 30u);  // the noise line
  EXPECT_EQ(count("link.connect_failures"), 0u);
}

// The modem vanishes (master closed, its link removed): Health error with the path and the reason,
// the disconnection and the failed attempts counted, cycles due meanwhile published as failed
// (status 1, NaN), no crash, a clean stop.
TEST_F(SerialEvologics, evologics_device_closed_gives_reported_reconnect_and_failed_cycles) {
  LinkedPty dev("modem_closed");
  const std::string path = dev.path();
  Running vehicle(drivers::evologics::make_component(), yaml(path));
  ASSERT_TRUE(health_->wait_counter(who(), "link.connects", 1, 5s)) << health_->last_error(who());
  {
    ScriptedModem device(dev.pty());
    ASSERT_GE(wait_ranges(0, 1, 10s).size(), 1u) << device.failure();
  }
  dev.vanish();
  ASSERT_TRUE(health_->wait_counter(who(), "link.connect_failures", 2, 5s))
      << health_->last_error(who());
  ASSERT_TRUE(health_->wait_counter(who(), "cycles_disconnected", 2, 5s));
  EXPECT_EQ(count("link.disconnects"), 1u);
  EXPECT_EQ(count("link.connected"), 0u);
  EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kError));
  const std::string why = health_->last_error(who());
  EXPECT_NE(why.find("modem " + path + " not connected"), std::string::npos) << why;
  EXPECT_NE(why.find("cannot open " + path), std::string::npos) << why;
  const auto failed = wait_ranges(1, 2, 3s);
  ASSERT_GE(failed.size(), 2u);
  for (const auto& r : failed) {
    EXPECT_TRUE(std::isnan(r.range_m()));
    EXPECT_TRUE(std::isnan(r.beacon_x_m()));
    EXPECT_GT(r.next_ping_ns(), r.transmit_ns());
  }
  const auto t0 = std::chrono::steady_clock::now();
  vehicle.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
}

// No such modem device: the error names the path, attempts back off, every cycle is reported
// failed, nothing is written anywhere.
TEST_F(SerialEvologics, evologics_missing_device_gives_a_clear_error_with_backoff) {
  const std::string path = missing_device();
  Running vehicle(drivers::evologics::make_component(), yaml(path));
  ASSERT_TRUE(health_->wait_counter(who(), "link.connect_failures", 4, 5s));
  ASSERT_TRUE(health_->wait_counter(who(), "cycles_disconnected", 2, 5s));
  EXPECT_EQ(count("link.connects"), 0u);
  EXPECT_EQ(count("link.backoff_ms"), 400u);
  EXPECT_EQ(count("link.bytes_out"), 0u);
  EXPECT_EQ(health_->state(who()).value_or(0), static_cast<int>(runtime::dds::HealthState::kError));
  const std::string why = health_->last_error(who());
  EXPECT_NE(why.find("cannot open " + path + ": No such file or directory"), std::string::npos)
      << why;
  EXPECT_TRUE(wait_ranges(0, 1, 10ms).empty());
  EXPECT_GE(wait_ranges(1, 2, 1s).size(), 2u);
}

}  // namespace
