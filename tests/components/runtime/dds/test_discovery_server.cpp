// Discovery without multicast through a Fast DDS discovery server: `fast-discovery-server`
// (Debian's fastdds-tools) and sbnav processes with the profile sbnav_qos_discovery_server.xml
// (every participant a CLIENT of that server, UDPv4 only). The clients are this binary
// re-executed in a role (`--ds-role writer|reader`), so that each is a process of its own with
// nothing but the profile to find the other:
//
// - dds.discovery_server_loopback: server and clients on 127.0.0.1; with the server stopped
//   before the clients start, they do not find each other (the server is what connects them);
//   the same with ROS_DISCOVERY_SERVER and the default profile instead.
// - netns.discovery_server: two network namespaces joined by a veth pair, no multicast route,
//   the server and the writer in one, the reader in the other.
//
// The checked-in profile names 127.0.0.1:11811; the tests write a copy naming their own server
// address and port (the only difference, checked).
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/process.hpp"
#include "support/child.hpp"
#include "support/netns_pair.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace {
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// --- the client roles (child processes) -------------------------------------------------------

constexpr int kExitNotDiscovered = 3;
constexpr int kExitBadData = 4;

double sample_speed_mps(int k) { return 0.5 + 1e-3 * k; }

/// Writer: waits for one reader, sends `n` DvlVelocity samples (stamp k, speed 0.5 + k mm/s),
/// waits until they are acknowledged.
int run_writer(const std::string& topic, int n, double timeout_s) {
  sbnav::runtime::dds::Participant p("ds_writer");
  sbnav::runtime::dds::Writer<sbnav::msg::DvlVelocity, sbnav::msg::DvlVelocityPubSubType> w(p, topic);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  if (!w.wait_for_readers(1, timeout)) {
    std::cout << "writer: no reader discovered in " << timeout_s << " s" << std::endl;
    return kExitNotDiscovered;
  }
  sbnav::msg::DvlVelocity d;
  d.valid(true);
  for (int k = 0; k < n; ++k) {
    d.stamp_ns(k);
    d.vx_mps(sample_speed_mps(k));
    w.write(d);
  }
  if (!w.wait_for_acknowledgments(10s)) {
    std::cout << "writer: samples not acknowledged" << std::endl;
    return kExitBadData;
  }
  std::cout << "writer: " << n << " samples acknowledged" << std::endl;
  return 0;
}

/// Reader: expects `n` samples, each exactly as the writer makes them, in order.
int run_reader(const std::string& topic, int n, double timeout_s) {
  std::mutex m;
  std::condition_variable cv;
  int got = 0, wrong = 0;
  {
    sbnav::runtime::dds::Participant p("ds_reader");
    sbnav::runtime::dds::Reader<sbnav::msg::DvlVelocity, sbnav::msg::DvlVelocityPubSubType> r(
        p, topic, [&](const sbnav::msg::DvlVelocity& d) {
          std::lock_guard<std::mutex> lock(m);
          if (d.stamp_ns() != got || d.vx_mps() != sample_speed_mps(got)) ++wrong;
          ++got;
          cv.notify_all();
        });
    const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    if (!r.wait_for_writers(1, timeout)) {
      std::cout << "reader: no writer discovered in " << timeout_s << " s" << std::endl;
      return kExitNotDiscovered;
    }
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, 20s, [&] { return got >= n; });
  }
  std::cout << "reader: " << got << " of " << n << " samples, " << wrong << " wrong" << std::endl;
  return got == n && wrong == 0 ? 0 : kExitBadData;
}

// --- processes ------------------------------------------------------------------------------

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

using sbnav::test::Child;

/// A fresh temporary folder, removed with everything in it whichever way the test ends.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(sbnav::test::fresh_temp_dir("sbnav_ds", name)) {}
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

bool have_discovery_server() {
  return sbnav::test::run_command("command -v fast-discovery-server").status == 0;
}

std::string profile_source() {
  return std::string(SBNAV_SOURCE_DIR) +
         "/components/runtime/dds/qos/sbnav_qos_discovery_server.xml";
}

/// The checked-in profile with the server's locator replaced by address:port.
fs::path write_client_profile(const fs::path& dir, const std::string& address, int port) {
  std::string xml = sbnav::test::slurp(profile_source());
  const std::string from = "<address>127.0.0.1</address><port>11811</port>";
  const auto at = xml.find(from);
  if (at == std::string::npos || xml.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << profile_source() << ": expected one server locator " << from;
    return {};
  }
  xml.replace(at, from.size(),
              "<address>" + address + "</address><port>" + std::to_string(port) + "</port>");
  const fs::path out = dir / "sbnav_qos_discovery_server.xml";
  std::ofstream(out) << xml;
  return out;
}

/// A UDP port free on loopback now.
int free_udp_port() {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(s);
  return port;
}

/// `prefix` + argv: e.g. {"ip", "netns", "exec", NS} to run it in a namespace.
std::vector<std::string> with(std::vector<std::string> prefix,
                              const std::vector<std::string>& argv) {
  prefix.insert(prefix.end(), argv.begin(), argv.end());
  return prefix;
}

std::unique_ptr<Child> start_server(const std::vector<std::string>& prefix,
                                    const std::string& address, int port, const fs::path& log) {
  auto server = std::make_unique<Child>(
      with(prefix, {"fast-discovery-server", "-i", "0", "-l", address, "-p", std::to_string(port),
                    "-x", "sbnav_discovery_server@" + profile_source()}),
      log);
  for (int i = 0; i < 250; ++i) {
    if (server->output().find("Server is running") != std::string::npos) return server;
    if (!server->running()) break;
    std::this_thread::sleep_for(20ms);
  }
  ADD_FAILURE() << "fast-discovery-server did not start: " << server->output();
  return nullptr;
}

struct PairResult {
  int writer = -1, reader = -1;
  std::string writer_out, reader_out;
};

/// A writer and a reader client at the same time, each with its prefix (namespace).
PairResult run_pair(const std::vector<std::string>& writer_prefix,
                    const std::vector<std::string>& reader_prefix, const fs::path& dir,
                    const std::string& tag, int samples, double discovery_timeout_s) {
  const std::string topic = "rt/sbnav/ds" + std::to_string(::getpid()) + tag + "/auv1/dvl";
  const std::string n = std::to_string(samples), t = std::to_string(discovery_timeout_s);
  Child reader(with(reader_prefix, {self_exe(), "--ds-role", "reader", topic, n, t}),
               dir / (tag + "_reader.log"));
  Child writer(with(writer_prefix, {self_exe(), "--ds-role", "writer", topic, n, t}),
               dir / (tag + "_writer.log"));
  const auto limit = std::chrono::milliseconds(static_cast<long>(discovery_timeout_s * 1000)) + 40s;
  PairResult r;
  r.writer = writer.wait(limit);
  r.reader = reader.wait(limit);
  r.writer_out = writer.output();
  r.reader_out = reader.output();
  return r;
}

/// The environment every client inherits: the profile and a domain of this test's own.
void set_client_env(const fs::path& profile) {
  ::setenv("SBNAV_QOS_FILE", profile.c_str(), 1);
  ::setenv("SBNAV_DOMAIN", std::to_string(20 + (::getpid() + 11) % 190).c_str(), 1);
}

// --- tests ------------------------------------------------------------------------------------

// On one host: two clients find each other through the server and exchange every sample;
// with the server stopped before they start, neither finds the other.
TEST(DiscoveryServer, loopback_clients_meet_through_the_server_and_not_without_it) {
  if (!have_discovery_server())
    GTEST_SKIP() << "fast-discovery-server not installed (Debian package fastdds-tools)";
  const TempDir tmp("loopback");
  const fs::path& dir = tmp.path();
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  const fs::path profile = write_client_profile(dir, "127.0.0.1", port);
  ASSERT_FALSE(profile.empty());
  set_client_env(profile);
  {
    auto server = start_server({}, "127.0.0.1", port, dir / "server.log");
    ASSERT_TRUE(server);
    const PairResult r = run_pair({}, {}, dir, "with", 500, 20.0);
    EXPECT_EQ(r.writer, 0) << r.writer_out;
    EXPECT_EQ(r.reader, 0) << r.reader_out;
    EXPECT_NE(r.reader_out.find("500 of 500 samples, 0 wrong"), std::string::npos) << r.reader_out;
    server->stop(SIGINT, 5s);  // the server's own clean stop
  }
  const PairResult r = run_pair({}, {}, dir, "without", 10, 4.0);
  EXPECT_EQ(r.writer, kExitNotDiscovered) << r.writer_out;
  EXPECT_EQ(r.reader, kExitNotDiscovered) << r.reader_out;
}

// The alternative to the CLIENT profile: ROS_DISCOVERY_SERVER turns participants created from
// a SIMPLE-discovery profile (sbnav_qos.xml, the default) into clients of the listed server
// (Fast DDS 2.9 RTPSDomainImpl::clientServerEnvironmentCreationOverride); the server id is the
// position in the list (here 0, as `-i 0`).
TEST(DiscoveryServer, loopback_ros_discovery_server_variable_makes_default_profile_clients) {
  if (!have_discovery_server())
    GTEST_SKIP() << "fast-discovery-server not installed (Debian package fastdds-tools)";
  const TempDir tmp("envvar");
  const fs::path& dir = tmp.path();
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  set_client_env(std::string(SBNAV_SOURCE_DIR) + "/components/runtime/dds/qos/sbnav_qos.xml");
  ::setenv("ROS_DISCOVERY_SERVER", ("127.0.0.1:" + std::to_string(port)).c_str(), 1);
  struct Unset {
    ~Unset() { ::unsetenv("ROS_DISCOVERY_SERVER"); }
  } unset;
  {
    auto server = start_server({}, "127.0.0.1", port, dir / "server.log");
    ASSERT_TRUE(server);
    const PairResult r = run_pair({}, {}, dir, "with", 200, 20.0);
    EXPECT_EQ(r.writer, 0) << r.writer_out;
    EXPECT_EQ(r.reader, 0) << r.reader_out;
    server->stop(SIGINT, 5s);
  }
  // No multicast fallback: clients without their server stay apart.
  const PairResult r = run_pair({}, {}, dir, "without", 10, 4.0);
  EXPECT_EQ(r.writer, kExitNotDiscovered) << r.writer_out;
  EXPECT_EQ(r.reader, kExitNotDiscovered) << r.reader_out;
}

using sbnav::test::NetnsPair;

// Across two network namespaces: the server and the writer in A, the reader in B, found
// through the server at 10.199.0.1 and every sample delivered over the veth. The namespaces
// share /dev/shm, so a profile with SHM could let samples pass from A to B without touching
// the network. Fast DDS 2.9 tags its SHM locators with a 16-bit host id hashed from the
// interface addresses, which differ here, so it kept to UDP even with SHM in the profile
// (tried: the same ~230 veth bytes per sample); but that rests on a hash and on the addresses,
// so the profile has no SHM at all. UDPv4 only, the reader in B can receive through its veth
// alone: the veth's byte counter must grow by at least the samples' payload. There is no
// multicast route (checked), and without the server the clients stay apart.
TEST(DiscoveryServer, netns_clients_in_two_namespaces_meet_through_the_server_over_a_veth) {
  if (!have_discovery_server())
    GTEST_SKIP() << "fast-discovery-server not installed (Debian package fastdds-tools)";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (ip netns add, veth)";
  NetnsPair ns("ds", "10.199.0");
  if (const std::string why = ns.create_namespaces(); !why.empty())
    GTEST_SKIP() << "network namespaces unavailable: " << why;
  ASSERT_EQ(ns.connect(), "");
  for (const auto& n : {ns.a(), ns.b()}) {
    const auto route = sbnav::test::run_command("ip netns exec " + n + " ip route get 239.255.0.1");
    EXPECT_NE(route.status, 0) << n << " has a multicast route: " << route.output;
  }
  const TempDir tmp("netns");
  const fs::path& dir = tmp.path();
  constexpr int kPort = 11811;  // the namespaces' own: nothing else listens there
  const fs::path profile = write_client_profile(dir, ns.address_a(), kPort);
  ASSERT_FALSE(profile.empty());
  set_client_env(profile);
  constexpr int kSamples = 2000;
  {
    auto server = start_server(ns.in_a(), ns.address_a(), kPort, dir / "server.log");
    ASSERT_TRUE(server);
    const long long rx0 = ns.rx_bytes_b();
    const PairResult r = run_pair(ns.in_a(), ns.in_b(), dir, "with", kSamples, 20.0);
    const long long rx1 = ns.rx_bytes_b();
    EXPECT_EQ(r.writer, 0) << r.writer_out;
    EXPECT_EQ(r.reader, 0) << r.reader_out;
    EXPECT_NE(r.reader_out.find(std::to_string(kSamples) + " of " + std::to_string(kSamples) +
                                " samples, 0 wrong"),
              std::string::npos)
        << r.reader_out;
    // Each sample carries at least its 41 CDR bytes (int64, 4 doubles, a bool).
    EXPECT_GE(rx1 - rx0, 41LL * kSamples) << "rx " << rx0 << " -> " << rx1;
    std::cout << "veth rx bytes: " << rx1 - rx0 << std::endl;
    server->stop(SIGINT, 5s);
  }
  const PairResult r = run_pair(ns.in_a(), ns.in_b(), dir, "without", 10, 4.0);
  EXPECT_EQ(r.writer, kExitNotDiscovered) << r.writer_out;
  EXPECT_EQ(r.reader, kExitNotDiscovered) << r.reader_out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "--ds-role") {
    try {
      const std::string role = argv[2];
      const int n = std::stoi(argv[4]);
      const double timeout_s = std::stod(argv[5]);
      if (role == "writer") return run_writer(argv[3], n, timeout_s);
      if (role == "reader") return run_reader(argv[3], n, timeout_s);
      std::cerr << "unknown role " << role << "\n";
    } catch (const std::exception& e) {
      std::cerr << argv[2] << ": " << e.what() << "\n";
    }
    return 1;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
