// The MCAP reader and recover on arbitrary bytes: either a BagError or a result; recover's
// output must always be a bag that reads cleanly with the messages it reports.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"

namespace {
constexpr uint64_t kLimit = uint64_t{16} << 20;  // libFuzzer's memory budget

uint64_t read_all(sbnav::recorder::mcap::McapReader& r) {
  uint64_t n = 0;
  r.channels();
  r.metadata();
  r.read([&](const sbnav::recorder::mcap::MessageView& m) {
    n += 1 + (m.size > 0 ? m.data[m.size - 1] & 0u : 0u);
    return true;
  });
  return n;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  sbnav::recorder::mcap::ReaderOptions options;
  options.max_chunk_bytes = kLimit;
  try {
    auto r = sbnav::recorder::mcap::McapReader::open_memory(data, size, options);
    read_all(*r);
    r->verify();
  } catch (const sbnav::recorder::mcap::BagError&) {
  }
  std::vector<uint8_t> out;
  sbnav::recorder::mcap::RecoverReport report;
  try {
    report = sbnav::recorder::mcap::recover_memory(data, size, out, kLimit);
  } catch (const sbnav::recorder::mcap::BagError&) {
    return 0;  // not MCAP at all
  }
  try {
    auto r = sbnav::recorder::mcap::McapReader::open_memory(out.data(), out.size(), options);
    if (!r->summary().summary_used) std::abort();
    if (read_all(*r) != report.messages_kept) std::abort();
    r->verify();
  } catch (const sbnav::recorder::mcap::BagError&) {
    std::abort();  // recover wrote a bag that does not read
  }
  return 0;
}
