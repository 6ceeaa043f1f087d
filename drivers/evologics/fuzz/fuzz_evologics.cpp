// libFuzzer target of the EvoLogics modem decoder, the host-command decoder and the ranging
// cycle. The first two bytes choose the configuration and how the input is split; the oracle
// is that decoding (every field of every event, and the counters) is independent of the
// split and that no event breaks its invariants.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/drivers/evologics/decoder.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"
#include "sbnav/drivers/evologics/ranging.hpp"

namespace {

using namespace sbnav::drivers::evologics;

void require(bool ok) {
  if (!ok) std::abort();
}

// Appends every field of an event to `sig`: views length-prefixed, numbers bit for bit. One
// growing buffer per decoding instead of a string per event (the fuzzer's hot path).
template <typename T>
void put(std::string& sig, T v) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  sig.append(b, sizeof v);
}

void put_view(std::string& sig, std::string_view v) {
  put(sig, v.size());
  sig.append(v.data(), v.size());
}

void signature(std::string& sig, const Event& ev) {
  put(sig, ev.kind);
  put(sig, ev.framed);
  put_view(sig, ev.command);
  put_view(sig, ev.name);
  put_view(sig, ev.text);
  put(sig, ev.address);
  put(sig, ev.propagation_time_raw);
  put(sig, ev.propagation_time_s);
  const InstantMessage& m = ev.im;
  put(sig, m.source);
  put(sig, m.destination);
  put(sig, m.ack);
  put(sig, m.timestamp_us);
  put(sig, m.duration_us);
  put(sig, m.rssi_db);
  put(sig, m.integrity);
  put(sig, m.velocity_mps);
  put_view(sig, m.data);
  const UsblLong& u = ev.usbl;
  for (const double v :
       {u.current_time_s, u.measurement_time_s, u.x_m, u.y_m, u.z_m, u.e_m, u.n_m, u.u_m,
        u.roll_rad, u.pitch_rad, u.yaw_rad, u.propagation_time_s, u.accuracy_m}) {
    put(sig, v);
  }
  put(sig, u.remote_address);
  put(sig, u.propagation_time_raw);
  put(sig, u.rssi_db);
  put(sig, u.integrity);
}

void check(const Event& ev, const DecoderConfig& cfg) {
  switch (ev.kind) {
    case EventKind::kRecvIm:
    case EventKind::kRecvIms:
    case EventKind::kRecvPbm:
      require(ev.im.data.size() <= cfg.max_im_bytes);
      break;
    case EventKind::kPropagationTime:
      require(ev.propagation_time_raw >= 0 && ev.propagation_time_s >= 0.0);
      break;
    default:
      break;
  }
}

struct Decoded {
  std::string events;  // signatures of all events, in order
  std::size_t count = 0;
  std::vector<std::uint64_t> counters;
  bool operator==(const Decoded& o) const {
    return events == o.events && count == o.count && counters == o.counters;
  }
};

// Owned copies of an event's views: the views point into the decoder's buffer, which is gone
// when the ranging replay below runs (keeping only the data was a use after free of the
// harness, found by ASan in issue 7).
struct Owned {
  std::string command, name, text, data;
};

// `out` is reused from input to input (its capacity stays: no allocation per event).
void decode(std::string_view in, DecoderConfig cfg, std::size_t chunk, int expect,
            std::vector<Event>* events_out, std::vector<Owned>* keep, Decoded& out) {
  out.events.clear();
  out.count = 0;
  out.counters.clear();
  Decoder d(cfg);
  if (expect == 1) d.expect_reply("AT?T");
  if (expect == 2) d.expect_reply("AT&V");
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    d.feed(in.substr(i, chunk), [&](const Event& ev) {
      check(ev, cfg);
      signature(out.events, ev);
      ++out.count;
      if (events_out != nullptr) {
        // Keep the event's bytes alive for the ranging replay below.
        keep->push_back(Owned{std::string(ev.command), std::string(ev.name), std::string(ev.text),
                              std::string(ev.im.data)});
        Event copy = ev;
        copy.command = copy.name = copy.text = copy.im.data = {};
        events_out->push_back(copy);
      }
    });
  }
  const DecoderCounters& c = d.counters();
  require(c.bytes == in.size());
  require(c.events == out.count);
  c.for_each([&](const char*, std::uint64_t v) { out.counters.push_back(v); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const std::uint8_t mode = data[0];
  const std::size_t chunk = 1 + data[1] % 13;
  const std::string_view in(reinterpret_cast<const char*>(data) + 2, size - 2);

  DecoderConfig cfg;
  cfg.data_mode = (mode & 1) != 0;
  cfg.propagation_time_unit = (mode & 2) != 0 ? TimeUnit::kMilliseconds : TimeUnit::kMicroseconds;
  cfg.max_payload_bytes = (mode & 4) != 0 ? 64 : 1024;
  const int expect = (mode >> 3) % 3;

  static std::vector<Event> events;
  static std::vector<Owned> keep;
  events.clear();
  keep.clear();
  static Decoded whole;
  static Decoded split;
  decode(in, cfg, in.size() + 1, expect, nullptr, nullptr, whole);
  decode(in, cfg, chunk, expect, &events, &keep, split);
  require(whole == split);

  // The host-command side, same bytes.
  CommandDecoder cd;
  std::size_t commands = 0;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    cd.feed(in.substr(i, chunk), [&](const Command& c) {
      ++commands;
      require(c.name.substr(0, 2) == "AT");
      require(c.data.size() <= kMaxImBytes);
    });
  }
  require(cd.counters().commands == commands);

  // The ranging cycle driven by whatever events came out.
  RangingConfig rc;
  rc.beacon_address = 1 + mode % 4;
  RangingCycle cycle(rc, [](std::string_view d) { return !d.empty() && d[0] != 'x'; });
  std::int64_t now = 0;
  cycle.start(now, "ping");
  for (std::size_t i = 0; i < events.size(); ++i) {
    Event ev = events[i];
    ev.command = keep[i].command;
    ev.name = keep[i].name;
    ev.text = keep[i].text;
    ev.im.data = keep[i].data;
    now += 100'000'000;
    if (i % 7 == 6) cycle.start(now, "p");
    cycle.on_event(ev, now);
  }
  cycle.on_time(now + rc.cycle_timeout_ns);
  for (const auto& r : cycle.take_results()) {
    if (r.measured()) {
      require(r.range_m > 0.0 && r.range_m <= rc.max_range_m && r.reply_size > 0);
      require(r.stamp_ns >= r.transmit_ns);
    } else if (r.outcome != CycleOutcome::kNoReply) {
      require(r.range_m != r.range_m);  // NaN
    }
  }
  require(!cycle.busy());
  return 0;
}
