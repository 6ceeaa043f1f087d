// The MCAP writer and reader together: what goes in comes out, chunked and indexed as asked.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "bag_test_util.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"

namespace sbnav::recorder::mcap {
namespace {

using storage::testing::file_bytes;
using storage::testing::make_channel;
using storage::testing::payload;
using storage::testing::read_all;
using storage::testing::StoredMessage;
using storage::testing::TempDir;

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, every_message_of_many_channels_comes_back_unchanged) {
  TempDir dir;
  const std::string path = dir.file("a.mcap");
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size_bytes = 64 * 1024;
  std::vector<StoredMessage> written;
  {
    auto w = open_mcap_writer(path, options);
    std::vector<ChannelId> ids;
    for (int c = 0; c < 40; ++c) {
      // Every fourth channel shares a schema; channel 39 is schemaless.
      Channel ch = make_channel("rt/sbnav/auv1/topic" + std::to_string(c),
                                "sbnav::msg::T" + std::to_string(c % 4));
      if (c == 39) ch.schema = Schema{};
      ids.push_back(w->add_channel(ch));
    }
    EXPECT_EQ(ids.front(), 1);
    EXPECT_EQ(ids.back(), 40);
    for (uint32_t i = 0; i < 6000; ++i) {
      StoredMessage s;
      s.channel = ids[(i * 7) % ids.size()];
      s.sequence = i;
      s.log_time_ns = 1'700'000'000'000'000'000ull + uint64_t{i} * 1'000'000;
      s.publish_time_ns = s.log_time_ns - 5000 - i;
      s.data = payload(i, (i * 37) % 700);  // includes empty payloads
      MessageView v{s.channel,         s.sequence,    s.log_time_ns,
                    s.publish_time_ns, s.data.data(), s.data.size()};
      w->write(v);
      written.push_back(std::move(s));
    }
    w->close();
  }
  auto r = McapReader::open(path);
  EXPECT_TRUE(r->summary().summary_used);
  EXPECT_EQ(r->summary().message_count, 6000u);
  EXPECT_EQ(r->summary().schema_count, 4u);
  EXPECT_EQ(r->summary().channel_count, 40u);
  EXPECT_GT(r->summary().chunks.size(), 5u);
  const std::string want = GetParam() == Compression::none ? "" : to_string(GetParam());
  for (const ChunkInfo& c : r->summary().chunks) EXPECT_EQ(c.compression, want);
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), written.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, written[i].channel) << i;
    EXPECT_EQ(got[i].sequence, written[i].sequence) << i;
    EXPECT_EQ(got[i].log_time_ns, written[i].log_time_ns) << i;
    EXPECT_EQ(got[i].publish_time_ns, written[i].publish_time_ns) << i;
    ASSERT_EQ(got[i].data, written[i].data) << i;
  }
  const auto channels = r->channels();
  ASSERT_EQ(channels.size(), 40u);
  for (const ChannelStats& c : channels) {
    uint64_t n = 0;
    uint64_t first = 0;
    uint64_t last = 0;
    for (const StoredMessage& s : written) {
      if (s.channel != c.id) continue;
      if (n++ == 0) first = s.log_time_ns;
      last = s.log_time_ns;
    }
    EXPECT_EQ(c.message_count, n) << c.channel.topic;
    EXPECT_EQ(c.first_log_time_ns, first) << c.channel.topic;
    EXPECT_EQ(c.last_log_time_ns, last) << c.channel.topic;
    EXPECT_EQ(c.channel.topic, "rt/sbnav/auv1/topic" + std::to_string(c.id - 1));
    EXPECT_EQ(c.channel.message_encoding, "cdr");
    EXPECT_EQ(c.channel.metadata.at("reliability"), "reliable");
    if (c.id == 40) {
      EXPECT_TRUE(c.channel.schema.encoding.empty());
      EXPECT_TRUE(c.channel.schema.name.empty());
    } else {
      EXPECT_EQ(c.channel.schema.name, "sbnav::msg::T" + std::to_string((c.id - 1) % 4));
      EXPECT_EQ(c.channel.schema.encoding, "omgidl");
    }
  }
  r->verify();
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::zstd, Compression::lz4, Compression::none),
                         [](const auto& p) { return to_string(p.param); });

TEST(McapWriter, closes_a_chunk_when_the_log_time_span_is_reached) {
  std::vector<uint8_t> bytes;
  WriterOptions options;
  options.chunk_duration_ns = 100'000'000;  // 100 ms
  {
    auto w = open_mcap_memory_writer(bytes, options);
    const ChannelId id = w->add_channel(make_channel("a"));
    const uint8_t b[4] = {1, 2, 3, 4};
    for (uint64_t t = 0; t < 1'000'000'000; t += 10'000'000) {  // 100 messages, 10 ms apart
      w->write({id, 0, 5'000'000'000 + t, 0, b, sizeof b});
    }
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  const auto& chunks = r->summary().chunks;
  ASSERT_EQ(chunks.size(), 10u);
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_EQ(chunks[i].message_start_time_ns, 5'000'000'000 + i * 100'000'000);
    EXPECT_EQ(chunks[i].message_end_time_ns, 5'000'000'000 + i * 100'000'000 + 90'000'000);
  }
}

TEST(McapWriter, closes_a_chunk_when_its_uncompressed_size_is_reached) {
  std::vector<uint8_t> bytes;
  WriterOptions options;
  options.chunk_size_bytes = 10'000;
  options.chunk_duration_ns = 0;
  {
    auto w = open_mcap_memory_writer(bytes, options);
    const ChannelId id = w->add_channel(make_channel("a"));
    const std::vector<uint8_t> b = payload(1, 969);  // 1000-byte Message records
    for (int i = 0; i < 95; ++i) w->write({id, 0, uint64_t(i), 0, b.data(), b.size()});
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  const auto& chunks = r->summary().chunks;
  ASSERT_EQ(chunks.size(), 10u);
  for (std::size_t i = 0; i + 1 < chunks.size(); ++i) {
    EXPECT_EQ(chunks[i].uncompressed_size, 10'000u);
  }
  EXPECT_EQ(chunks.back().uncompressed_size, 5'000u);
  EXPECT_EQ(read_all(*r).size(), 95u);
}

TEST(McapWriter, one_megabyte_messages_round_trip_each_in_its_chunk) {
  std::vector<uint8_t> bytes;
  std::vector<std::vector<uint8_t>> data;
  {
    auto w = open_mcap_memory_writer(bytes);
    const ChannelId id = w->add_channel(make_channel("image"));
    for (int i = 0; i < 5; ++i) {
      data.push_back(payload(uint64_t(i), 1 << 20));
      w->write({id, uint32_t(i), uint64_t(i) * 1000, 0, data.back().data(), data.back().size()});
    }
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  EXPECT_EQ(r->summary().chunks.size(), 5u);
  // Random bytes do not compress: stored uncompressed rather than zstd-inflated.
  for (const ChunkInfo& c : r->summary().chunks) EXPECT_EQ(c.compression, "");
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(got[i].data, data[i]);
}

TEST(McapWriter, statistics_in_the_summary_count_what_was_written) {
  std::vector<uint8_t> bytes;
  WriterOptions options;
  options.chunk_size_bytes = 2000;
  options.profile = "sbnav";
  {
    auto w = open_mcap_memory_writer(bytes, options);
    const ChannelId a = w->add_channel(make_channel("a", "T1"));
    const ChannelId b = w->add_channel(make_channel("b", "T1"));  // same schema
    const ChannelId c = w->add_channel(make_channel("c", "T2"));
    w->add_channel(make_channel("unused", "T3"));
    const uint8_t x[100] = {};
    for (int i = 0; i < 30; ++i) w->write({a, 0, uint64_t(100 + i), 0, x, sizeof x});
    for (int i = 0; i < 20; ++i) w->write({b, 0, uint64_t(200 + i), 0, x, sizeof x});
    w->write({c, 0, 50, 0, x, sizeof x});
    w->add_metadata("sbnav", {{"mission", "paper_sim"}, {"seed", "1"}});
    w->add_metadata("launch", {{"file", "x.yaml"}});
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  const FileSummary& s = r->summary();
  EXPECT_TRUE(s.summary_used);
  EXPECT_EQ(s.message_count, 51u);
  EXPECT_EQ(s.schema_count, 3u);
  EXPECT_EQ(s.channel_count, 4u);
  EXPECT_EQ(s.metadata_count, 2u);
  EXPECT_EQ(s.attachment_count, 0u);
  EXPECT_EQ(s.message_start_time_ns, 50u);
  EXPECT_EQ(s.message_end_time_ns, 219u);
  EXPECT_EQ(s.profile, "sbnav");
  EXPECT_EQ(s.library, default_library());
  EXPECT_EQ(s.chunks.size(), 51u * 131 / 2000 + 1);
  const auto ch = r->channels();
  ASSERT_EQ(ch.size(), 4u);
  EXPECT_EQ(ch[0].message_count, 30u);
  EXPECT_EQ(ch[1].message_count, 20u);
  EXPECT_EQ(ch[2].message_count, 1u);
  EXPECT_EQ(ch[3].message_count, 0u);
  EXPECT_EQ(ch[3].first_log_time_ns, 0u);
  EXPECT_EQ(ch[1].first_log_time_ns, 200u);
  EXPECT_EQ(ch[1].last_log_time_ns, 219u);
  const auto md = r->metadata();
  ASSERT_EQ(md.size(), 2u);
  EXPECT_EQ(md.at("sbnav").at("mission"), "paper_sim");
  EXPECT_EQ(md.at("sbnav").at("seed"), "1");
  EXPECT_EQ(md.at("launch").at("file"), "x.yaml");
  r->verify();
}

TEST(McapReader, delivers_log_time_order_across_overlapping_chunks_ties_in_file_order) {
  std::vector<uint8_t> bytes;
  WriterOptions options;
  options.chunk_size_bytes = 300;  // about 6 messages a chunk
  options.chunk_duration_ns = 0;
  struct In {
    uint64_t t;
    uint32_t seq;
  };
  std::vector<In> in;
  for (uint32_t i = 0; i < 400; ++i) {
    // Jitter of up to 40 ticks backwards: chunks overlap in time, and some times repeat.
    const uint64_t t = 1000 + i * 3 - (i * 7919 % 41);
    in.push_back({t, i});
  }
  in.push_back({in[100].t, 400});  // a tie with a message many chunks earlier
  in.push_back({in[100].t, 401});
  {
    auto w = open_mcap_memory_writer(bytes, options);
    const ChannelId a = w->add_channel(make_channel("a"));
    const ChannelId b = w->add_channel(make_channel("b"));
    const uint8_t x[20] = {};
    for (const In& m : in) w->write({m.seq % 2 ? a : b, m.seq, m.t, 0, x, sizeof x});
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  ASSERT_GT(r->summary().chunks.size(), 30u);
  std::vector<In> want = in;
  std::stable_sort(want.begin(), want.end(), [](const In& x, const In& y) { return x.t < y.t; });
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].log_time_ns, want[i].t) << i;
    ASSERT_EQ(got[i].sequence, want[i].seq) << i;
  }
  // First and last times per channel come from the message indexes of overlapping chunks.
  for (const ChannelStats& c : r->channels()) {
    uint64_t first = UINT64_MAX;
    uint64_t last = 0;
    for (const In& m : in) {
      if ((m.seq % 2 ? 1 : 2) != c.id) continue;
      first = std::min(first, m.t);
      last = std::max(last, m.t);
    }
    EXPECT_EQ(c.first_log_time_ns, first) << c.channel.topic;
    EXPECT_EQ(c.last_log_time_ns, last) << c.channel.topic;
  }
}

TEST(McapReader, read_stops_when_the_callback_returns_false) {
  std::vector<uint8_t> bytes;
  {
    auto w = open_mcap_memory_writer(bytes);
    const ChannelId a = w->add_channel(make_channel("a"));
    for (int i = 0; i < 10; ++i) w->write({a, 0, uint64_t(i), 0, nullptr, 0});
    w->close();
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  int n = 0;
  r->read([&](const MessageView&) { return ++n < 3; });
  EXPECT_EQ(n, 3);
}

// Found by the mcap_reader fuzzer (corpus regression_message_at_max_log_time.mcap): the read
// loop used log time 2^64 - 1 as its "no message waiting" mark, so such messages, in a chunk
// or loose (as recover writes them), ended the read and were silently dropped.
TEST(McapReader, messages_logged_at_the_largest_time_are_read) {
  for (const Compression c : {Compression::none, Compression::zstd}) {
    std::vector<uint8_t> bytes;
    WriterOptions options;
    options.compression = c;
    {
      auto w = open_mcap_memory_writer(bytes, options);
      const ChannelId a = w->add_channel(make_channel("a"));
      const uint8_t x[3] = {7, 8, 9};
      w->write({a, 0, UINT64_MAX, 0, x, sizeof x});
      w->write({a, 1, 5, 0, x, sizeof x});
      w->write({a, 2, UINT64_MAX - 1, 0, x, sizeof x});
      w->write({a, 3, UINT64_MAX, 0, x, sizeof x});
      w->close();
    }
    auto r = McapReader::open_memory(bytes.data(), bytes.size());
    const auto got = read_all(*r);
    ASSERT_EQ(got.size(), 4u) << to_string(c);
    EXPECT_EQ(got[0].log_time_ns, 5u);
    EXPECT_EQ(got[1].log_time_ns, UINT64_MAX - 1);
    EXPECT_EQ(got[2].log_time_ns, UINT64_MAX);
    EXPECT_EQ(got[2].sequence, 0u);
    EXPECT_EQ(got[3].log_time_ns, UINT64_MAX);
    EXPECT_EQ(got[3].sequence, 3u);
    r->verify();
  }
}

TEST(McapWriter, a_bag_without_messages_is_valid) {
  std::vector<uint8_t> bytes;
  {
    auto w = open_mcap_memory_writer(bytes);
    w->add_channel(make_channel("a"));
    w->close();
    w->close();  // idempotent
  }
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  EXPECT_TRUE(r->summary().summary_used);
  EXPECT_EQ(r->summary().message_count, 0u);
  EXPECT_EQ(r->summary().chunks.size(), 0u);
  EXPECT_EQ(read_all(*r).size(), 0u);
  ASSERT_EQ(r->channels().size(), 1u);
  r->verify();
}

TEST(McapWriter, misuse_is_a_bag_error) {
  std::vector<uint8_t> bytes;
  auto w = open_mcap_memory_writer(bytes);
  const ChannelId a = w->add_channel(make_channel("a"));
  EXPECT_THROW(w->write({ChannelId(a + 1), 0, 0, 0, nullptr, 0}), BagError);
  EXPECT_THROW(w->write({0, 0, 0, 0, nullptr, 0}), BagError);
  const uint8_t* null_data = nullptr;
  EXPECT_THROW(w->write({a, 0, 0, 0, null_data, 3}), BagError);
  w->close();
  EXPECT_THROW(w->write({a, 0, 0, 0, nullptr, 0}), BagError);
  EXPECT_THROW(w->add_channel(make_channel("b")), BagError);
  EXPECT_THROW(w->add_metadata("x", {}), BagError);
  EXPECT_THROW(parse_compression("gzip"), BagError);
  EXPECT_EQ(parse_compression("lz4"), Compression::lz4);
}

TEST(McapWriter, a_full_disk_is_a_clear_error_with_path_and_strerror) {
  try {
    auto w = open_mcap_writer("/dev/full");
    const ChannelId a = w->add_channel(make_channel("a"));
    const uint8_t x[8] = {};
    w->write({a, 0, 0, 0, x, sizeof x});
    w->close();
    FAIL() << "writing to /dev/full did not throw";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

TEST(McapWriter, a_write_failure_in_mid_recording_is_a_clear_error) {
  TempDir dir;
  const std::string path = dir.file("limited.mcap");
  const pid_t child = ::fork();  // the file-size limit stays in the child
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{100'000, 100'000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    int written = 0;
    try {
      auto w = open_mcap_writer(path);
      const ChannelId a = w->add_channel(make_channel("a"));
      const auto x = payload(1, 1000);
      for (; written < 100'000; ++written) {
        w->write({a, 0, uint64_t(written) * 1000, 0, x.data(), x.size()});
      }
      w->close();
    } catch (const BagError& e) {
      const std::string what = e.what();
      const bool clear = what.find(path) != std::string::npos &&
                         what.find("File too large") != std::string::npos && written > 50;
      if (!clear) std::fprintf(stderr, "unclear error after %d writes: %s\n", written, e.what());
      std::_Exit(clear ? 0 : 1);
    }
    std::_Exit(2);  // no error at all
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(McapWriter, a_path_that_cannot_be_created_is_a_clear_error) {
  try {
    open_mcap_writer("/nonexistent-dir/x.mcap");
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
  }
}

TEST(McapWriter, every_closed_chunk_is_in_the_file_before_close) {
  TempDir dir;
  const std::string path = dir.file("live.mcap");
  WriterOptions options;
  options.chunk_size_bytes = 1000;
  options.fsync_chunks = true;
  auto w = open_mcap_writer(path, options);
  const ChannelId a = w->add_channel(make_channel("a"));
  const std::vector<uint8_t> x = payload(3, 469);  // 500-byte records: a chunk every 2
  for (int i = 0; i < 7; ++i) w->write({a, 0, uint64_t(i), 0, x.data(), x.size()});
  // Three chunks closed and flushed; the seventh message waits in the open chunk.
  const std::vector<uint8_t> now = file_bytes(path);
  std::vector<uint8_t> out;
  EXPECT_EQ(recover_memory(now.data(), now.size(), out).messages_kept, 6u);
  w->close();
  auto r = McapReader::open(path);
  EXPECT_EQ(r->summary().message_count, 7u);
}

TEST(McapWriter, destruction_without_close_keeps_the_open_chunk_for_recover) {
  TempDir dir;
  const std::string path = dir.file("dropped.mcap");
  {
    auto w = open_mcap_writer(path);
    const ChannelId a = w->add_channel(make_channel("a"));
    for (int i = 0; i < 5; ++i) w->write({a, 0, uint64_t(i), 0, nullptr, 0});
  }
  EXPECT_THROW(McapReader::open(path), BagError);  // no DataEnd: not a closed bag
  const std::string fixed = dir.file("fixed.mcap");
  const RecoverReport rep = recover(path, fixed);
  EXPECT_EQ(rep.messages_kept, 5u);
  EXPECT_EQ(read_all(*McapReader::open(fixed)).size(), 5u);
}

}  // namespace
}  // namespace sbnav::recorder::mcap
