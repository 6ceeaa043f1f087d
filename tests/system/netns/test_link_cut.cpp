// Issue 7: a host's link cut for 60 s (`ip link set ... down`) and restored; discovery, data and
// the modem driver must come back by themselves. Each scenario runs on a pair of network
// namespaces joined by a veth pair that the test creates and removes; both links are cut at
// the same instant so that the whole file takes one cut (plus start and recovery).
//
// - DDS: a DvlVelocity publisher in A (sbnav's lossless Writer, 500 Hz: its 4096-sample
//   KEEP_ALL history fills before the 10 s lease runs out) and a subscriber in B, both this
//   binary re-executed in a role. Discovery without multicast: the initial-peers profile
//   sbnav_qos_unicast.xml with the two veth addresses as peers (a temporary copy; UDPv4 only,
//   so nothing can pass through the /dev/shm the namespaces share). Measured: when each side
//   unmatches, whether the writer blocks, how soon samples flow after the restore, and what
//   the subscriber can tell about the samples it did not get. Found (Fast DDS 2.9.1): both
//   sides unmatch when the 10 s lease runs out (10.0 s); the writer's history fills after
//   8.2 s and write() blocks until the lease drops the reader (1.3-1.8 s), then succeeds with
//   no reader. The samples of the cut are gone (the unacknowledged ones are dropped with the
//   reader proxy, the later ones had no reader; volatile), and the participants meet again
//   0.1-0.5 s after the restore. Fast DDS reports no lost sample (on_sample_lost never
//   fires): the loss shows only as a jump in the writer's sequence numbers, exactly the
//   missing samples, which is what sbnav's recorder counts as lost.
// - Driver: the modem emulator (`sbnav component modem_emulator`, bind 0.0.0.0) and the beacon
//   modem driver in A, the vehicle modem driver (`sbnav component evologics`) in B ranging over the
//   veth, its ranges and Health logged in B by this binary. Every cycle due during the cut must
//   be published as failed (status 1), no range may be made up, the driver must notice the
//   dead TCP peer (dead_peer_timeout_s) and range again after the restore. Found: the TCP
//   connection survives a 60 s cut (Linux retransmits for ~15 min; the local "no route to
//   host" keeps the retransmissions frequent, RFC 6069), so without dead_peer_timeout_s the
//   driver showed the link as connected throughout and the pings queued during the cut
//   reached the modem all at once after the restore. With it (10 s) the link is dropped
//   ~11 s into the cut and measured ranges resume ~5 s after the restore (back-off).
//
// The cut lasts SBNAV_LINK_CUT_S seconds (default 60; shorter only for trying things out);
// SBNAV_LINK_DEAD_PEER_S sets the vehicle driver's dead_peer_timeout_s (default 10; 0: off),
// SBNAV_LINK_KEEP_DIR keeps the logs and parameter files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "drivers/io/io_test_util.hpp"
#include "support/process.hpp"
#include "support/child.hpp"
#include "support/netns_pair.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace {
using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace dds = eprosima::fastdds::dds;
using nlohmann::json;
using sbnav::iotest::utc_now_ns;

constexpr int kExitNotDiscovered = 3;
constexpr double kDdsRateHz = 500.0;
constexpr double kPeriodS = 2.0;            // vehicle ranging cycle
constexpr double kDeadPeerTimeoutS = 10.0;  // the driver's default, written out
// AUV still at (0, 0, 50 m), ASV still at (300, 400, 0): the only true range.
const double kTrueRangeM = std::sqrt(300.0 * 300.0 + 400.0 * 400.0 + 50.0 * 50.0);
const std::string kKey = "00112233445566778899aabbccddeeff";

std::atomic<bool> g_stop{false};
void on_stop_signal(int) { g_stop = true; }

/// One JSON object per line on stdout (the parent reads the child's log), flushed at once.
void emit(const json& j) {
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  std::fputs((j.dump() + "\n").c_str(), stdout);
  std::fflush(stdout);
}

// --- roles (child processes inside the namespaces) ------------------------------------------

/// Publisher: once a reader matched, DvlVelocity k (stamp_ns = k) at `rate_hz` until SIGTERM,
/// through sbnav's Writer (retries while the history is full). Reports every 0.5 s, and how
/// long single writes blocked.
int run_dds_pub(const std::string& topic, double rate_hz) {
  sbnav::runtime::dds::Participant p("link_cut_pub");
  sbnav::runtime::dds::Writer<sbnav::msg::DvlVelocity, sbnav::msg::DvlVelocityPubSubType> w(p, topic);
  if (!w.wait_for_readers(1, 30s)) {
    emit({{"error", "no reader in 30 s"}});
    return kExitNotDiscovered;
  }
  const auto step = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  auto next_report = next;
  std::int64_t k = 0;
  double max_write_s = 0.0, blocked_total_s = 0.0;
  std::int64_t slow_writes = 0;  // writes longer than 100 ms: blocked on a full history
  std::int64_t max_write_end_ns = 0;
  sbnav::msg::DvlVelocity d;
  d.valid(true);
  while (!g_stop) {
    d.stamp_ns(k);
    d.vx_mps(1e-3 * static_cast<double>(k));
    const auto t0 = std::chrono::steady_clock::now();
    try {
      w.write(d, &g_stop);
    } catch (const sbnav::runtime::dds::DdsError&) {
      break;  // stopped while blocked: this sample was not published
    }
    const double dt_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt_s > 0.1) {
      ++slow_writes;
      blocked_total_s += dt_s;
    }
    if (dt_s > max_write_s) {
      max_write_s = dt_s;
      max_write_end_ns = utc_now_ns();
    }
    ++k;
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_report) {
      emit({{"t_ns", utc_now_ns()},
            {"published", w.published()},
            {"matched", w.matched()},
            {"blocked", w.blocked()},
            {"max_write_s", max_write_s}});
      next_report = now + 500ms;
    }
    next += step;
    if (next < now) next = now;  // after a block: go on at the rate, no burst
    std::this_thread::sleep_until(next);
  }
  const bool acked = w.wait_for_acknowledgments(10s);
  emit({{"final", true},
        {"published", w.published()},
        {"acknowledged", acked},
        {"matched", w.matched()},
        {"blocked", w.blocked()},
        {"slow_writes", slow_writes},
        {"blocked_total_s", blocked_total_s},
        {"max_write_s", max_write_s},
        {"max_write_end_ns", max_write_end_ns}});
  return 0;
}

/// Subscriber with Fast DDS's own listener: every gap in the payload counter k and in the
/// writer's sequence numbers, matches, liveliness and Fast DDS's sample-lost status.
class SubListener : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* r) override {
    sbnav::msg::DvlVelocity d;
    dds::SampleInfo info;
    while (r->take_next_sample(&d, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t k = d.stamp_ns();
      const std::int64_t seq = info.sample_identity.sequence_number().to64long();
      std::lock_guard<std::mutex> lock(m_);
      const std::int64_t now_ns = utc_now_ns();
      if (received_ == 0) {
        first_k_ = k;
        first_seq_ = seq;
      } else if (k <= last_k_) {
        ++out_of_order_;
      } else if (k > last_k_ + 1) {
        missing_ += k - last_k_ - 1;
        missing_seq_ += seq - last_seq_ - 1;
        emit({{"gap_from_k", last_k_ + 1},
              {"gap_to_k", k - 1},
              {"seq_gap", seq - last_seq_ - 1},
              {"last_rx_ns", last_rx_ns_},
              {"t_ns", now_ns}});
      }
      if (k > last_k_) {
        last_k_ = k;
        last_seq_ = seq;
      }
      ++received_;
      last_rx_ns_ = now_ns;
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    emit(
        {{"matched", s.current_count}, {"change", s.current_count_change}, {"t_ns", utc_now_ns()}});
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
    std::lock_guard<std::mutex> lock(m_);
    sample_lost_ = s.total_count;
    emit({{"sample_lost_total", s.total_count}, {"t_ns", utc_now_ns()}});
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    emit({{"alive", s.alive_count}, {"not_alive", s.not_alive_count}, {"t_ns", utc_now_ns()}});
  }
  json status(bool final) const {
    std::lock_guard<std::mutex> lock(m_);
    return {{"t_ns", utc_now_ns()},
            {"received", received_},
            {"first_k", first_k_},
            {"first_seq", first_seq_},
            {"last_k", last_k_},
            {"last_seq", last_seq_},
            {"missing", missing_},
            {"missing_seq", missing_seq_},
            {"out_of_order", out_of_order_},
            {"sample_lost_total", sample_lost_},
            {"last_rx_ns", last_rx_ns_},
            {"final", final}};
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  mutable std::mutex m_;
  std::int64_t received_ = 0, first_k_ = -1, first_seq_ = -1, last_k_ = -1, last_seq_ = 0;
  std::int64_t missing_ = 0, missing_seq_ = 0, out_of_order_ = 0, last_rx_ns_ = 0;
  std::int32_t sample_lost_ = 0;
};

int run_dds_sub(const std::string& topic) {
  sbnav::runtime::dds::Participant p("link_cut_sub");
  SubListener listener;
  dds::DataReader* reader = p.subscriber()->create_datareader_with_profile(
      p.topic<sbnav::msg::DvlVelocityPubSubType>(topic), "sbnav_reliable_reader", &listener);
  if (!reader) {
    emit({{"error", "cannot create the reader"}});
    return 1;
  }
  while (!g_stop) {
    emit(listener.status(false));
    for (int i = 0; i < 5 && !g_stop; ++i) std::this_thread::sleep_for(100ms);
  }
  reader->set_listener(nullptr);
  emit(listener.status(true));
  p.subscriber()->delete_datareader(reader);
  return 0;
}

sbnav::iotest::TrueState auv(std::int64_t) { return {0.0, 0.0, 50.0, 0.0, 0.0}; }
sbnav::iotest::TrueState asv(std::int64_t) { return {300.0, 400.0, 0.0, 0.0, 0.0}; }

/// GroundTruth of auv1 and asv1 and GnssFix of asv1 at 10 Hz until SIGTERM.
int run_truth(const std::string& ns) {
  sbnav::runtime::dds::Participant p("link_cut_truth");
  sbnav::iotest::TruthPublisher truth(p, ns, {{"auv1", auv}, {"asv1", asv}}, "asv1");
  while (!g_stop) std::this_thread::sleep_for(100ms);
  return 0;
}

/// Every AcousticRange of auv1 and every Health of `health_name`, one JSON line each.
int run_range_log(const std::string& ns, const std::string& health_name) {
  sbnav::runtime::dds::Participant p("link_cut_ranges");
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  sbnav::runtime::dds::Reader<sbnav::msg::AcousticRange, sbnav::msg::AcousticRangePubSubType> ranges(
      p, sbnav::runtime::dds::topic_name(ns, "auv1", "range"), [&](const sbnav::msg::AcousticRange& r) {
        emit({{"range",
               {{"status", r.status()},
                {"stamp_ns", r.stamp_ns()},
                {"transmit_ns", r.transmit_ns()},
                {"next_ping_ns", r.next_ping_ns()},
                {"range_m", finite(r.range_m())},
                {"rx_ns", utc_now_ns()}}}});
      });
  sbnav::runtime::dds::Reader<sbnav::msg::Health, sbnav::msg::HealthPubSubType> health(
      p, "rt/sbnav/health", [&](const sbnav::msg::Health& h) {
        if (h.component_name().to_string() != health_name) return;
        json c = json::object();
        for (const auto& x : h.counters()) c[x.name().to_string()] = x.value();
        emit({{"health",
               {{"t_ns", utc_now_ns()},
                {"state", h.state()},
                {"last_error", h.last_error().to_string()},
                {"counters", c}}}});
      });
  while (!g_stop) std::this_thread::sleep_for(100ms);
  return 0;
}

// --- processes, namespaces, files -------------------------------------------------------------

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

using sbnav::test::Child;

/// The JSON lines of a child's log (others, such as Fast DDS's own messages, skipped).
std::vector<json> json_lines(const Child& c) {
  std::vector<json> out;
  std::istringstream in(c.output());
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '{') continue;
    json j = json::parse(line, nullptr, false);
    if (!j.is_discarded()) out.push_back(std::move(j));
  }
  return out;
}

using sbnav::test::NetnsPair;

/// A fresh temporary folder, removed whichever way the test ends.
class TempDir {
 public:
  TempDir() : path_(sbnav::test::fresh_temp_dir("sbnav_link_cut", "t")) {}
  ~TempDir() {
    if (std::getenv("SBNAV_LINK_KEEP_DIR")) {
      std::cout << "kept " << path_ << std::endl;
      return;
    }
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string unicast_profile_source() {
  return std::string(SBNAV_SOURCE_DIR) + "/components/runtime/dds/qos/sbnav_qos_unicast.xml";
}

/// The initial-peers profile with `peers` instead of its one loopback peer.
fs::path write_peers_profile(const fs::path& dir, const std::vector<std::string>& peers) {
  std::string xml = sbnav::test::slurp(unicast_profile_source());
  const std::string from = "<locator><udpv4><address>127.0.0.1</address></udpv4></locator>";
  const auto at = xml.find(from);
  if (at == std::string::npos || xml.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << unicast_profile_source() << ": expected one initial peer " << from;
    return {};
  }
  std::string list;
  for (const auto& p : peers)
    list += "<locator><udpv4><address>" + p + "</address></udpv4></locator>";
  xml.replace(at, from.size(), list);
  const fs::path out = dir / "sbnav_qos_peers.xml";
  std::ofstream(out) << xml;
  return out;
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(200ms);
  }
  return pred();
}

double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}

/// The vehicle driver's dead_peer_timeout_s: its default, or SBNAV_LINK_DEAD_PEER_S (0 shows
/// what the driver did before it had one).
double dead_peer_timeout_s() {
  const char* s = std::getenv("SBNAV_LINK_DEAD_PEER_S");
  return s ? std::atof(s) : kDeadPeerTimeoutS;
}

/// DDS domains of this process's own: three consecutive ids.
int domain_base() { return 30 + static_cast<int>(::getpid() % 60) * 3; }

// --- the two scenarios --------------------------------------------------------------------------

/// Publisher in A, subscriber in B, initial peers = both veth addresses.
struct DdsScenario {
  DdsScenario(const NetnsPair& ns, const fs::path& dir) {
    const fs::path profile = write_peers_profile(dir, {ns.address_a(), ns.address_b()});
    const std::vector<std::pair<std::string, std::string>> env = {
        {"SBNAV_QOS_FILE", profile.string()}, {"SBNAV_DOMAIN", std::to_string(domain_base())}};
    const std::string topic = "rt/sbnav/lc" + std::to_string(::getpid()) + "/auv1/dvl";
    sub = std::make_unique<Child>(ns.in_b({self_exe(), "--link-role", "dds-sub", topic}),
                                  dir / "dds_sub.log", env);
    pub = std::make_unique<Child>(
        ns.in_a({self_exe(), "--link-role", "dds-pub", topic, std::to_string(kDdsRateHz)}),
        dir / "dds_pub.log", env);
  }
  /// The subscriber's latest status line.
  json sub_status() const {
    json last;
    for (const auto& j : json_lines(*sub))
      if (j.contains("received")) last = j;
    return last;
  }
  std::int64_t received() const {
    const json s = sub_status();
    return s.is_null() ? 0 : s["received"].get<std::int64_t>();
  }
  std::string logs() const {
    return "--- dds publisher (A):\n" + pub->output() + "\n--- dds subscriber (B):\n" +
           sub->output();
  }
  std::unique_ptr<Child> sub, pub;
};

/// Emulator + beacon driver and the truth in A; vehicle driver and its logger in B.
struct ModemScenario {
  ModemScenario(const NetnsPair& ns, const fs::path& dir) : stats(dir / "vehicle_stats.json") {
    const std::string tag = "lc" + std::to_string(::getpid());
    const std::string sbnav = SBNAV_BINARY;
    // The checked-in profile: UDPv4 to 127.0.0.1 only, so each namespace's DDS stays inside it.
    const std::string profile = unicast_profile_source();
    const std::vector<std::pair<std::string, std::string>> env_a = {
        {"SBNAV_QOS_FILE", profile}, {"SBNAV_DOMAIN", std::to_string(domain_base() + 1)}};
    const std::vector<std::pair<std::string, std::string>> env_b = {
        {"SBNAV_QOS_FILE", profile}, {"SBNAV_DOMAIN", std::to_string(domain_base() + 2)}};
    const std::string common =
        "ns: " + tag + "\npsk_hex: \"" + kKey + "\"\ndatum_lat_deg: 43.1\ndatum_lon_deg: 131.9\n";
    write_file(dir / "emulator.yaml", "ns: " + tag +
                                          "\naddresses: \"1, 2\"\nvehicles: \"auv1, asv1\"\n"
                                          "ports: \"9200, 9201\"\nbind_address: 0.0.0.0\n"
                                          "time_noise_s: 0.00005\nack_timeout_s: 1\nseed: 7\n");
    write_file(dir / "beacon.yaml", common +
                                        "role: beacon\nvehicle: asv1\nbeacon_vehicle: asv1\n"
                                        "host: 127.0.0.1\nport: 9201\nown_address: 2\n"
                                        "peer_address: 1\nstats_file: " +
                                        (dir / "beacon_stats.json").string() + "\n");
    std::ostringstream vehicle;
    vehicle << common << "role: vehicle\nvehicle: auv1\nhost: " << ns.address_a()
            << "\nport: 9200\nown_address: 1\npeer_address: 2\nbeacon_id: 7\nperiod_s: " << kPeriodS
            << "\nreply_timeout_s: 1.5\nquery_timeout_s: 0.5\nhealth_period_s: 0.5\n"
            << "dead_peer_timeout_s: " << dead_peer_timeout_s()
            << "\nstats_file: " << stats.string() << "\n";
    write_file(dir / "vehicle.yaml", vehicle.str());
    health_name = "modem/" + tag + "/auv1";
    truth = std::make_unique<Child>(ns.in_a({self_exe(), "--link-role", "truth", tag}),
                                    dir / "truth.log", env_a);
    devices = std::make_unique<Child>(
        ns.in_a({sbnav, "component", "modem_emulator", "--params", (dir / "emulator.yaml").string(),
                 "evologics", "--params", (dir / "beacon.yaml").string()}),
        dir / "emulator_beacon.log", env_a);
    log =
        std::make_unique<Child>(ns.in_b({self_exe(), "--link-role", "range-log", tag, health_name}),
                                dir / "ranges.log", env_b);
    vehicle_driver = std::make_unique<Child>(
        ns.in_b({sbnav, "component", "evologics", "--params", (dir / "vehicle.yaml").string()}),
        dir / "vehicle.log", env_b);
  }
  std::vector<json> ranges() const {
    std::vector<json> out;
    for (const auto& j : json_lines(*log))
      if (j.contains("range")) out.push_back(j["range"]);
    return out;
  }
  std::vector<json> health() const {
    std::vector<json> out;
    for (const auto& j : json_lines(*log))
      if (j.contains("health")) out.push_back(j["health"]);
    return out;
  }
  std::size_t measured_after(std::int64_t t_ns) const {
    std::size_t n = 0;
    for (const auto& r : ranges())
      n += r["status"] == 0 && r["transmit_ns"].get<std::int64_t>() >= t_ns;
    return n;
  }
  std::string logs() const {
    return "--- emulator + beacon (A):\n" + devices->output() + "\n--- vehicle (B):\n" +
           vehicle_driver->output() + "\n--- truth (A):\n" + truth->output();
  }
  fs::path stats;
  std::string health_name;
  std::unique_ptr<Child> truth, devices, log, vehicle_driver;
};

std::uint64_t counter(const json& health, const std::string& name) {
  const json& c = health["counters"];
  return c.contains(name) ? c[name].get<std::uint64_t>() : 0;
}

int cut_seconds() {
  const char* s = std::getenv("SBNAV_LINK_CUT_S");
  const int v = s ? std::atoi(s) : 60;
  return v > 0 ? v : 60;
}

// --- tests ------------------------------------------------------------------------------------

// Both scenarios at once, each on its own pair of namespaces, the two links cut at the same
// instant for 60 s and restored.
TEST(LinkCut, dds_and_the_modem_driver_resume_by_themselves_after_the_link_is_cut_for_60_s) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (ip netns add, veth)";
  NetnsPair dds_ns("lc", "10.201.1", 1), modem_ns("lc", "10.201.2", 2);
  if (const std::string why = dds_ns.create(); !why.empty())
    GTEST_SKIP() << "network namespaces unavailable: " << why;
  ASSERT_EQ(modem_ns.create(), "");
  for (const auto& n : {dds_ns.a(), dds_ns.b()}) {
    const auto route = sbnav::test::run_command("ip netns exec " + n + " ip route get 239.255.0.1");
    ASSERT_NE(route.status, 0) << n << " has a multicast route: " << route.output;
  }
  const TempDir tmp;
  DdsScenario net(dds_ns, tmp.path());
  ModemScenario modem(modem_ns, tmp.path());

  // Both flowing: DDS samples for a while, three measured ranges.
  ASSERT_TRUE(wait_until([&] { return net.received() > 1000; }, 40s)) << net.logs();
  ASSERT_TRUE(wait_until([&] { return modem.measured_after(0) >= 3; }, 40s)) << modem.logs() << "\n"
                                                                             << net.logs();

  const int cut_s = cut_seconds();
  // Each cut and restore is a window, [before the first `ip link set`, after the second].
  const std::int64_t cut_ns = utc_now_ns();
  ASSERT_EQ(dds_ns.set_link(false), "");
  ASSERT_EQ(modem_ns.set_link(false), "");
  const std::int64_t cut_done_ns = utc_now_ns();
  const std::int64_t received_at_cut = net.received();
  std::this_thread::sleep_for(std::chrono::seconds(cut_s));
  // The restore instant is taken before the first link comes up: the DDS pair may meet again
  // while the second `ip link set` still runs, and an instant taken after both would then
  // miss that rematch (it failed once so).
  const std::int64_t restore_ns = utc_now_ns();
  ASSERT_EQ(dds_ns.set_link(true), "");
  ASSERT_EQ(modem_ns.set_link(true), "");
  const std::int64_t restore_done_ns = utc_now_ns();
  std::cout << "links cut in " << seconds_between(cut_ns, cut_done_ns) << " s, restored in "
            << seconds_between(restore_ns, restore_done_ns) << " s" << std::endl;

  // Data again, each within 30 s of the restore.
  const bool dds_back = wait_until(
      [&] {
        const json s = net.sub_status();
        return !s.is_null() && s["last_rx_ns"].get<std::int64_t>() > restore_ns;
      },
      30s);
  const bool modem_back = wait_until([&] { return modem.measured_after(restore_ns) >= 1; }, 30s);
  std::this_thread::sleep_for(5s);  // a few more samples and ranges after the recovery

  // Stop in order: the publisher reports what it published once its readers acknowledged,
  // then the subscriber its totals; the vehicle driver writes its counters.
  EXPECT_EQ(net.pub->stop(SIGTERM, 20s), 0);
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(net.sub->stop(SIGTERM, 10s), 0);
  EXPECT_EQ(modem.vehicle_driver->stop(SIGINT, 10s), 0);
  modem.log->stop(SIGTERM, 5s);
  modem.devices->stop(SIGINT, 10s);
  modem.truth->stop(SIGTERM, 5s);

  // --- DDS ---
  {
    SCOPED_TRACE(net.logs());
    EXPECT_TRUE(dds_back) << "no sample within 30 s of the restore";
    json pub_final, sub_final;
    std::optional<std::int64_t> pub_unmatched_ns, sub_unmatched_ns, sub_rematched_ns;
    std::optional<std::int64_t> sample_lost_total;
    // What the writer had published by the last report a second before the cut, and by the
    // first report after it (a report every 0.5 s).
    std::int64_t published_well_before_cut = 0;
    std::optional<std::int64_t> published_after_cut;
    for (const auto& j : json_lines(*net.pub)) {
      if (j.contains("final")) pub_final = j;
      if (j.contains("published") && j.contains("t_ns") && !j.contains("final")) {
        const std::int64_t t = j["t_ns"].get<std::int64_t>();
        if (t < cut_ns - 1'000'000'000) published_well_before_cut = j["published"].get<std::int64_t>();
        if (t > cut_done_ns && !published_after_cut) published_after_cut = j["published"].get<std::int64_t>();
      }
      if (j.contains("matched") && j.contains("t_ns") && j["matched"] == 0 && !pub_unmatched_ns &&
          j["t_ns"].get<std::int64_t>() > cut_ns)
        pub_unmatched_ns = j["t_ns"].get<std::int64_t>();
    }
    std::vector<json> gaps;
    for (const auto& j : json_lines(*net.sub)) {
      if (j.contains("final") && j["final"] == true) sub_final = j;
      if (j.contains("gap_from_k")) gaps.push_back(j);
      if (j.contains("sample_lost_total") && !j.contains("received"))  // on_sample_lost fired
        sample_lost_total = j["sample_lost_total"].get<std::int64_t>();
      if (j.contains("change")) {
        const std::int64_t t = j["t_ns"].get<std::int64_t>();
        if (j["change"] == -1 && t > cut_ns && !sub_unmatched_ns) sub_unmatched_ns = t;
        if (j["change"] == 1 && t > restore_ns && !sub_rematched_ns) sub_rematched_ns = t;
      }
    }
    ASSERT_FALSE(pub_final.is_null());
    ASSERT_FALSE(sub_final.is_null());
    const std::int64_t published = pub_final["published"].get<std::int64_t>();
    const std::int64_t received = sub_final["received"].get<std::int64_t>();
    const std::int64_t missing = sub_final["missing"].get<std::int64_t>();
    // The writer waited for its reader: nothing before the first sample is missing.
    EXPECT_EQ(sub_final["first_k"], 0);
    EXPECT_EQ(sub_final["first_seq"], 1);
    EXPECT_EQ(sub_final["out_of_order"], 0);
    EXPECT_TRUE(pub_final["acknowledged"].get<bool>());
    // No silent loss: every published sample either arrived or is a counted gap, and the
    // writer's sequence numbers show the same gap (what sbnav's recorder counts as lost).
    EXPECT_EQ(received + missing, published);
    EXPECT_EQ(sub_final["missing_seq"], missing);
    // Fast DDS itself says nothing: a volatile reader that lost its writer on the lease gets a
    // new writer proxy, and no sample counts as lost.
    EXPECT_FALSE(sample_lost_total.has_value()) << *sample_lost_total;
    EXPECT_EQ(sub_final["sample_lost_total"], 0);
    // The writer may block on its full history (4096 samples at 500 Hz fill it in 8.2 s,
    // within the lease; a loaded machine publishes slower and never fills it, so whether it
    // blocked is reported below, not asserted) but never longer than until the lease drops
    // the reader.
    EXPECT_LT(pub_final["max_write_s"].get<double>(), 5.0);
    EXPECT_EQ(sub_final["last_k"], published - 1);
    // Both lost each other on the lease (10 s) and met again after the restore.
    ASSERT_TRUE(sub_unmatched_ns.has_value()) << "the subscriber never unmatched";
    ASSERT_TRUE(pub_unmatched_ns.has_value()) << "the publisher never unmatched";
    EXPECT_GT(seconds_between(cut_ns, *sub_unmatched_ns), 8.0);
    EXPECT_LT(seconds_between(cut_ns, *sub_unmatched_ns), 25.0);
    ASSERT_TRUE(sub_rematched_ns.has_value()) << "the subscriber never matched again";
    // The loss is the cut's: one gap, from samples written while the link was down. Judged by
    // when the writer wrote them, not when the reader took the last one before the gap: once
    // the reader took that one 1.2 s after the cut began (its lease ran out 10 s after that),
    // though an `ip link set` takes 12-30 ms here; a backlog in the reader, probably.
    ASSERT_EQ(gaps.size(), 1u);
    EXPECT_GT(gaps[0]["last_rx_ns"].get<std::int64_t>(), cut_ns - 1'000'000'000);
    ASSERT_TRUE(published_after_cut.has_value());
    EXPECT_GE(gaps[0]["gap_from_k"].get<std::int64_t>(), published_well_before_cut);
    EXPECT_LE(gaps[0]["gap_from_k"].get<std::int64_t>(), *published_after_cut);
    EXPECT_GT(gaps[0]["t_ns"].get<std::int64_t>(), restore_ns);
    EXPECT_GE(received_at_cut, 1000);
    std::cout << "dds: cut " << cut_s << " s; subscriber unmatched after "
              << seconds_between(cut_ns, *sub_unmatched_ns) << " s, publisher after ~"
              << seconds_between(cut_ns, *pub_unmatched_ns) << " s; rematched "
              << seconds_between(restore_ns, *sub_rematched_ns)
              << " s after the restore, first sample "
              << seconds_between(restore_ns, gaps[0]["t_ns"].get<std::int64_t>()) << " s after; "
              << "published " << published << ", received " << received << ", missing " << missing
              << " (k " << gaps[0]["gap_from_k"] << ".." << gaps[0]["gap_to_k"]
              << "), Fast DDS sample_lost " << (sample_lost_total ? *sample_lost_total : 0)
              << "; writer: longest write " << pub_final["max_write_s"] << " s, "
              << pub_final["slow_writes"] << " writes over 0.1 s, blocked "
              << pub_final["blocked_total_s"] << " s in all" << std::endl;
  }

  // --- modem driver ---
  {
    SCOPED_TRACE(modem.logs());
    EXPECT_TRUE(modem_back) << "no measured range within 30 s of the restore";
    const auto ranges = modem.ranges();
    ASSERT_FALSE(ranges.empty());
    std::size_t failed_in_cut = 0, measured_before = 0, measured_after = 0;
    std::optional<std::int64_t> first_after_ns;
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      const auto& r = ranges[i];
      const std::int64_t tx = r["transmit_ns"].get<std::int64_t>();
      if (i > 0) {
        // One range per cycle, none missing: each at or after the next ping the previous one
        // promised, and before the cycle after that.
        const std::int64_t promised = ranges[i - 1]["next_ping_ns"].get<std::int64_t>();
        EXPECT_GE(tx, promised) << i;
        EXPECT_LT(tx, promised + static_cast<std::int64_t>(kPeriodS * 1e9)) << i;
      }
      if (r["status"] == 0) {
        // Never a made-up range: every measured one is the true distance.
        ASSERT_TRUE(r["range_m"].is_number()) << r.dump();
        EXPECT_NEAR(r["range_m"].get<double>(), kTrueRangeM, 0.5) << r.dump();
        EXPECT_TRUE(tx < cut_done_ns || tx > restore_ns) << "measured across the cut: " << r.dump();
        if (tx < cut_done_ns) ++measured_before;
        if (tx > restore_ns) {
          ++measured_after;
          if (!first_after_ns) first_after_ns = r["stamp_ns"].get<std::int64_t>();
        }
      } else {
        EXPECT_EQ(r["status"], 1) << r.dump();
        EXPECT_TRUE(r["range_m"].is_null()) << r.dump();
        failed_in_cut += tx > cut_ns && tx < restore_done_ns;
      }
    }
    EXPECT_GE(measured_before, 3u);
    EXPECT_GE(measured_after, 1u);
    // Every cycle due during the cut was reported failed (a cycle every 2 s).
    const auto cycles_in_cut = static_cast<std::size_t>(cut_s / kPeriodS);
    EXPECT_GE(failed_in_cut, cycles_in_cut - 1);
    EXPECT_LE(failed_in_cut, cycles_in_cut + 1);

    // Health: the driver noticed the dead peer within its timeout, reported the error state
    // with the reason while away, and counted disconnection, failed cycles and reconnection.
    std::optional<std::int64_t> down_ns, up_ns;
    std::string error_text;
    for (const auto& h : modem.health()) {
      const std::int64_t t = h["t_ns"].get<std::int64_t>();
      if (t > cut_ns && !down_ns && counter(h, "link.connected") == 0) {
        down_ns = t;
        EXPECT_EQ(h["state"], static_cast<int>(sbnav::runtime::dds::HealthState::kError)) << h.dump();
        error_text = h["last_error"].get<std::string>();
      }
      if (t > restore_ns && !up_ns && counter(h, "link.connected") == 1) up_ns = t;
    }
    ASSERT_TRUE(down_ns.has_value()) << "the driver never noticed the cut";
    EXPECT_LT(seconds_between(cut_done_ns, *down_ns), dead_peer_timeout_s() + kPeriodS + 3.0);
    EXPECT_NE(error_text.find("not connected"), std::string::npos) << error_text;
    ASSERT_TRUE(up_ns.has_value()) << "the driver never reconnected";
    const json stats = json::parse(sbnav::test::slurp(modem.stats), nullptr, false);
    ASSERT_FALSE(stats.is_discarded()) << "no stats file " << modem.stats;
    const json& c = stats["counters"];
    EXPECT_GE(c["link.disconnects"].get<int>(), 1);
    EXPECT_GE(c["link.connects"].get<int>(), 2);
    EXPECT_GE(c["link.connect_failures"].get<int>(), 1);
    EXPECT_GE(c["cycles_disconnected"].get<int>(), 1);
    EXPECT_GE(c["cycle.delivery_timeouts"].get<int>(), 1);  // pings sent before the detection
    // The logger sees every range but those published before it matched the driver's writer
    // (volatile: the first cycle or two); the chain above shows that none is missing later.
    const std::size_t published_ranges =
        c["failed_published"].get<std::size_t>() + c["ranges_published"].get<std::size_t>();
    EXPECT_GE(published_ranges, ranges.size());
    EXPECT_LE(published_ranges, ranges.size() + 2);
    std::cout << "modem: dead peer noticed " << seconds_between(cut_ns, *down_ns)
              << " s after the cut (" << error_text << "); reconnected "
              << seconds_between(restore_ns, *up_ns)
              << " s after the restore, first measured range "
              << (first_after_ns ? seconds_between(restore_ns, *first_after_ns) : -1.0)
              << " s after; " << failed_in_cut << " failed cycles during the cut ("
              << c["cycle.delivery_timeouts"] << " delivery timeouts, " << c["cycles_disconnected"]
              << " while disconnected), " << c["link.connect_failures"] << " connect failures"
              << std::endl;
  }
}

// Bad input: a dead-peer timeout below 1 s (keepalive counts whole seconds) or negative is
// refused with the key, exit status 2.
TEST(LinkCutParams, modem_refuses_a_dead_peer_timeout_that_is_negative_or_below_one_second) {
  const TempDir tmp;
  for (const std::string v : {"0.5", "-1"}) {
    const fs::path p = tmp.path() / "bad.yaml";
    write_file(p, "role: vehicle\nvehicle: auv1\npsk_hex: \"" + kKey +
                      "\"\ndead_peer_timeout_s: " + v + "\n");
    const auto r = sbnav::test::run_command(std::string(SBNAV_BINARY) +
                                            " component evologics --params " + p.string() + " --check");
    EXPECT_EQ(r.status, 2) << v << ": " << r.output;
    EXPECT_NE(r.output.find("dead_peer_timeout_s"), std::string::npos) << r.output;
  }
  const fs::path ok = tmp.path() / "off.yaml";
  write_file(ok,
             "role: vehicle\nvehicle: auv1\npsk_hex: \"" + kKey + "\"\ndead_peer_timeout_s: 0\n");
  const auto r = sbnav::test::run_command(std::string(SBNAV_BINARY) + " component evologics --params " +
                                          ok.string() + " --check");
  EXPECT_EQ(r.status, 0) << r.output;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--link-role") {
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);
    const std::string role = argv[2];
    try {
      if (role == "dds-pub" && argc == 5) return run_dds_pub(argv[3], std::stod(argv[4]));
      if (role == "dds-sub" && argc == 4) return run_dds_sub(argv[3]);
      if (role == "truth" && argc == 4) return run_truth(argv[3]);
      if (role == "range-log" && argc == 5) return run_range_log(argv[3], argv[4]);
      std::cerr << "bad role or arguments: " << role << "\n";
    } catch (const std::exception& e) {
      std::cerr << role << ": " << e.what() << "\n";
    }
    return 1;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
