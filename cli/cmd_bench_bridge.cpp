// sbnav bench bridge: messages per second from DDS through the live bridge to WebSocket clients on
// loopback, against the bare DDS pub/sub ceiling measured in the same run.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bridge_component.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/raw.hpp"

namespace sbnav::cli {
namespace {
namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using Clock = std::chrono::steady_clock;

struct Result {
  long received = 0;  ///< the fewest any client (or the bare reader) got
  long dropped = 0;   ///< by the bridge, for slow clients
  long delivered = 0;  ///< messages received by all clients together
  double seconds = 0.0;
  double cpu_s = 0.0;  ///< the receiving process (bridge and clients), user + system
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// One WebSocket client: subscribes to `topic` once it is advertised, counts its messages.
void client(int port, const std::string& topic, long n, std::atomic<long>& got, std::atomic<bool>& stop) {
  try {
    net::io_context io;
    websocket::stream<net::ip::tcp::socket> ws(io);
    ws.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
      req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws.handshake("127.0.0.1:" + std::to_string(port), "/");
    beast::flat_buffer b;
    long mine = 0;
    while (mine < n && !stop) {
      ws.read(b);
      if (ws.got_text()) {
        const auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()), nullptr, false);
        if (j.is_object() && j.value("op", "") == "advertise")
          for (const auto& c : j["channels"])
            if (c.value("topic", "") == topic) {
              ws.text(true);
              ws.write(net::buffer(nlohmann::json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", c["id"]}}}}}.dump()));
            }
      } else if (b.size() > 13 && static_cast<const std::uint8_t*>(b.data().data())[0] == 1) {
        ++mine;
        ++got;
      }
      b.consume(b.size());
    }
    beast::error_code ignored;
    ws.close(websocket::close_code::normal, ignored);
  } catch (const boost::system::system_error& e) {
    if (e.code() != websocket::error::closed) std::fprintf(stderr, "bench client: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench client: %s\n", e.what());
  }
}

/// The receiving process: the bare raw reader, or the bridge with `clients` WebSocket clients.
[[noreturn]] void receiver(const std::string& topic, long n, int clients, int port, int fd) {
  Result r;
  const double cpu0 = cpu_seconds();
  const auto t_start = Clock::now();
  if (clients == 0) {
    std::mutex m;
    std::condition_variable cv;
    runtime::dds::Participant part("bench_bare_reader");
    long got = 0;
    std::vector<std::uint8_t> bytes;
    runtime::dds::RawSampleInfo info;
    runtime::dds::RawReader rd(part, topic, "sbnav::bench::Blob", runtime::dds::RawQos{}, [&](runtime::dds::RawReader& reader) {
      while (reader.take(bytes, info)) {
        std::lock_guard<std::mutex> lock(m);
        ++got;
        cv.notify_all();
      }
    });
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, std::chrono::seconds(600), [&] { return got >= n; });
    lock.unlock();
    rd.stop_listening();
    r.received = got;
  } else {
    const std::string stats = (std::filesystem::temp_directory_path() / ("sbnav-bench-bridge-" + std::to_string(getpid()) + ".json")).string();
    std::ostringstream params;
    params << "port: " << port << "\nbind: \"127.0.0.1\"\nwait_clients: " << clients << "\nderived: false\npage: false\n"
           << "topics: " << nlohmann::json(topic).dump() << "\nstats_file: " << nlohmann::json(stats).dump() << "\n";
    auto bridge = bridge::make_bridge_component();
    auto bp = runtime::dds::Params::from_text(params.str(), "bench bridge");
    bridge->configure(bp);
    bridge->activate();
    std::vector<std::atomic<long>> got(static_cast<std::size_t>(clients));
    std::atomic<bool> stop{false};
    std::vector<std::thread> threads;
    for (int i = 0; i < clients; ++i)
      threads.emplace_back([&, i] { client(port, topic, n, got[static_cast<std::size_t>(i)], stop); });
    // Until every client has all, or nothing moved for 5 s (what was dropped never comes); the
    // time is up to the last message delivered.
    long last = -1;
    auto moved = Clock::now();
    for (;;) {
      long least = n, sum = 0;
      for (const auto& g : got) {
        least = std::min(least, g.load());
        sum += g.load();
      }
      if (least >= n) break;
      if (sum != last) {
        last = sum;
        moved = Clock::now();
      } else if ((Clock::now() - moved > std::chrono::seconds(5) && sum > 0) ||
                 Clock::now() - t_start > std::chrono::seconds(600)) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    r.received = n;
    for (const auto& g : got) {
      r.received = std::min(r.received, g.load());
      r.delivered += g.load();
    }
    stop = true;
    r.seconds = std::chrono::duration<double>(moved - t_start).count();
    if (r.received >= n) r.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    bridge->release();  // closes the clients' connections
    for (auto& t : threads) t.join();
    std::ifstream in(stats);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("bridge")) r.dropped = j["bridge"].value("dropped", 0L);
    std::filesystem::remove(stats);
  }
  r.cpu_s = cpu_seconds() - cpu0;
  const ssize_t w = write(fd, &r, sizeof r);
  _exit(w == sizeof r ? 0 : 1);
}

/// The writing process: waits for the receiver's reader, writes n samples, waits for its report.
[[noreturn]] void writer_process(const std::string& topic, long n, std::size_t size_bytes, int from_receiver, int to_parent) {
  Result r;
  bool ok = false;
  {
    runtime::dds::Participant part("bench_bridge_writer");
    runtime::dds::RawQos q;
    q.max_sample_bytes = static_cast<std::uint32_t>(size_bytes + 64);
    runtime::dds::RawWriter w(part, topic, "sbnav::bench::Blob", q);
    w.wait_for_readers(1, std::chrono::seconds(60));
    if (w.matched() > 0) {
      std::vector<std::uint8_t>& bytes = w.buffer();
      bytes.assign(size_bytes, 0);
      bytes[1] = 1;  // CDR_LE encapsulation header
      const auto t0 = Clock::now();
      for (long i = 0; i < n; ++i) {
        std::memcpy(bytes.data() + 4, &i, std::min<std::size_t>(sizeof i, size_bytes - 4));
        while (!w.write()) {
        }
      }
      ok = read(from_receiver, &r, sizeof r) == sizeof r;
      // From the first write to the receiver's report: the rate at which samples got through
      // (the bridge's receiver reports its own time, up to its last delivery).
      if (r.seconds == 0.0) r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }
  const ssize_t wr = ok ? write(to_parent, &r, sizeof r) : 0;
  _exit(ok && wr == sizeof r ? 0 : 1);
}

int free_port() {
  net::io_context io;
  net::ip::tcp::acceptor a(io, {net::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

/// One measurement in two fresh processes (Fast DDS does not survive a fork once started).
Result measure(long n, std::size_t size_bytes, int clients) {
  const std::string topic = "rt/sbnav/bench/" + std::to_string(getpid()) + "/clients" + std::to_string(clients);
  const int port = clients > 0 ? free_port() : 0;
  int rx[2], res[2];
  if (pipe(rx) != 0 || pipe(res) != 0) throw std::runtime_error("pipe");
  const pid_t receiver_pid = fork();
  if (receiver_pid == 0) {
    close(rx[0]);
    close(res[0]);
    close(res[1]);
    receiver(topic, n, clients, port, rx[1]);
  }
  const pid_t writer_pid = fork();
  if (writer_pid == 0) {
    close(rx[1]);
    close(res[0]);
    writer_process(topic, n, size_bytes, rx[0], res[1]);
  }
  close(rx[0]);
  close(rx[1]);
  close(res[1]);
  Result r;
  const ssize_t got = read(res[0], &r, sizeof r);
  close(res[0]);
  int st = 0;
  waitpid(writer_pid, &st, 0);
  if (got != sizeof r) {
    kill(receiver_pid, SIGKILL);
    waitpid(receiver_pid, nullptr, 0);
    throw std::runtime_error("the writer or the receiver failed");
  }
  waitpid(receiver_pid, &st, 0);
  return r;
}

}  // namespace

int bench_bridge(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("messages", po::value<long>()->default_value(100000), "samples to send")(
      "size", po::value<std::size_t>()->default_value(64), "bytes per sample (CDR header included)")(
      "clients", po::value<std::vector<int>>()->multitoken(), "client counts to measure (default: 1 10)")(
      "json", po::bool_switch(), "print one JSON object");
  po::positional_options_description pos;
  auto p = parse_options(argc, argv, "sbnav bench bridge [--messages N] [--size BYTES] [--clients K...] [--json]", desc, pos,
                         "Fresh processes over Fast DDS on one topic: a bare raw reader (the pub/sub ceiling),\n"
                         "then the live bridge with K WebSocket clients (Boost.Beast, loopback) subscribed\n"
                         "before the first sample. Prints messages per second to every client, the drops for\n"
                         "clients too slow, and the receiving process's CPU (bridge and clients).");
  if (p.exit_status) return *p.exit_status;
  const long n = p.vm["messages"].as<long>();
  const std::size_t size = p.vm["size"].as<std::size_t>();
  const std::vector<int> counts = p.vm.count("clients") ? p.vm["clients"].as<std::vector<int>>() : std::vector<int>{1, 10};
  if (n < 1 || size < 12 || size > (1u << 20)) {
    std::cerr << "sbnav bench bridge: --messages >= 1, --size in [12, 1 MiB]\n";
    return 2;
  }
  for (int k : counts)
    if (k < 1 || k > 64) {
      std::cerr << "sbnav bench bridge: --clients in [1, 64]\n";
      return 2;
    }
  if (!std::getenv("SBNAV_DOMAIN")) setenv("SBNAV_DOMAIN", std::to_string(1 + getpid() % 200).c_str(), 1);
  const Result bare = measure(n, size, 0);
  const double bare_rate = static_cast<double>(n) / bare.seconds;
  nlohmann::json out = {{"messages", n}, {"size_bytes", size}, {"bare_msg_per_s", std::round(bare_rate)}, {"bridge", nlohmann::json::array()}};
  if (!p.vm["json"].as<bool>())
    std::printf("bare pub/sub:        %ld x %zu B in %.3f s: %.0f msg/s\n", n, size, bare.seconds, bare_rate);
  long lost = n - bare.received;
  for (int k : counts) {
    const Result r = measure(n, size, k);
    // DDS -> bridge: the samples the bridge took per second is n / seconds when every client
    // got everything; per client, what it received over the same time.
    const double rate = static_cast<double>(r.delivered) / k / r.seconds;
    out["bridge"].push_back({{"clients", k}, {"msg_per_s_per_client", std::round(rate)}, {"ratio", rate / bare_rate},
                             {"least_received", r.received}, {"delivered", r.delivered}, {"dropped", r.dropped},
                             {"seconds", r.seconds}, {"cpu_s", r.cpu_s}});
    if (!p.vm["json"].as<bool>())
      std::printf("bridge, %2d client%s: %ld messages each in %.3f s: %.0f msg/s to each (%.1f %% of bare), %.0f in all; "
                  "fewest received %ld, %ld dropped; receiver CPU %.2f s\n",
                  k, k == 1 ? " " : "s", n, r.seconds, rate, 100.0 * rate / bare_rate, rate * k, r.received, r.dropped, r.cpu_s);
  }
  if (p.vm["json"].as<bool>()) std::printf("%s\n", out.dump().c_str());
  return lost == 0 ? 0 : 1;
}

}  // namespace sbnav::cli
