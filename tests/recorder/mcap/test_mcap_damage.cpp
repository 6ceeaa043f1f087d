// Damaged bags: truncated anywhere, bit flips, garbage, lying lengths. The reader throws a
// BagError with the offset (or, when only the summary is lost, scans and says so); recover
// keeps every complete chunk and writes a bag that reads cleanly. Never a crash.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <thread>

#include "records.hpp"  // recorder/mcap/src: the record layer
#include "bag_test_util.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"

namespace sbnav::recorder::mcap {
namespace {

using storage::testing::make_channel;
using storage::testing::payload;
using storage::testing::read_all;
using storage::testing::StoredMessage;
using storage::testing::TempDir;

struct SmallBag {
  std::vector<uint8_t> bytes;
  std::vector<StoredMessage> messages;  // in log-time (= write) order
  std::vector<ChunkInfo> chunks;
  uint64_t summary_start = 0;
};

SmallBag small_bag(Compression compression) {
  SmallBag b;
  WriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = 400;
  auto w = open_mcap_memory_writer(b.bytes, options);
  const ChannelId ids[3] = {w->add_channel(make_channel("rt/a", "A")),
                            w->add_channel(make_channel("rt/b", "B")),
                            w->add_channel(make_channel("rt/c", "A"))};
  w->add_metadata("sbnav", {{"mission", "m"}});
  for (uint32_t i = 0; i < 60; ++i) {
    StoredMessage s;
    s.channel = ids[i % 3];
    s.sequence = i;
    s.log_time_ns = 1000 + i * 10;
    s.publish_time_ns = 999 + i * 10;
    s.data = payload(i, 20 + i % 17);
    w->write(
        {s.channel, s.sequence, s.log_time_ns, s.publish_time_ns, s.data.data(), s.data.size()});
    b.messages.push_back(std::move(s));
  }
  w->close();
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());
  b.chunks = r->summary().chunks;
  uint64_t start = 0;
  std::memcpy(&start, b.bytes.data() + b.bytes.size() - 8 - 20, 8);  // Footer.summary_start
  b.summary_start = start;
  return b;
}

TEST(DamagedBag, the_small_test_bag_is_what_the_tests_assume) {
  const SmallBag b = small_bag(Compression::zstd);
  EXPECT_LT(b.bytes.size(), 8000u);
  EXPECT_GE(b.chunks.size(), 5u);
  EXPECT_GT(b.summary_start, b.chunks.back().offset + b.chunks.back().length);
  EXPECT_EQ(b.bytes[b.summary_start - 13], 0x0F);  // DataEnd right before the summary
}

// Every truncation: reader error with an offset inside the file, or (inside the summary) a
// scan that finds everything; recover keeps exactly the complete chunks.
void check_every_truncation(Compression compression) {
  const SmallBag b = small_bag(compression);
  std::size_t errors = 0;
  std::size_t scans = 0;
  for (std::size_t len = 0; len < b.bytes.size(); ++len) {
    SCOPED_TRACE("truncated to " + std::to_string(len) + " of " + std::to_string(b.bytes.size()) +
                 " bytes");
    try {
      auto r = McapReader::open_memory(b.bytes.data(), len);
      const auto got = read_all(*r);
      ++scans;
      EXPECT_GE(len, b.summary_start);
      EXPECT_FALSE(r->summary().summary_used);
      EXPECT_FALSE(r->summary().scan_reason.empty());
      EXPECT_EQ(got.size(), b.messages.size());
    } catch (const BagError& e) {
      ++errors;
      EXPECT_LT(len, b.summary_start) << e.what();
      ASSERT_TRUE(e.offset().has_value()) << e.what();
      EXPECT_LE(*e.offset(), len) << e.what();
    }

    std::vector<uint8_t> out;
    if (len < 8) {
      EXPECT_THROW(recover_memory(b.bytes.data(), len, out), BagError);
      continue;
    }
    const RecoverReport rep = recover_memory(b.bytes.data(), len, out);
    std::size_t complete = 0;
    for (const ChunkInfo& c : b.chunks) complete += c.offset + c.length <= len;
    std::size_t kept = 0;
    {
      auto full = McapReader::open_memory(b.bytes.data(), b.bytes.size());
      std::size_t chunk = 0;
      // Messages are written in time order, so the kept ones are a prefix.
      for (const ChunkInfo& c : b.chunks) {
        if (chunk++ >= complete) break;
        kept += static_cast<std::size_t>(
            std::count_if(b.messages.begin(), b.messages.end(), [&](const StoredMessage& m) {
              return m.log_time_ns >= c.message_start_time_ns &&
                     m.log_time_ns <= c.message_end_time_ns;
            }));
      }
    }
    EXPECT_EQ(rep.chunks_kept, complete);
    EXPECT_EQ(rep.messages_kept, kept);
    EXPECT_FALSE(rep.input_intact);
    ASSERT_TRUE(rep.damage_offset.has_value());
    EXPECT_LE(*rep.damage_offset, len);
    if (len < b.summary_start) {
      EXPECT_EQ(rep.bytes_dropped, len - *rep.damage_offset);
    } else {
      EXPECT_EQ(rep.bytes_dropped, 0u);
    }
    auto r = McapReader::open_memory(out.data(), out.size());
    ASSERT_TRUE(r->summary().summary_used);
    const auto got = read_all(*r);
    ASSERT_EQ(got.size(), kept);
    for (std::size_t i = 0; i < kept; ++i) ASSERT_EQ(got[i].data, b.messages[i].data);
    r->verify();
  }
  EXPECT_GT(errors, 0u);
  EXPECT_GT(scans, 0u);
}

TEST(DamagedBag, truncated_at_every_byte_zstd) { check_every_truncation(Compression::zstd); }
TEST(DamagedBag, truncated_at_every_byte_lz4) { check_every_truncation(Compression::lz4); }
TEST(DamagedBag, truncated_at_every_byte_uncompressed) {
  check_every_truncation(Compression::none);
}

TEST(DamagedBag, recover_of_an_intact_bag_is_a_byte_identical_copy) {
  for (Compression c : {Compression::zstd, Compression::lz4, Compression::none}) {
    const SmallBag b = small_bag(c);
    std::vector<uint8_t> out;
    const RecoverReport rep = recover_memory(b.bytes.data(), b.bytes.size(), out);
    EXPECT_TRUE(rep.input_intact) << format_recover_report(rep);
    EXPECT_EQ(rep.bytes_dropped, 0u);
    EXPECT_EQ(rep.messages_kept, 60u);
    EXPECT_EQ(rep.chunks_kept, b.chunks.size());
    EXPECT_EQ(rep.channels_kept, 3u);
    EXPECT_EQ(rep.schemas_kept, 2u);
    EXPECT_EQ(rep.metadata_kept, 1u);
    EXPECT_EQ(out, b.bytes) << to_string(c);
  }
}

TEST(DamagedBag, a_bit_flip_in_chunk_data_is_a_crc_error_at_the_chunk) {
  SmallBag b = small_bag(Compression::none);
  const ChunkInfo c = b.chunks[2];
  b.bytes[c.offset + c.length - 10] ^= 0x10;                         // inside a message payload
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());  // the index is intact
  try {
    read_all(*r);
    FAIL() << "no error";
  } catch (const BagError& e) {
    EXPECT_EQ(e.offset(), c.offset) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC mismatch"), std::string::npos) << e.what();
  }
  EXPECT_THROW(r->verify(), BagError);
}

TEST(DamagedBag, a_bit_flip_in_compressed_chunk_data_is_an_error_at_the_chunk) {
  SmallBag b = small_bag(Compression::zstd);
  const ChunkInfo c = b.chunks[1];
  b.bytes[c.offset + c.length - c.compressed_size / 2] ^= 0x01;
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());
  try {
    read_all(*r);
    FAIL() << "no error";
  } catch (const BagError& e) {
    EXPECT_EQ(e.offset(), c.offset) << e.what();
  }
}

TEST(DamagedBag, recover_drops_a_corrupt_chunk_and_keeps_the_ones_after_it) {
  SmallBag b = small_bag(Compression::none);
  const ChunkInfo c = b.chunks[2];
  b.bytes[c.offset + c.length - 10] ^= 0x10;
  std::vector<uint8_t> out;
  const RecoverReport rep = recover_memory(b.bytes.data(), b.bytes.size(), out);
  EXPECT_FALSE(rep.input_intact);
  EXPECT_EQ(rep.chunks_dropped, 1u);
  EXPECT_EQ(rep.chunks_kept, b.chunks.size() - 1);
  EXPECT_EQ(rep.damage_offset, c.offset);
  EXPECT_EQ(rep.bytes_dropped, c.length);
  auto r = McapReader::open_memory(out.data(), out.size());
  const auto got = read_all(*r);
  const auto in_chunk = static_cast<std::size_t>(
      std::count_if(b.messages.begin(), b.messages.end(), [&](const StoredMessage& m) {
        return m.log_time_ns >= c.message_start_time_ns && m.log_time_ns <= c.message_end_time_ns;
      }));
  EXPECT_EQ(got.size(), b.messages.size() - in_chunk);
  EXPECT_EQ(rep.messages_kept, got.size());
  r->verify();
}

TEST(DamagedBag, a_flip_outside_chunks_is_caught_by_the_data_section_crc) {
  SmallBag b = small_bag(Compression::zstd);
  // The metadata value "m" sits before the first chunk.
  const uint8_t needle[] = {'m', 'i', 's', 's', 'i', 'o', 'n', 1, 0, 0, 0, 'm'};
  auto it = std::search(b.bytes.begin(), b.bytes.end(), std::begin(needle), std::end(needle));
  ASSERT_NE(it, b.bytes.end());
  *(it + sizeof needle - 1) = 'x';
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());
  EXPECT_EQ(r->metadata().at("sbnav").at("mission"), "x");
  try {
    r->verify();
    FAIL() << "verify passed";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("data section CRC mismatch"), std::string::npos);
    EXPECT_EQ(e.offset(), b.summary_start - 13);
  }
}

TEST(DamagedBag, a_damaged_summary_falls_back_to_a_scan_that_says_why) {
  SmallBag b = small_bag(Compression::zstd);
  b.bytes[b.summary_start + 20] ^= 0xFF;
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());
  EXPECT_FALSE(r->summary().summary_used);
  EXPECT_NE(r->summary().scan_reason.find("summary CRC mismatch"), std::string::npos)
      << r->summary().scan_reason;
  EXPECT_EQ(read_all(*r).size(), 60u);
  EXPECT_EQ(r->channels().at(1).message_count, 20u);
}

TEST(DamagedBag, a_footer_pointing_outside_the_file_falls_back_to_a_scan) {
  SmallBag b = small_bag(Compression::zstd);
  const uint64_t bogus = b.bytes.size() * 2;
  std::memcpy(b.bytes.data() + b.bytes.size() - 8 - 20, &bogus, 8);
  auto r = McapReader::open_memory(b.bytes.data(), b.bytes.size());
  EXPECT_FALSE(r->summary().summary_used);
  EXPECT_EQ(read_all(*r).size(), 60u);
}

void expect_bag_error_at(const std::vector<uint8_t>& bytes, uint64_t offset,
                         const std::string& text) {
  try {
    auto r = McapReader::open_memory(bytes.data(), bytes.size());
    read_all(*r);
    FAIL() << "no error, expected: " << text;
  } catch (const BagError& e) {
    EXPECT_EQ(e.offset(), offset) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(BadFile, empty_wrong_magic_and_garbage_are_bag_errors_at_offset_0) {
  expect_bag_error_at({}, 0, "empty");
  expect_bag_error_at({0x89, 'M', 'C'}, 0, "not an MCAP bag");
  std::vector<uint8_t> wrong = small_bag(Compression::zstd).bytes;
  wrong[5] = '1';  // MCAP1: another major version
  expect_bag_error_at(wrong, 0, "wrong magic");
  for (std::size_t n : {1u, 7u, 8u, 100u, 5000u}) {
    expect_bag_error_at(payload(n, n), 0, "");
  }
  std::vector<uint8_t> out;
  EXPECT_THROW(recover_memory(wrong.data(), wrong.size(), out), BagError);
}

TEST(BadFile, garbage_after_a_valid_magic_is_an_error_with_its_offset) {
  for (uint64_t seed = 1; seed < 200; ++seed) {
    std::vector<uint8_t> bytes(detail::kMagic, detail::kMagic + 8);
    const auto junk = payload(seed, seed * 13 % 300);
    bytes.insert(bytes.end(), junk.begin(), junk.end());
    try {
      auto r = McapReader::open_memory(bytes.data(), bytes.size());
      read_all(*r);
      ADD_FAILURE() << "garbage accepted, seed " << seed;
    } catch (const BagError& e) {
      ASSERT_TRUE(e.offset().has_value()) << e.what();
      EXPECT_LE(*e.offset(), bytes.size());
    }
    std::vector<uint8_t> out;
    const RecoverReport rep = recover_memory(bytes.data(), bytes.size(), out);
    EXPECT_EQ(rep.messages_kept, 0u);
    EXPECT_TRUE(rep.damage_offset.has_value());
    auto r = McapReader::open_memory(out.data(), out.size());
    EXPECT_EQ(read_all(*r).size(), 0u);
  }
}

// Hand-made files with detail::Encoder.
std::vector<uint8_t> hand_made(const std::function<void(detail::Encoder&)>& data_section) {
  std::vector<uint8_t> b;
  detail::Encoder e(b);
  e.bytes(detail::kMagic, 8);
  std::size_t at = e.begin_record(detail::Op::header);
  e.str("");
  e.str("hand");
  e.end_record(at);
  data_section(e);
  at = e.begin_record(detail::Op::data_end);
  e.u32(0);
  e.end_record(at);
  at = e.begin_record(detail::Op::footer);
  e.u64(0);
  e.u64(0);
  e.u32(0);
  e.end_record(at);
  e.bytes(detail::kMagic, 8);
  return b;
}

void channel_and_message(detail::Encoder& e) {
  detail::encode_channel(e, 7, 0, Channel{"t", "json", {}, {}});
  const std::size_t at = e.begin_record(detail::Op::message);
  e.u16(7);
  e.u32(1);
  e.u64(50);
  e.u64(40);
  e.str("xy");  // 6 payload bytes
  e.end_record(at);
}

TEST(BadFile, a_huge_record_length_is_an_error_not_an_allocation) {
  const auto bytes = hand_made([](detail::Encoder& e) {
    e.u8(static_cast<uint8_t>(detail::Op::schema));
    e.u64(uint64_t{1} << 62);
  });
  expect_bag_error_at(bytes, 29, "claims");
}

TEST(BadFile, a_chunk_claiming_a_petabyte_is_refused_before_allocating) {
  const auto bytes = hand_made([](detail::Encoder& e) {
    detail::encode_channel(e, 1, 0, Channel{"t", "json", {}, {}});
    const std::size_t at = e.begin_record(detail::Op::chunk);
    e.u64(0);
    e.u64(0);
    e.u64(uint64_t{1} << 50);
    e.u32(0);
    e.str("zstd");
    e.u64(4);
    e.u32(0);
    e.end_record(at);
  });
  expect_bag_error_at(bytes, 59, "limit");
}

TEST(BadFile, unknown_and_padded_records_are_skipped_and_unchunked_messages_read) {
  const auto bytes = hand_made([](detail::Encoder& e) {
    std::size_t at = e.begin_record(static_cast<detail::Op>(0x90));  // a private record
    e.str("whatever");
    e.end_record(at);
    channel_and_message(e);
    at = e.begin_record(detail::Op::metadata);
    e.str("m");
    e.string_map({{"k", "v"}});
    e.u64(12345);  // padding: fields a later minor version may add
    e.end_record(at);
  });
  auto r = McapReader::open_memory(bytes.data(), bytes.size());
  EXPECT_FALSE(r->summary().summary_used);
  EXPECT_EQ(r->summary().messages_outside_chunks, 1u);
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].channel, 7);
  EXPECT_EQ(got[0].log_time_ns, 50u);
  EXPECT_EQ(got[0].data.size(), 6u);
  EXPECT_EQ(r->metadata().at("m").at("k"), "v");
  r->verify();
  std::vector<uint8_t> out;
  const RecoverReport rep = recover_memory(bytes.data(), bytes.size(), out);
  EXPECT_EQ(rep.messages_kept, 1u);
  auto r2 = McapReader::open_memory(out.data(), out.size());
  EXPECT_TRUE(r2->summary().summary_used);
  EXPECT_EQ(read_all(*r2).at(0).data, got[0].data);
}

TEST(BadFile, a_message_of_an_undefined_channel_is_an_error_at_its_offset) {
  const auto bytes = hand_made([](detail::Encoder& e) {
    const std::size_t at = e.begin_record(detail::Op::message);
    e.u16(3);
    e.u32(0);
    e.u64(0);
    e.u64(0);
    e.end_record(at);
  });
  expect_bag_error_at(bytes, 29, "unknown channel id 3");
}

TEST(BadFile, a_channel_of_an_undefined_schema_is_an_error) {
  const auto bytes = hand_made([](detail::Encoder& e) {
    detail::encode_channel(e, 1, 9, Channel{"t", "cdr", {}, {}});
  });
  expect_bag_error_at(bytes, 29, "schema id 9");
}

TEST(DamagedBag, kill_9_while_recording_keeps_every_complete_chunk) {
  TempDir dir;
  const std::string path = dir.file("killed.mcap");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    WriterOptions options;
    options.chunk_size_bytes = 4096;
    auto w = open_mcap_writer(path, options);
    const ChannelId a = w->add_channel(make_channel("rt/a"));
    const auto x = payload(1, 100);
    for (uint64_t i = 0;; ++i) w->write({a, uint32_t(i), i, i, x.data(), x.size()});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_THROW(McapReader::open(path), BagError);
  const std::string fixed = dir.file("fixed.mcap");
  const RecoverReport rep = recover(path, fixed);
  EXPECT_GT(rep.chunks_kept, 3u) << format_recover_report(rep);
  EXPECT_GT(rep.messages_kept, 100u);
  auto r = McapReader::open(fixed);
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), rep.messages_kept);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].sequence, i);  // no gap
  r->verify();
  EXPECT_THROW(recover(fixed, fixed), BagError);
}

}  // namespace
}  // namespace sbnav::recorder::mcap
