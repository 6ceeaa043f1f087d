// The MCAP project's conformance files (shared/data/mcap_conformance): the reader finds every
// record their .json lists, with or without summary, chunks, padding or schema.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bag_test_util.hpp"
#include "sbnav/recorder/mcap/bag_info.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"

namespace sbnav::recorder::mcap {
namespace {

using storage::testing::read_all;
using storage::testing::StoredMessage;

const std::string kDir = std::string(SBNAV_SOURCE_DIR) + "/../shared/data/mcap_conformance/";

struct Expected {
  std::vector<StoredMessage> messages;  // file order
  std::map<uint16_t, nlohmann::json> channels;
  std::map<uint16_t, nlohmann::json> schemas;
  bool has_summary = false;
};

nlohmann::json field(const nlohmann::json& record, const std::string& name) {
  for (const auto& f : record.at("fields")) {
    if (f.at(0) == name) return f.at(1);
  }
  throw std::runtime_error("no field " + name);
}

uint64_t num(const nlohmann::json& j) { return std::stoull(j.get<std::string>()); }

Expected expected(const std::string& name) {
  std::ifstream in(kDir + name + ".json");
  const nlohmann::json j = nlohmann::json::parse(in);
  Expected e;
  for (const auto& rec : j.at("records")) {
    const std::string type = rec.at("type");
    if (type == "Message") {
      StoredMessage m;
      m.channel = static_cast<ChannelId>(num(field(rec, "channel_id")));
      m.sequence = static_cast<uint32_t>(num(field(rec, "sequence")));
      m.log_time_ns = num(field(rec, "log_time"));
      m.publish_time_ns = num(field(rec, "publish_time"));
      for (const auto& b : field(rec, "data")) m.data.push_back(static_cast<uint8_t>(num(b)));
      e.messages.push_back(std::move(m));
    } else if (type == "Channel") {
      e.channels[static_cast<uint16_t>(num(field(rec, "id")))] = rec;
    } else if (type == "Schema") {
      e.schemas[static_cast<uint16_t>(num(field(rec, "id")))] = rec;
    } else if (type == "Footer") {
      e.has_summary = num(field(rec, "summary_start")) != 0;
    }
  }
  return e;
}

class Conformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kDir + GetParam() + ".mcap")) {
      GTEST_SKIP() << "conformance files not found in " << kDir
                   << " (the shared/ folder beside the repository)";
    }
  }
};

void expect_same_messages(const std::vector<StoredMessage>& got, std::vector<StoredMessage> want) {
  std::stable_sort(want.begin(), want.end(),
                   [](const auto& a, const auto& b) { return a.log_time_ns < b.log_time_ns; });
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, want[i].channel) << i;
    EXPECT_EQ(got[i].sequence, want[i].sequence) << i;
    EXPECT_EQ(got[i].log_time_ns, want[i].log_time_ns) << i;
    EXPECT_EQ(got[i].publish_time_ns, want[i].publish_time_ns) << i;
    EXPECT_EQ(got[i].data, want[i].data) << i;
  }
}

TEST_P(Conformance, reader_finds_every_listed_record) {
  const Expected e = expected(GetParam());
  auto r = McapReader::open(kDir + GetParam() + ".mcap");
  EXPECT_EQ(r->summary().summary_used, e.has_summary) << r->summary().scan_reason;
  EXPECT_EQ(r->summary().message_count, e.messages.size());
  EXPECT_EQ(r->summary().schema_count, e.schemas.size());
  const auto channels = r->channels();
  ASSERT_EQ(channels.size(), e.channels.size());
  for (const ChannelStats& c : channels) {
    const nlohmann::json& want = e.channels.at(c.id);
    EXPECT_EQ(c.channel.topic, field(want, "topic").get<std::string>());
    EXPECT_EQ(c.channel.message_encoding, field(want, "message_encoding").get<std::string>());
    std::map<std::string, std::string> md = field(want, "metadata");
    EXPECT_EQ(c.channel.metadata, md);
    const uint64_t schema_id = num(field(want, "schema_id"));
    if (schema_id == 0) {
      EXPECT_TRUE(c.channel.schema.encoding.empty());
    } else {
      const nlohmann::json& s = e.schemas.at(static_cast<uint16_t>(schema_id));
      EXPECT_EQ(c.channel.schema.name, field(s, "name").get<std::string>());
      EXPECT_EQ(c.channel.schema.encoding, field(s, "encoding").get<std::string>());
      std::string data;
      for (const auto& b : field(s, "data")) data.push_back(static_cast<char>(num(b)));
      EXPECT_EQ(c.channel.schema.data, data);
    }
    const auto n = static_cast<uint64_t>(std::count_if(
        e.messages.begin(), e.messages.end(), [&](const auto& m) { return m.channel == c.id; }));
    EXPECT_EQ(c.message_count, n);
  }
  expect_same_messages(read_all(*r), e.messages);
  r->verify();
}

TEST_P(Conformance, recover_copies_it_losslessly_into_an_indexed_bag) {
  const Expected e = expected(GetParam());
  const std::vector<uint8_t> in = storage::testing::file_bytes(kDir + GetParam() + ".mcap");
  std::vector<uint8_t> out;
  const RecoverReport rep = recover_memory(in.data(), in.size(), out);
  EXPECT_TRUE(rep.input_intact) << format_recover_report(rep);
  EXPECT_FALSE(rep.damage_offset.has_value());
  EXPECT_EQ(rep.messages_kept, e.messages.size());
  EXPECT_EQ(rep.bytes_dropped, 0u);
  auto r = McapReader::open_memory(out.data(), out.size());
  EXPECT_TRUE(r->summary().summary_used);
  EXPECT_EQ(r->channels().size(), e.channels.size());
  expect_same_messages(read_all(*r), e.messages);
  r->verify();
}

TEST_P(Conformance, info_reports_the_counts) {
  const Expected e = expected(GetParam());
  const BagInfo info = bag_info(kDir + GetParam() + ".mcap");
  EXPECT_EQ(info.message_count, e.messages.size());
  EXPECT_EQ(info.channels.size(), e.channels.size());
  EXPECT_EQ(info.summary_used, e.has_summary);
  if (!e.has_summary) {
    EXPECT_NE(info.scan_reason.find("summary_start = 0"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Files, Conformance,
                         ::testing::Values("OneMessage", "OneMessage-ch-chx-mx-pad-rch-rsh-st-sum",
                                           "TenMessages-ch-chx-mx-rch-rsh-st-sum",
                                           "OneSchemalessMessage-ch-chx-mx-st-sum"),
                         [](const auto& p) {
                           std::string n = p.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
}  // namespace sbnav::recorder::mcap
