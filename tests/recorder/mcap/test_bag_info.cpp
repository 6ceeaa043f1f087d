// bag info, the checked-in bags of tests/data/bags, and the mock storage.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#include "bag_test_util.hpp"
#include "support/mock_storage.hpp"
#include "sbnav/recorder/mcap/bag_info.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"

namespace sbnav::recorder::mcap {
namespace {

using storage::testing::file_bytes;
using storage::testing::make_channel;
using storage::testing::payload;
using storage::testing::read_all;
using storage::testing::TempDir;

const std::string kBags = std::string(SBNAV_SOURCE_DIR) + "/tests/data/bags/";
constexpr uint64_t kT0 = 1'700'000'000'123'456'789ull;

// The checked-in tests/data/bags/small_zstd.mcap: 3 channels, 60 messages, 100 Hz on
// rt/sbnav/auv1/nav, 50 Hz on .../depth, one message on rt/sbnav/health.
void write_fixture(Writer& w) {
  const ChannelId nav = w.add_channel(make_channel("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate"));
  const ChannelId depth = w.add_channel(make_channel("rt/sbnav/auv1/depth", "sbnav::msg::Depth"));
  const ChannelId health = w.add_channel(make_channel("rt/sbnav/health", "sbnav::msg::Health"));
  w.add_metadata("sbnav", {{"mission", "paper_sim"}, {"seed", "1"}});
  for (uint32_t i = 0; i < 40; ++i) {
    const auto p = payload(i, 48);
    w.write({nav, i, kT0 + i * 10'000'000ull, kT0 + i * 10'000'000ull - 777, p.data(), p.size()});
    if (i % 2 == 0) {
      const auto q = payload(1000 + i, 16);
      w.write(
          {depth, i / 2, kT0 + i * 10'000'000ull + 1, kT0 + i * 10'000'000ull, q.data(), q.size()});
    }
  }
  const uint8_t h[3] = {'o', 'k', 0};
  w.write({health, 0, kT0 + 5, kT0, h, sizeof h});
}

WriterOptions fixture_options() {
  WriterOptions o;
  o.chunk_size_bytes = 1024;
  o.library = "sbnav test fixture";
  return o;
}

TEST(BagInfo, reports_counts_rates_times_and_chunks_from_the_summary) {
  TempDir dir;
  const std::string path = dir.file("info.mcap");
  {
    auto w = open_mcap_writer(path, fixture_options());
    write_fixture(*w);
    w->close();
  }
  const BagInfo info = bag_info(path);
  EXPECT_TRUE(info.summary_used);
  EXPECT_EQ(info.file_size_bytes, std::filesystem::file_size(path));
  EXPECT_EQ(info.message_count, 61u);
  EXPECT_EQ(info.start_time_ns, kT0);
  EXPECT_EQ(info.end_time_ns, kT0 + 390'000'000ull);
  EXPECT_DOUBLE_EQ(info.duration_s, 0.39);
  ASSERT_EQ(info.channels.size(), 3u);
  EXPECT_EQ(info.channels[0].topic, "rt/sbnav/auv1/nav");
  EXPECT_EQ(info.channels[0].schema_name, "sbnav::msg::NavEstimate");
  EXPECT_EQ(info.channels[0].schema_encoding, "omgidl");
  EXPECT_EQ(info.channels[0].message_encoding, "cdr");
  EXPECT_EQ(info.channels[0].message_count, 40u);
  EXPECT_NEAR(info.channels[0].rate_hz, 100.0, 1e-9);
  EXPECT_NEAR(info.channels[1].rate_hz, 50.0, 1e-9);
  EXPECT_EQ(info.channels[1].first_log_time_ns, kT0 + 1);
  EXPECT_EQ(info.channels[1].last_log_time_ns, kT0 + 380'000'001ull);
  EXPECT_EQ(info.channels[2].message_count, 1u);
  EXPECT_EQ(info.channels[2].rate_hz, 0.0);
  EXPECT_GE(info.chunk_count, 3u);
  // A chunk that zstd does not shrink is stored uncompressed.
  const uint64_t none =
      info.chunks_by_compression.count("none") ? info.chunks_by_compression.at("none") : 0;
  EXPECT_GE(info.chunks_by_compression.at("zstd"), 3u);
  EXPECT_EQ(info.chunks_by_compression.at("zstd") + none, info.chunk_count);
  EXPECT_GT(info.uncompressed_bytes, info.compressed_bytes);
  EXPECT_EQ(info.library, "sbnav test fixture");
  EXPECT_EQ(info.metadata_count, 1u);
  EXPECT_EQ(info.metadata_names, std::vector<std::string>{"sbnav"});

  const std::string text = format_bag_info(info);
  EXPECT_NE(text.find("messages:     61"), std::string::npos) << text;
  EXPECT_NE(text.find("2023-11-14T22:13:20.123456789Z"), std::string::npos) << text;
  EXPECT_NE(text.find("rt/sbnav/auv1/depth"), std::string::npos) << text;
  EXPECT_NE(text.find("present (indexed)"), std::string::npos) << text;

  const nlohmann::json j = to_json(info);
  EXPECT_EQ(j.at("message_count"), 61);
  EXPECT_EQ(j.at("start_time_utc"), "2023-11-14T22:13:20.123456789Z");
  EXPECT_EQ(j.at("channels").at(1).at("topic"), "rt/sbnav/auv1/depth");
  EXPECT_EQ(j.at("channels").at(1).at("message_count"), 20);
  EXPECT_EQ(j.at("summary_used"), true);
}

TEST(BagInfo, says_when_it_had_to_scan_and_why) {
  TempDir dir;
  const std::string path = dir.file("cut.mcap");
  std::vector<uint8_t> bytes;
  {
    auto w = open_mcap_memory_writer(bytes, fixture_options());
    write_fixture(*w);
    w->close();
  }
  storage::testing::write_bytes(path, bytes, bytes.size() - 3);  // the closing magic is cut
  const BagInfo info = bag_info(path);
  EXPECT_FALSE(info.summary_used);
  EXPECT_NE(info.scan_reason.find("no closing magic"), std::string::npos) << info.scan_reason;
  EXPECT_EQ(info.message_count, 61u);
  EXPECT_EQ(info.channels.at(0).message_count, 40u);
  EXPECT_NE(format_bag_info(info).find("not used, data section scanned"), std::string::npos);
  EXPECT_THROW(bag_info(dir.file("missing.mcap")), BagError);
}

// 2^64 - 1 is a log time like any other (the MCAP spec keeps no sentinel for it): a bag whose
// messages are all logged then shows that number as its start, end and per-channel times,
// whether read from the summary or scanned, never 0 or "unknown".
TEST(BagInfo, a_log_time_of_2_pow_64_minus_1_is_shown_as_the_number) {
  constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
  TempDir dir;
  std::vector<uint8_t> bytes;
  {
    auto w = open_mcap_memory_writer(bytes, fixture_options());
    const ChannelId late = w->add_channel(make_channel("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate"));
    const ChannelId both = w->add_channel(make_channel("rt/sbnav/auv1/depth", "sbnav::msg::Depth"));
    for (uint32_t i = 0; i < 3; ++i) {
      const auto p = payload(i, 16);
      w->write({late, i, kMax, kMax, p.data(), p.size()});
    }
    const auto q = payload(7, 16);
    w->write({both, 0, kMax - 1, kMax - 1, q.data(), q.size()});
    w->write({both, 1, kMax, kMax, q.data(), q.size()});
    w->close();
  }
  const std::string whole = dir.file("max.mcap");
  const std::string cut = dir.file("max_cut.mcap");
  storage::testing::write_bytes(whole, bytes, bytes.size());
  storage::testing::write_bytes(cut, bytes, bytes.size() - 3);  // no summary: scanned
  for (const std::string& path : {whole, cut}) {
    const BagInfo info = bag_info(path);
    EXPECT_EQ(info.summary_used, path == whole);
    EXPECT_TRUE(info.times_known);
    EXPECT_EQ(info.message_count, 5u);
    EXPECT_EQ(info.start_time_ns, kMax - 1) << path;
    EXPECT_EQ(info.end_time_ns, kMax) << path;
    ASSERT_EQ(info.channels.size(), 2u);
    EXPECT_EQ(info.channels[0].first_log_time_ns, kMax) << path;
    EXPECT_EQ(info.channels[0].last_log_time_ns, kMax) << path;
    EXPECT_EQ(info.channels[1].first_log_time_ns, kMax - 1) << path;
    const std::string text = format_bag_info(info);
    EXPECT_NE(text.find("(18446744073709551614)"), std::string::npos) << text;
    EXPECT_NE(text.find("(18446744073709551615)"), std::string::npos) << text;
    EXPECT_EQ(text.find("start:        unknown"), std::string::npos) << text;
    EXPECT_EQ(text.find("end:          unknown"), std::string::npos) << text;
    const nlohmann::json j = to_json(info);
    EXPECT_EQ(j.at("end_time_ns").get<uint64_t>(), kMax);
    EXPECT_EQ(j.at("channels").at(0).at("first_log_time_ns").get<uint64_t>(), kMax);
    EXPECT_EQ(j.at("times_known"), true);
  }
}

// The clock of a bag: from the "sbnav" metadata's "clock" the recorder writes, else (a bag
// from before it did) inferred from the first message of a stamped sbnav type: a stamp below
// 10^17 ns is mission time. Health (wall-clock stamps) does not count.
TEST(BagInfo, shows_the_clock_from_the_metadata_or_infers_it_from_the_stamps) {
  TempDir dir;
  // Plain little-endian CDR: the encapsulation header, then the leading long long stamp_ns.
  const auto cdr = [](int64_t stamp) {
    std::vector<uint8_t> b = {0, 1, 0, 0};
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(static_cast<uint64_t>(stamp) >> (8 * i)));
    return b;
  };
  const auto bag = [&](const std::string& name, const std::map<std::string, std::string>* md,
                       int64_t stamp) {
    const std::string path = dir.file(name);
    auto w = open_mcap_writer(path, fixture_options());
    if (md) w->add_metadata("sbnav", *md);
    const ChannelId h = w->add_channel(make_channel("rt/sbnav/health", "sbnav::msg::Health"));
    const ChannelId nav = w->add_channel(make_channel("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate"));
    const auto wall = cdr(1'700'000'000'000'000'000);
    w->write({h, 1, 1, 1, wall.data(), wall.size()});  // first, and not a mission stamp
    const auto p = cdr(stamp);
    w->write({nav, 1, 2, 2, p.data(), p.size()});
    w->close();
    return bag_info(path);
  };
  const std::map<std::string, std::string> mission{{"clock", "mission"}};
  BagInfo a = bag("recorded.mcap", &mission, 1'700'000'000'000'000'000);  // the metadata wins
  EXPECT_EQ(a.clock, "mission");
  EXPECT_FALSE(a.clock_inferred);
  EXPECT_NE(format_bag_info(a).find("clock:        mission (the recorder's metadata)"), std::string::npos)
      << format_bag_info(a);
  EXPECT_EQ(to_json(a).at("clock"), "mission");
  BagInfo b = bag("old_sim.mcap", nullptr, 5'000'000'000);
  EXPECT_EQ(b.clock, "mission");
  EXPECT_TRUE(b.clock_inferred);
  EXPECT_NE(format_bag_info(b).find("mission (inferred from the stamps; log_time is the receive time)"),
            std::string::npos);
  const std::map<std::string, std::string> no_clock{{"version", "old"}};
  BagInfo c = bag("old_vehicle.mcap", &no_clock, 1'700'000'000'000'000'000);
  EXPECT_EQ(c.clock, "utc");
  EXPECT_TRUE(c.clock_inferred);
  EXPECT_EQ(clock_of_stamp(99'999'999'999'999'999), "mission");
  EXPECT_EQ(clock_of_stamp(100'000'000'000'000'000), "utc");
}

TEST(BagInfo, formats_utc_times_with_nanoseconds) {
  EXPECT_EQ(iso_utc(0), "1970-01-01T00:00:00.000000000Z");
  EXPECT_EQ(iso_utc(kT0), "2023-11-14T22:13:20.123456789Z");
}

TEST(CheckedInBags, the_writer_still_writes_small_zstd_byte_for_byte) {
  std::vector<uint8_t> bytes;
  {
    auto w = open_mcap_memory_writer(bytes, fixture_options());
    write_fixture(*w);
    w->close();
  }
  if (std::getenv("SBNAV_REGENERATE_BAGS") != nullptr) {
    storage::testing::write_bytes(kBags + "small_zstd.mcap", bytes);
    auto r = McapReader::open_memory(bytes.data(), bytes.size());
    const ChunkInfo& third = r->summary().chunks.at(2);
    storage::testing::write_bytes(kBags + "small_truncated.mcap", bytes, third.offset + third.length / 2);
    // Seeds of the mcap_reader fuzzer: each compression, cut, and a damaged summary.
    const std::string corpus = std::string(SBNAV_SOURCE_DIR) + "/recorder/mcap/fuzz/corpus/";
    for (Compression c : {Compression::zstd, Compression::lz4, Compression::none}) {
      std::vector<uint8_t> b;
      WriterOptions o = fixture_options();
      o.compression = c;
      o.chunk_size_bytes = 600;
      auto w = open_mcap_memory_writer(b, o);
      write_fixture(*w);
      w->close();
      storage::testing::write_bytes(corpus + "small_" + to_string(c) + ".mcap", b);
      if (c == Compression::lz4) {
        storage::testing::write_bytes(corpus + "cut_lz4.mcap", b, b.size() * 2 / 3);
        b[b.size() - 60] ^= 0x55;
        storage::testing::write_bytes(corpus + "bad_summary_lz4.mcap", b);
      }
    }
  }
  EXPECT_EQ(file_bytes(kBags + "small_zstd.mcap"), bytes)
      << "the MCAP layout changed; if on purpose, run with SBNAV_REGENERATE_BAGS=1";
}

TEST(CheckedInBags, small_zstd_reads_with_its_known_contents) {
  auto r = McapReader::open(kBags + "small_zstd.mcap");
  EXPECT_TRUE(r->summary().summary_used);
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), 61u);
  EXPECT_EQ(got[0].log_time_ns, kT0);
  EXPECT_EQ(got[1].log_time_ns, kT0 + 1);  // depth
  EXPECT_EQ(got[2].log_time_ns, kT0 + 5);  // health
  EXPECT_EQ(got[2].data, (std::vector<uint8_t>{'o', 'k', 0}));
  EXPECT_EQ(got[0].data, payload(0, 48));
  EXPECT_EQ(r->metadata().at("sbnav").at("mission"), "paper_sim");
  r->verify();
}

TEST(CheckedInBags, small_truncated_is_refused_at_the_cut_chunk_and_recovered) {
  const auto full = McapReader::open(kBags + "small_zstd.mcap");
  const ChunkInfo third = full->summary().chunks.at(2);
  try {
    McapReader::open(kBags + "small_truncated.mcap");
    FAIL() << "a truncated bag opened";
  } catch (const BagError& e) {
    EXPECT_EQ(e.offset(), third.offset) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  TempDir dir;
  const RecoverReport rep = recover(kBags + "small_truncated.mcap", dir.file("r.mcap"));
  EXPECT_EQ(rep.chunks_kept, 2u);
  EXPECT_EQ(rep.damage_offset, third.offset);
  EXPECT_EQ(rep.bytes_dropped, third.length / 2);
  const auto got = read_all(*McapReader::open(dir.file("r.mcap")));
  EXPECT_EQ(got.size(), rep.messages_kept);
  EXPECT_GT(got.size(), 10u);
  EXPECT_EQ(to_json(rep).at("chunks_kept"), 2);
  EXPECT_NE(format_recover_report(rep).find("damage at offset " + std::to_string(third.offset)),
            std::string::npos);
}

TEST(MockStorage, reads_back_in_log_time_order_with_counts_and_metadata) {
  auto bag = std::make_shared<storage::testing::MockBag>();
  storage::testing::MockWriter w(bag);
  const ChannelId a = w.add_channel(make_channel("a"));
  const ChannelId b = w.add_channel(make_channel("b"));
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);
  const uint8_t x[2] = {7, 8};
  w.write({a, 0, 30, 0, x, 2});
  w.write({b, 0, 10, 0, x, 1});
  w.write({a, 1, 10, 0, x, 2});
  w.add_metadata("sbnav", {{"k", "v"}});
  EXPECT_THROW(w.write({3, 0, 0, 0, x, 1}), BagError);
  w.close();
  EXPECT_THROW(w.write({a, 0, 0, 0, x, 1}), BagError);
  storage::testing::MockReader r(bag);
  const auto got = read_all(r);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].channel, b);  // time 10, written first
  EXPECT_EQ(got[1].sequence, 1u);
  EXPECT_EQ(got[2].log_time_ns, 30u);
  const auto ch = r.channels();
  EXPECT_EQ(ch[0].message_count, 2u);
  EXPECT_EQ(ch[0].first_log_time_ns, 10u);
  EXPECT_EQ(ch[0].last_log_time_ns, 30u);
  EXPECT_EQ(r.metadata().at("sbnav").at("k"), "v");
}

TEST(MockStorage, a_full_disk_can_be_injected) {
  auto bag = std::make_shared<storage::testing::MockBag>();
  bag->fail_at_write = 2;
  storage::testing::MockWriter w(bag);
  const ChannelId a = w.add_channel(make_channel("a"));
  w.write({a, 0, 0, 0, nullptr, 0});
  w.write({a, 0, 0, 0, nullptr, 0});
  EXPECT_THROW(w.write({a, 0, 0, 0, nullptr, 0}), BagError);
  EXPECT_EQ(bag->messages.size(), 2u);
}

}  // namespace
}  // namespace sbnav::recorder::mcap
