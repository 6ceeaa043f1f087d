// libFuzzer target of the EvoLogics modem decoder, the host-command decoder and the ranging
// cycle. The first two bytes choose the configuration and how the input is split; the oracle
// is that decoding is independent of the split and that no event breaks its invariants.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/evologics/decoder.hpp"
#include "sbnav/evologics/encoder.hpp"
#include "sbnav/evologics/ranging.hpp"

namespace {

using namespace sbnav::evologics;

void require(bool ok) {
  if (!ok) std::abort();
}

std::string signature(const Event& ev) {
  std::string s = to_string(ev.kind);
  s += '|';
  s.append(ev.command.data(), ev.command.size());
  s += '|';
  s.append(ev.text.data(), ev.text.size());
  s += '|';
  s.append(ev.im.data.data(), ev.im.data.size());
  return s;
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

std::vector<std::string> decode(std::string_view in, DecoderConfig cfg, std::size_t chunk,
                                int expect, std::vector<Event>* events_out,
                                std::vector<std::string>* keep) {
  Decoder d(cfg);
  if (expect == 1) d.expect_reply("AT?T");
  if (expect == 2) d.expect_reply("AT&V");
  std::vector<std::string> sigs;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    d.feed(in.substr(i, chunk), [&](const Event& ev) {
      check(ev, cfg);
      sigs.push_back(signature(ev));
      if (events_out != nullptr) {
        // Keep the event's bytes alive for the ranging replay below.
        keep->push_back(std::string(ev.im.data));
        Event copy = ev;
        copy.im.data = {};
        events_out->push_back(copy);
      }
    });
  }
  const DecoderCounters& c = d.counters();
  require(c.bytes == in.size());
  require(c.events == sigs.size());
  return sigs;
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

  std::vector<Event> events;
  std::vector<std::string> keep;
  const auto whole = decode(in, cfg, in.size() + 1, expect, nullptr, nullptr);
  const auto split = decode(in, cfg, chunk, expect, &events, &keep);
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
    ev.im.data = keep[i];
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
