// The DDS-Security profile: scripts/make-security, identity selection and diagnosis, and over
// Fast DDS that only authenticated, permitted participants read or inject ranges (AcousticRange)
// and beacon positions (GnssFix). Attackers run as separate processes: this binary started with
// --peer (see peer_main), each in its own security world (none, an untrusted CA, a stolen key
// with forged permissions), two peers per world so that the world itself is shown to work.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/security/security.hpp"

extern char** environ;

namespace {

using namespace sbnav;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace sec = sbnav::runtime::dds::security;
using Clock = std::chrono::steady_clock;
using Range = msg::AcousticRange;
using RangePST = msg::AcousticRangePubSubType;
using Fix = msg::GnssFix;
using FixPST = msg::GnssFixPubSubType;

// Samples carry their sender's marker in stamp_ns / 1e6 and their index below it.
Range make_range(int marker, int i) {
  Range r;
  r.stamp_ns(marker * 1'000'000LL + i);
  r.transmit_ns(r.stamp_ns() - 400'000'000LL);
  r.next_ping_ns(r.stamp_ns() + 10'000'000'000LL);
  r.beacon_id(marker);
  r.status(0);
  r.beacon_x_m(100.5 + i);
  r.beacon_y_m(-20.25 - i);
  r.beacon_z_m(0.5);
  r.beacon_sigma_m(1.5);
  r.travel_time_s(0.4 + 1e-3 * i);
  r.two_way(false);
  r.sound_speed_mps(1500.0);
  r.range_m(600.0 + 0.125 * i);
  return r;
}

Fix make_fix(int marker, int i) {
  Fix f;
  f.stamp_ns(marker * 1'000'000LL + i);
  f.lat_deg(43.1 + 1e-6 * i);
  f.lon_deg(131.9 - 1e-6 * i);
  f.alt_m(2.5);
  f.x_m(250.0 + i);
  f.y_m(-75.0 - 0.5 * i);
  f.fix_type(3);
  f.hdop(0.9);
  f.sigma_h_m(1.2);
  return f;
}

template <class T>
int marker_of(const T& s) {
  return static_cast<int>(s.stamp_ns() / 1'000'000LL);
}

// Every sample a reader got, from Fast DDS's threads.
template <class T, class PST>
class Collector {
 public:
  Collector(runtime::dds::Participant& p, const std::string& topic)
      : reader_(p, topic, [this](const T& s) {
          std::lock_guard<std::mutex> lock(m_);
          got_.push_back(s);
          cv_.notify_all();
        }) {}
  bool wait_for(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] { return got_.size() >= n; });
  }
  std::vector<T> samples() {
    std::lock_guard<std::mutex> lock(m_);
    return got_;
  }
  std::set<int> markers() {
    std::set<int> m;
    for (const auto& s : samples()) m.insert(marker_of(s));
    return m;
  }
  int matched() const { return reader_.matched(); }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<T> got_;
  runtime::dds::Reader<T, PST> reader_;  // last: destroyed first, before what its callback uses
};

// ---------------------------------------------------------------------------------------------
// Peer mode: `--peer [--seconds S] [--max-seconds M] [--participant NAME]...
//             [--read NAME TYPE TOPIC]... [--write NAME TYPE TOPIC MARKER COUNT]...`, TYPE range
// or gnss. One participant per NAME (runtime::dds::Participant, so the identity comes from the
// environment). COUNT > 0: wait for a reader, write COUNT samples, wait for acknowledgments;
// COUNT 0: a sample every 50 ms. Runs S seconds, and on up to M while a reader has seen no
// marker but its own process's. Prints one line per participant, reader and writer (errors
// with newlines as |).

std::string one_line(std::string s) {
  for (auto& c : s)
    if (c == '\n') c = '|';
  return s;
}

struct PeerRead {
  std::string name, type, topic;
  std::unique_ptr<Collector<Range, RangePST>> range;
  std::unique_ptr<Collector<Fix, FixPST>> fix;
  int matched_max = 0;
};
struct PeerWrite {
  std::string name, type, topic;
  int marker = 0, count = 0, next = 0;
  long long counted_ms = -1;  // COUNT samples written and acknowledged
  std::unique_ptr<runtime::dds::Writer<Range, RangePST>> range;
  std::unique_ptr<runtime::dds::Writer<Fix, FixPST>> fix;
  int matched_max = 0;
  int matched() const { return range ? range->matched() : fix ? fix->matched() : 0; }
  std::uint64_t published() const {
    return range ? range->published() : fix ? fix->published() : 0;
  }
  void write_one() {
    if (range) range->write(make_range(marker, next));
    if (fix) fix->write(make_fix(marker, next));
    ++next;
  }
};

int peer_main(int argc, char** argv) {
  double seconds = 3.0, max_seconds = 0.0;
  std::vector<std::string> names;
  std::map<std::string, std::unique_ptr<runtime::dds::Participant>> parts;  // first: destroyed last
  std::vector<PeerRead> reads;
  std::vector<PeerWrite> writes;
  auto arg = [&](int& i) -> std::string {
    if (++i >= argc) {
      std::cerr << "peer: missing argument\n";
      std::exit(2);
    }
    return argv[i];
  };
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds") {
      seconds = std::stod(arg(i));
    } else if (a == "--max-seconds") {
      max_seconds = std::stod(arg(i));
    } else if (a == "--participant") {
      names.push_back(arg(i));
    } else if (a == "--read") {
      PeerRead r;
      r.name = arg(i), r.type = arg(i), r.topic = arg(i);
      names.push_back(r.name);
      reads.push_back(std::move(r));
    } else if (a == "--write") {
      PeerWrite w;
      w.name = arg(i), w.type = arg(i), w.topic = arg(i);
      w.marker = std::stoi(arg(i)), w.count = std::stoi(arg(i));
      names.push_back(w.name);
      writes.push_back(std::move(w));
    } else {
      std::cerr << "peer: unknown argument " << a << "\n";
      return 2;
    }
  }
  for (const auto& n : names) {
    if (parts.count(n)) continue;
    try {
      parts[n] = std::make_unique<runtime::dds::Participant>(n);
      std::cout << "participant " << n << " ok" << std::endl;
    } catch (const std::exception& e) {
      parts[n] = nullptr;
      std::cout << "participant " << n << " error " << one_line(e.what()) << std::endl;
    }
  }
  for (auto& r : reads) {
    if (!parts[r.name]) continue;
    try {
      if (r.type == "range")
        r.range = std::make_unique<Collector<Range, RangePST>>(*parts[r.name], r.topic);
      if (r.type == "gnss")
        r.fix = std::make_unique<Collector<Fix, FixPST>>(*parts[r.name], r.topic);
    } catch (const std::exception& e) {
      std::cout << "reader " << r.name << " " << r.topic << " error " << one_line(e.what())
                << std::endl;
    }
  }
  for (auto& w : writes) {
    if (!parts[w.name]) continue;
    try {
      if (w.type == "range")
        w.range = std::make_unique<runtime::dds::Writer<Range, RangePST>>(*parts[w.name], w.topic);
      if (w.type == "gnss")
        w.fix = std::make_unique<runtime::dds::Writer<Fix, FixPST>>(*parts[w.name], w.topic);
    } catch (const std::exception& e) {
      std::cout << "writer " << w.name << " " << w.topic << " error " << one_line(e.what())
                << std::endl;
    }
  }
  const auto budget = std::chrono::milliseconds(static_cast<int>(seconds * 1000));
  for (auto& w : writes) {  // counted writes: to a reader, acknowledged
    if (w.count <= 0 || (!w.range && !w.fix)) continue;
    const bool matched =
        w.range ? w.range->wait_for_readers(1, budget) : w.fix->wait_for_readers(1, budget);
    w.matched_max = std::max(w.matched_max, w.matched());
    if (!matched) continue;
    const auto t0 = Clock::now();
    for (int i = 0; i < w.count; ++i) w.write_one();
    const bool acked = w.range ? w.range->wait_for_acknowledgments(budget)
                               : w.fix->wait_for_acknowledgments(budget);
    if (acked)
      w.counted_ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count();
  }
  const auto start = Clock::now();
  const auto end = start + budget;
  const auto last = start + std::chrono::milliseconds(static_cast<int>(max_seconds * 1000));
  std::set<int> own;
  for (const auto& w : writes) own.insert(w.marker);
  auto foreign_seen = [&] {
    for (auto& r : reads) {
      if (!r.range && !r.fix) continue;
      const auto m = r.range ? r.range->markers() : r.fix->markers();
      if (std::all_of(m.begin(), m.end(), [&](int x) { return own.count(x) > 0; })) return false;
    }
    return true;
  };
  const bool only_counted = reads.empty() && std::all_of(writes.begin(), writes.end(),
                                                         [](const auto& w) { return w.count > 0; });
  auto next_write = Clock::now();
  while (!only_counted && (Clock::now() < end || (Clock::now() < last && !foreign_seen()))) {
    if (Clock::now() >= next_write) {
      for (auto& w : writes)
        if (w.count == 0 && (w.range || w.fix)) w.write_one();
      next_write += 50ms;
    }
    for (auto& w : writes) w.matched_max = std::max(w.matched_max, w.matched());
    for (auto& r : reads)
      r.matched_max = std::max(r.matched_max, r.range ? r.range->matched()
                                              : r.fix ? r.fix->matched()
                                                      : 0);
    std::this_thread::sleep_for(10ms);
  }
  for (auto& r : reads) {
    if (!r.range && !r.fix) continue;
    const auto markers = r.range ? r.range->markers() : r.fix->markers();
    const auto n = r.range ? r.range->samples().size() : r.fix->samples().size();
    std::cout << "read " << r.name << " " << r.topic << " n=" << n << " matched=" << r.matched_max
              << " markers=";
    for (int m : markers) std::cout << m << ",";
    std::cout << std::endl;
  }
  for (auto& w : writes)
    if (w.range || w.fix)
      std::cout << "wrote " << w.name << " " << w.topic << " n=" << w.published()
                << " matched=" << w.matched_max << " ms=" << w.counted_ms << std::endl;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Test side.

fs::path g_root;  // this process's scratch folder: broken key sets, shell and peer outputs

std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Shell {
  int status;
  std::string output;
};
Shell sh(const std::string& cmd) {
  static int n = 0;
  const fs::path out = g_root / ("sh_" + std::to_string(++n) + ".txt");
  const int rc = std::system((cmd + " >" + sh_quote(out.string()) + " 2>&1").c_str());
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

std::string make_security() { return sh_quote(SBNAV_SOURCE_DIR "/scripts/make-security"); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Signs `xml` as S/MIME with a CA, as Fast DDS expects (openssl smime -sign -text).
void sign_document(const std::string& xml, const fs::path& out, const fs::path& ca_dir) {
  const fs::path src = out.string() + ".xml";
  write_text(src, xml);
  const auto r = sh("openssl smime -sign -text -in " + sh_quote(src) + " -out " + sh_quote(out) +
                    " -signer " + sh_quote(ca_dir / "permissions_ca.cert.pem") + " -inkey " +
                    sh_quote(ca_dir / "private/permissions_ca.key.pem"));
  ASSERT_EQ(r.status, 0) << r.output;
}

// Key sets, made once per build tree and shared by every process of this binary (CTest runs
// each test in its own process; a lock file serialises the first ones), remade after a week.
// trusted: every default component. rogue: gnss under other CAs, its permissions (signed by
// the rogue permissions CA) letting it read and write everything. forged: trusted's gnss
// certificate and key (stolen) with rogue's permissions CA, governance and permissions.
// one_domain: gnss with a governance for domain 232 only.
struct Keys {
  fs::path trusted, rogue, forged, one_domain;
};
constexpr int kOneDomain = 232;

void make_keys(const Keys& s) {
  const std::string ms = make_security();
  const auto r = sh("set -e; " + ms + " " + sh_quote(s.trusted) + " & a=$!; " + ms + " " +
                    sh_quote(s.rogue) + " --components gnss & b=$!; " + ms + " " +
                    sh_quote(s.one_domain) + " --components gnss --domain " +
                    std::to_string(kOneDomain) + " & c=$!; wait $a; wait $b; wait $c");
  if (r.status != 0) throw std::runtime_error("make-security failed: " + r.output);
  const std::string grant =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?><dds><permissions><grant name=\"gnss\">"
      "<subject_name>" +
      sec::certificate_subject((s.rogue / "identities/gnss/cert.pem").string()) +
      "</subject_name><validity><not_before>2000-01-01T00:00:00</not_before>"
      "<not_after>2099-01-01T00:00:00</not_after></validity><allow_rule><domains><id_range>"
      "<min>0</min><max>232</max></id_range></domains><publish><topics><topic>*</topic>"
      "</topics></publish><subscribe><topics><topic>*</topic></topics></subscribe>"
      "</allow_rule><default>DENY</default></grant></permissions></dds>\n";
  fs::remove(s.rogue / "permissions.smime");
  sign_document(grant, s.rogue / "permissions.smime", s.rogue);
  if (!fs::exists(s.rogue / "permissions.smime")) throw std::runtime_error("cannot sign");
  fs::create_directories(s.forged / "identities/gnss");
  fs::copy(s.trusted / "identity_ca.cert.pem", s.forged);
  for (const char* f : {"cert.pem", "key.pem"})
    fs::copy(s.trusted / "identities/gnss" / f, s.forged / "identities/gnss" / f);
  for (const char* f : {"permissions_ca.cert.pem", "governance.smime", "permissions.smime"})
    fs::copy(s.rogue / f, s.forged / f);
}

const Keys& keys() {
  static const Keys k = [] {
    const fs::path cache = SBNAV_SECURITY_TEST_KEYS;
    Keys s{cache / "trusted", cache / "rogue", cache / "forged", cache / "one_domain"};
    fs::create_directories(cache.parent_path());
    const int lock = ::open((cache.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    if (lock < 0 || ::flock(lock, LOCK_EX) != 0)
      throw std::runtime_error("cannot lock " + cache.string());
    std::error_code ec;
    const auto made = fs::last_write_time(cache / "complete", ec);
    // Made again after a week, or when make-security changed (its grants are what the
    // tests check): the marker holds the script it was made with.
    const std::string marker = "made by sbnav_security_tests with:\n" + read_text(SBNAV_SOURCE_DIR "/scripts/make-security");
    if (ec || fs::file_time_type::clock::now() - made > std::chrono::hours(24 * 7) ||
        read_text(cache / "complete") != marker) {
      fs::remove_all(cache);
      fs::create_directories(cache);
      make_keys(s);
      write_text(cache / "complete", marker);
    }
    ::close(lock);  // releases the lock
    return s;
  }();
  return k;
}

// A copy of the trusted set to break.
fs::path trusted_copy(const std::string& name) {
  const fs::path d = g_root / name;
  fs::remove_all(d);
  fs::copy(keys().trusted, d, fs::copy_options::recursive);
  return d;
}

std::string ns() { return "s" + std::to_string(::getpid()); }
std::string range_topic() { return runtime::dds::topic_name(ns(), "auv1", "range"); }
std::string gnss_topic() { return runtime::dds::topic_name(ns(), "asv1", "gnss"); }

// A peer process; `security_dir` empty: no DDS-Security at all.
class Peer {
 public:
  Peer(const std::vector<std::string>& args, const std::string& security_dir,
       const std::string& domain = "") {
    static int n = 0;
    out_ = g_root / ("peer_" + std::to_string(++n) + ".txt");
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
      const std::string v = *e;
      if (v.rfind("SBNAV_SECURITY_", 0) != 0 &&
          (domain.empty() || v.rfind("SBNAV_DOMAIN=", 0) != 0))
        env.push_back(v);
    }
    if (!domain.empty()) env.push_back("SBNAV_DOMAIN=" + domain);
    if (!security_dir.empty()) env.push_back("SBNAV_SECURITY_DIR=" + security_dir);
    std::vector<std::string> argv_s = {"/proc/self/exe", "--peer"};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv, envp;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const int rc = posix_spawn(&pid_, "/proc/self/exe", &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
  }
  ~Peer() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

  /// Waits for the peer to exit; its output. Kills it after `timeout`.
  std::string wait(std::chrono::seconds timeout = 30s) {
    const auto end = Clock::now() + timeout;
    while (running()) {
      if (Clock::now() > end) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        pid_ = -1;
        return "TIMEOUT\n" + read_text(out_);
      }
      std::this_thread::sleep_for(20ms);
    }
    pid_ = -1;
    return read_text(out_);
  }
  int exit_code() const { return exit_code_; }
  bool running() {
    if (pid_ <= 0 || exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == 0) return true;
    exited_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return false;
  }

 private:
  bool exited_ = false;
  pid_t pid_ = -1;
  int exit_code_ = -1;
  fs::path out_;
};

// Waits for a peer, which must exit normally (0) after destroying its participants.
std::string finish(Peer& p) {
  const std::string out = p.wait();
  EXPECT_EQ(p.exit_code(), 0) << out;
  return out;
}

// The line of `output` starting with `prefix`, "" if none.
std::string line_of(const std::string& output, const std::string& prefix) {
  std::istringstream in(output);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) return l;
  return "";
}

// The markers a peer's reader saw ("read NAME TOPIC n=.. matched=.. markers=1,2,").
std::set<int> peer_markers(const std::string& output, const std::string& name,
                           const std::string& topic) {
  const std::string l = line_of(output, "read " + name + " " + topic + " ");
  std::set<int> m;
  const auto at = l.find("markers=");
  if (at == std::string::npos) return {-1};  // no such line: the reader was never created
  std::istringstream in(l.substr(at + 8));
  for (std::string v; std::getline(in, v, ',');)
    if (!v.empty()) m.insert(std::stoi(v));
  return m;
}

// ---------------------------------------------------------------------------------------------

TEST(MakeSecurity, writes_a_ca_pair_signed_documents_and_one_identity_per_component) {
  const fs::path d = g_root / "ms";
  auto r =
      sh(make_security() + " " + sh_quote(d) + " --components 'gnss fusion=estimator' --days 2");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.xml",
                        "governance.smime", "permissions.xml", "permissions.smime",
                        "identities/gnss/cert.pem", "identities/fusion/key.pem"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  for (const char* f :
       {"identities/gnss/key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem"})
    EXPECT_EQ(fs::status(d / f).permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write)
        << f;
  EXPECT_EQ(sec::identities_in(d.string()), (std::vector<std::string>{"fusion", "gnss"}));
  EXPECT_EQ(sec::certificate_subject((d / "identities/fusion/cert.pem").string()),
            "CN=fusion,O=sbnav,ST=Sea,C=XX");
  const std::string perms = read_text(d / "permissions.xml");
  EXPECT_NE(perms.find("<subject_name>CN=fusion,O=sbnav,ST=Sea,C=XX</subject_name>"), perms.npos);
  EXPECT_NE(perms.find("<topic>rt/sbnav/*/range</topic>"), perms.npos);  // fusion subscribes
  EXPECT_EQ(perms.find("<topic>rt/sbnav/*/range</topic>", perms.find("grant name=\"gnss\"")),
            perms.find("<topic>rt/sbnav/*/range</topic>", perms.find("grant name=\"fusion\"")));
  const std::string gov = read_text(d / "governance.xml");
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false<"), gov.npos);
  EXPECT_NE(gov.find("<rtps_protection_kind>ENCRYPT<"), gov.npos);
  EXPECT_NE(gov.find("<data_protection_kind>ENCRYPT<"), gov.npos);
  for (const char* id : {"gnss", "fusion"})
    EXPECT_EQ(sec::diagnose(sec::identity_in(d.string(), id), 0), std::vector<std::string>{}) << id;

  const std::string cert = read_text(d / "identities/gnss/cert.pem");
  r = sh(make_security() + " " + sh_quote(d) + " --components 'gnss fusion=estimator' --days 2");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("up to date"), r.output.npos) << r.output;
  EXPECT_EQ(read_text(d / "identities/gnss/cert.pem"), cert);
  r = sh(make_security() + " " + sh_quote(d) + " --components gnss --days 2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("--force"), r.output.npos) << r.output;
  EXPECT_EQ(read_text(d / "identities/gnss/cert.pem"), cert);
  r = sh(make_security() + " " + sh_quote(d) + " --components gnss --days 2 --force");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(read_text(d / "identities/gnss/cert.pem"), cert);
  EXPECT_FALSE(fs::exists(d / "identities/fusion"));
  fs::remove(d / "identities/gnss/key.pem");
  r = sh(make_security() + " " + sh_quote(d) + " --components gnss --days 2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("incomplete"), r.output.npos) << r.output;

  EXPECT_EQ(sh(make_security() + " " + sh_quote(g_root / "x") + " --components 'a=pilot'").status,
            2);
  EXPECT_EQ(sh(make_security() + " " + sh_quote(g_root / "x") + " --components 'Bad'").status, 2);
  EXPECT_EQ(sh(make_security() + " " + sh_quote(g_root / "x") + " --domain 233").status, 2);
  EXPECT_EQ(sh(make_security() + " " + sh_quote(g_root / "x") + " --days 0").status, 2);
  EXPECT_EQ(sh(make_security()).status, 2);
  EXPECT_FALSE(fs::exists(g_root / "x"));
}

TEST(Identity, participant_names_select_the_longest_run_of_words_that_is_an_identity) {
  const std::string d = keys().trusted.string();
  EXPECT_EQ(sec::select_identity(d, "", "estimator_ekf_auv1").name, "estimator");
  EXPECT_EQ(sec::select_identity(d, "", "recorder_health").name, "recorder");
  EXPECT_EQ(sec::select_identity(d, "", "sbnav_recorder").name, "recorder");
  EXPECT_EQ(sec::select_identity(d, "", "asv1_modem_vehicle_2").name, "modem_vehicle");
  EXPECT_EQ(sec::select_identity(d, "", "gnss_dvl").name, "gnss");
  EXPECT_EQ(sec::select_identity(d, "", "modem_vehicle").name, "modem_vehicle");
  EXPECT_EQ(sec::select_identity(d, "", "sim_paper_sim").name, "sim");
  EXPECT_EQ(sec::select_identity(d, "gnss", "sim_paper_sim").name, "gnss");
  const auto id = sec::select_identity(d, "", "dvl");
  EXPECT_EQ(id.certificate, d + "/identities/dvl/cert.pem");
  EXPECT_EQ(id.governance, d + "/governance.smime");
  EXPECT_THROW(sec::select_identity(d, "", "modem"), sec::SecurityError);
  EXPECT_THROW(sec::select_identity(d, "pilot", "sim"), sec::SecurityError);
  EXPECT_THROW(sec::select_identity((g_root / "none").string(), "", "sim"), sec::SecurityError);
  try {
    sec::select_identity(d, "", "viewer_1");
    FAIL();
  } catch (const sec::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("identities there: ahrs depth dvl"), std::string::npos)
        << e.what();
  }
}

TEST(Identity, every_fresh_identity_passes_the_diagnosis) {
  for (const auto& n : sec::identities_in(keys().trusted.string()))
    EXPECT_EQ(sec::diagnose(sec::identity_in(keys().trusted.string(), n), runtime::dds::domain_id()),
              std::vector<std::string>{})
        << n;
}

// Fast DDS itself only says "cannot create participant"; each broken set must be refused and
// named. Each case in its own process (the identity comes from the environment).
TEST(Identity, refused_participants_name_the_files_and_the_cause) {
  const std::string rfc = "CN=gnss,O=sbnav,ST=Sea,C=XX";
  struct Case {
    std::string name;
    fs::path dir;
    std::vector<std::string> expect;
  };
  std::vector<Case> cases;

  fs::path d = trusted_copy("wrong_order");
  std::string perms = read_text(d / "permissions.xml");
  const auto at = perms.find("<subject_name>" + rfc + "<");
  ASSERT_NE(at, perms.npos);
  perms.replace(at + 14, rfc.size(), "C=XX, ST=Sea, O=sbnav, CN=gnss");
  sign_document(perms, d / "permissions.smime", d);
  cases.push_back({"wrong_order", d, {"another order", "'" + rfc + "'", "grant 'gnss'"}});

  d = trusted_copy("expired_grant");
  perms = read_text(d / "permissions.xml");
  const auto g = perms.find("<grant name=\"gnss\">");
  const auto v = perms.find("<validity>", g);
  perms.replace(v, perms.find("</validity>", v) - v,
                "<validity><not_before>2000-01-01T00:00:00</not_before>"
                "<not_after>2001-01-01T00:00:00</not_after>");
  sign_document(perms, d / "permissions.smime", d);
  cases.push_back(
      {"expired_grant",
       d,
       {"grant 'gnss' for " + rfc,
        "is valid from 2000-01-01T00:00:00 to 2001-01-01T00:00:00 (local time), not now"}});

  d = trusted_copy("untrusted_cert");
  for (const char* f : {"cert.pem", "key.pem"})
    fs::copy_file(keys().rogue / "identities/gnss" / f, d / "identities/gnss" / f,
                  fs::copy_options::overwrite_existing);
  cases.push_back({"untrusted_cert", d, {"does not verify against the identity CA", "wrong CA"}});

  d = trusted_copy("expired_cert");
  auto r = sh("cd " + sh_quote(d) +
              " && openssl req -new -key identities/gnss/key.pem -subj /C=XX/ST=Sea/O=sbnav/CN=gnss"
              " -out req.pem && openssl x509 -req -in req.pem -CA identity_ca.cert.pem -CAkey "
              "private/identity_ca.key.pem -days -1 -out identities/gnss/cert.pem");
  ASSERT_EQ(r.status, 0) << r.output;
  cases.push_back({"expired_cert",
                   d,
                   {"certificate " + (d / "identities/gnss/cert.pem").string() + " expired on"}});

  d = trusted_copy("foreign_governance");
  fs::copy(keys().rogue / "governance.smime", d / "governance.smime",
           fs::copy_options::overwrite_existing);
  cases.push_back({"foreign_governance", d, {"governance", "is not signed by the permissions CA"}});

  d = trusted_copy("missing_key");
  fs::remove(d / "identities/gnss/key.pem");
  cases.push_back({"missing_key", d, {"cannot read private key", "No such file"}});

  d = trusted_copy("other_key");
  fs::copy(keys().trusted / "identities/dvl/key.pem", d / "identities/gnss/key.pem",
           fs::copy_options::overwrite_existing);
  cases.push_back({"other_key", d, {"does not belong to the certificate"}});

  std::vector<std::unique_ptr<Peer>> peers;
  for (const auto& c : cases)
    peers.push_back(
        std::make_unique<Peer>(std::vector<std::string>{"--seconds", "0", "--participant", "gnss_1",
                                                        "--participant", "dvl"},
                               c.dir.string()));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string out = finish(*peers[i]);
    const std::string l = line_of(out, "participant gnss_1 ");
    EXPECT_NE(l.find("participant gnss_1 error cannot create participant gnss_1 with DDS-Security "
                     "identity 'gnss'"),
              l.npos)
        << cases[i].name << ": " << out;
    EXPECT_NE(l.find((cases[i].dir / "identities/gnss/cert.pem").string()), l.npos) << l;
    for (const auto& e : cases[i].expect)
      EXPECT_NE(l.find(e), l.npos) << cases[i].name << ": " << l;
    const bool shared_file_broken = cases[i].name == "foreign_governance";
    EXPECT_EQ(line_of(out, "participant dvl ") == "participant dvl ok", !shared_file_broken)
        << cases[i].name << ": " << out;
  }
}

TEST(SecureDds, without_security_dir_participants_stay_plain_and_a_bad_dir_is_an_error) {
  Peer plain({"--seconds", "0", "--participant", "anything"}, "");
  Peer bad({"--seconds", "0", "--participant", "anything"}, (g_root / "nonexistent").string());
  Peer unknown({"--seconds", "0", "--participant", "viewer"}, keys().trusted.string());
  EXPECT_EQ(line_of(finish(plain), "participant anything"), "participant anything ok");
  EXPECT_NE(line_of(finish(bad), "participant anything").find("SBNAV_SECURITY_DIR="),
            std::string::npos);
  EXPECT_NE(line_of(finish(unknown), "participant viewer")
                .find("no DDS-Security identity for participant 'viewer'"),
            std::string::npos);
}

// Fast DDS creates a participant on a domain its governance does not cover, but no endpoint.
TEST(SecureDds, a_domain_outside_the_governance_gets_no_writer_and_the_error_says_why) {
  const std::string dir = keys().one_domain.string();
  const std::string other = std::to_string(runtime::dds::domain_id());
  const std::vector<std::string> args = {"--seconds", "0",          "--write", "gnss",
                                         "gnss",      gnss_topic(), "1",       "0"};
  Peer inside(args, dir, std::to_string(kOneDomain)), outside(args, dir);
  const std::string in = finish(inside), out = finish(outside);
  EXPECT_NE(line_of(in, "wrote gnss "), "") << in;
  EXPECT_NE(line_of(out, "writer gnss ").find("has no domain_rule for domain " + other),
            std::string::npos)
      << out;
}

// Two identities in one process (one DomainParticipantFactory): every sample, bit for bit.
TEST(SecureDds, permitted_identities_in_one_process_exchange_ranges) {
  runtime::dds::Participant estimator("estimator"), modem("modem_vehicle");
  EXPECT_EQ(estimator.security_identity(), "estimator");
  Collector<Range, RangePST> reader(estimator, range_topic());
  runtime::dds::Writer<Range, RangePST> writer(modem, range_topic());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  for (int i = 0; i < 50; ++i) writer.write(make_range(3, i));
  ASSERT_TRUE(reader.wait_for(50, 10s));
  const auto got = reader.samples();
  ASSERT_EQ(got.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(got[i] == make_range(3, i)) << i;
}

// The authorised path across processes: the vehicle modem's ranges and the ASV's GNSS fixes
// reach the estimator, every field intact.
TEST(SecureDds, permitted_writers_in_another_process_reach_the_estimator) {
  runtime::dds::Participant estimator("estimator");
  Collector<Range, RangePST> ranges(estimator, range_topic());
  Collector<Fix, FixPST> fixes(estimator, gnss_topic());
  const auto t0 = Clock::now();
  Peer peer({"--seconds", "15", "--write", "modem_vehicle", "range", range_topic(), "5", "40",
             "--write", "gnss", "gnss", gnss_topic(), "6", "40"},
            keys().trusted.string());
  ASSERT_TRUE(ranges.wait_for(40, 20s));
  ASSERT_TRUE(fixes.wait_for(40, 20s));
  std::cout << "[ timing ] authenticated, matched and delivered 2 x 40 samples across processes in "
            << std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count()
            << " ms\n";
  const std::string out = finish(peer);  // it exits once its samples are acknowledged
  EXPECT_NE(line_of(out, "wrote modem_vehicle " + range_topic() + " n=40 matched=1 ms="), "")
      << out;
  EXPECT_NE(line_of(out, "wrote gnss " + gnss_topic() + " n=40 matched=1 ms="), "") << out;
  const auto r = ranges.samples();
  const auto f = fixes.samples();
  ASSERT_EQ(r.size(), 40u);
  ASSERT_EQ(f.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    EXPECT_TRUE(r[i] == make_range(5, i)) << i;
    EXPECT_TRUE(f[i] == make_fix(6, i)) << i;
  }
  EXPECT_DOUBLE_EQ(r[39].range_m(), 600.0 + 0.125 * 39);
  EXPECT_DOUBLE_EQ(f[39].x_m(), 289.0);
}

// An authenticated identity is refused what its grant does not allow, locally at creation.
TEST(SecureDds, identities_are_refused_topics_outside_their_grant) {
  runtime::dds::Participant gnss("gnss"), modem("modem_vehicle"), estimator("estimator");
  auto refusal = [](auto make) -> std::string {
    try {
      make();
    } catch (const runtime::dds::DdsError& e) {
      return e.what();
    }
    return "not refused";
  };
  const std::string perms = (keys().trusted / "permissions.smime").string();
  EXPECT_EQ(refusal([&] { runtime::dds::Writer<Range, RangePST> w(gnss, range_topic()); }),
            "cannot create writer on " + range_topic() +
                " (profile sbnav_reliable_writer); DDS-Security: grant 'gnss' in " + perms +
                " lets 'gnss' publish only rt/sbnav/*/gnss, rt/sbnav/health");
  EXPECT_EQ(
      refusal([&] { runtime::dds::Reader<Range, RangePST> r(gnss, range_topic(), [](const Range&) {}); }),
      "cannot create reader on " + range_topic() +
          " (profile sbnav_reliable_reader); DDS-Security: grant 'gnss' in " + perms +
          " lets 'gnss' subscribe nothing");
  EXPECT_NE(refusal([&] {
              runtime::dds::Writer<Fix, FixPST> w(modem, gnss_topic());
            }).find("lets 'modem_vehicle' publish only rt/sbnav/*/range, rt/sbnav/health"),
            std::string::npos);
  EXPECT_NE(refusal([&] {
              runtime::dds::Reader<Fix, FixPST> r(modem, gnss_topic(), [](const Fix&) {});
            }).find("lets 'modem_vehicle' subscribe only rt/sbnav/*/nav"),
            std::string::npos);
  EXPECT_NE(refusal([&] {
              runtime::dds::Writer<Range, RangePST> w(estimator, range_topic());
            }).find("lets 'estimator' publish only rt/sbnav/*/nav, rt/sbnav/health"),
            std::string::npos);
  EXPECT_NE(refusal([&] {
              runtime::dds::Writer<Range, RangePST> w(modem, "other/range");
            }).find("no topic_rule of governance"),
            std::string::npos);
  // What the grants allow still works on the same participants.
  EXPECT_NO_THROW((runtime::dds::Writer<Fix, FixPST>(gnss, gnss_topic())));
  EXPECT_NO_THROW((runtime::dds::Writer<Range, RangePST>(modem, range_topic())));
}

// The trusted world in this process (vehicle modem marker 1, ASV GNSS marker 2, estimator
// reading both, matched before the attackers start) runs next to two attacker processes of one
// world, each one participant `name` reading and writing ranges and fixes (markers 8 and 9).
// The attackers' world works (one sees the other's ranges and fixes), but they see nothing of
// the trusted writers, and the estimator sees only the trusted writers, which match only it.
void expect_trusted_world_isolated_from(const std::string& attacker_dir, const std::string& name) {
  runtime::dds::Participant estimator("estimator"), modem("modem_vehicle"), gnss("gnss");
  Collector<Range, RangePST> ranges(estimator, range_topic());
  Collector<Fix, FixPST> fixes(estimator, gnss_topic());
  runtime::dds::Writer<Range, RangePST> range_writer(modem, range_topic());
  runtime::dds::Writer<Fix, FixPST> gnss_writer(gnss, gnss_topic());
  ASSERT_TRUE(range_writer.wait_for_readers(1, 20s));
  ASSERT_TRUE(gnss_writer.wait_for_readers(1, 20s));
  auto attacker = [&](int marker) {
    const std::string m = std::to_string(marker);
    return std::make_unique<Peer>(
        std::vector<std::string>{
            "--seconds", "3",           "--max-seconds", "12",          "--read", name,
            "range",     range_topic(), "--read",        name,          "gnss",   gnss_topic(),
            "--write",   name,          "range",         range_topic(), m,        "0",
            "--write",   name,          "gnss",          gnss_topic(),  m,        "0"},
        attacker_dir);
  };
  auto a = attacker(8);
  auto b = attacker(9);
  int matched_max = 0;
  const auto start = Clock::now();
  for (int i = 0; (a->running() || b->running() || Clock::now() < start + 3500ms) &&
                  Clock::now() < start + 30s;
       ++i) {
    range_writer.write(make_range(1, i));
    gnss_writer.write(make_fix(2, i));
    matched_max = std::max({matched_max, range_writer.matched(), gnss_writer.matched(),
                            ranges.matched(), fixes.matched()});
    std::this_thread::sleep_for(50ms);
  }
  const std::string out_a = finish(*a), out_b = finish(*b);
  const std::string both = out_a + out_b;
  for (const std::string& topic : {range_topic(), gnss_topic()}) {
    const auto seen_a = peer_markers(out_a, name, topic), seen_b = peer_markers(out_b, name, topic);
    EXPECT_TRUE(seen_a.count(9) || seen_b.count(8)) << topic << ": " << both;  // their world works
    EXPECT_EQ(seen_a.count(1) + seen_a.count(2) + seen_b.count(1) + seen_b.count(2), 0u)
        << topic << ": " << both;  // but none of the trusted samples reach them
  }
  EXPECT_EQ(ranges.markers(), std::set<int>{1}) << both;
  EXPECT_EQ(fixes.markers(), std::set<int>{2}) << both;
  EXPECT_GE(ranges.samples().size(), 40u);
  EXPECT_EQ(matched_max, 1);
}

TEST(SecureDds, unauthenticated_participants_can_neither_read_nor_inject) {
  expect_trusted_world_isolated_from("", "intruder");
}

TEST(SecureDds, participants_of_an_untrusted_ca_can_neither_read_nor_inject) {
  expect_trusted_world_isolated_from(keys().rogue.string(), "gnss");
}

// A stolen gnss key with permissions signed by the attacker's own permissions CA: the attacker's
// participants accept each other, the trusted ones reject its permissions.
TEST(SecureDds, a_stolen_identity_with_forged_permissions_can_neither_read_nor_inject) {
  expect_trusted_world_isolated_from(keys().forged.string(), "gnss");
}

class Scratch : public ::testing::Environment {
 public:
  void SetUp() override {
    fs::create_directories(g_root);
    keys();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(g_root, ec);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--peer") return peer_main(argc, argv);
  // Before any participant: a private domain and the trusted key set for this process's own
  // participants. Peers get their environment from Peer.
  ::setenv("SBNAV_DOMAIN", std::to_string(1 + ::getpid() % 200).c_str(), 1);  // not kOneDomain
  g_root = fs::temp_directory_path() / ("sbnav_security_" + std::to_string(::getpid()));
  ::testing::InitGoogleTest(&argc, argv);
  ::setenv("SBNAV_SECURITY_DIR", SBNAV_SECURITY_TEST_KEYS "/trusted", 1);
  ::unsetenv("SBNAV_SECURITY_IDENTITY");
  ::testing::AddGlobalTestEnvironment(new Scratch);
  return RUN_ALL_TESTS();
}
