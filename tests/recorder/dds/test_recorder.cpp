// The recorder's DDS side: discovery, raw-bytes readers on typed writers, counts per writer,
// loss from sequence numbers, filters, mission-time chunk flushes, storage failures.

#include <gtest/gtest.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <unistd.h>

#include <cstdlib>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/mock_storage.hpp"
#include "sbnav/recorder/dds/player.hpp"
#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::recorder::dds {
namespace {

using namespace std::chrono_literals;

// A private DDS domain for this test process: the recorder's discovery must not see other
// tests' writers.
const bool kDomain = [] {
  ::setenv("SBNAV_DOMAIN", std::to_string(150 + ::getpid() % 80).c_str(), 1);
  return true;
}();

using recorder::storage::testing::MockBag;
using recorder::storage::testing::MockReader;
using recorder::storage::testing::MockWriter;
using Stored = recorder::storage::testing::StoredMessage;

/// The storage a recorder writes into in these tests: the shared in-memory mock. The recorder
/// serialises its storage calls, so the mock needs no lock of its own.
struct MemoryStorage {
  std::shared_ptr<MockBag> bag = std::make_shared<MockBag>();
  MockWriter writer{bag};
};

std::string unique_topic(const std::string& stream) {
  return "rt/sbnav/test" + std::to_string(::getpid()) + "/" + stream;
}

msg::NavEstimate estimate(int k) {
  msg::NavEstimate e;
  e.stamp_ns(static_cast<long long>(k) * 100'000'000);  // 10 Hz of mission time
  e.estimator("ekf");
  e.x_m(1.5 * k);
  e.y_m(-2.25 * k);
  e.cov_xx_m2(4.0);
  e.ranges_accepted(static_cast<uint32_t>(k));
  return e;
}

TEST(Recorder, records_typed_writers_as_raw_cdr_with_schema_counts_and_times) {
  (void)kDomain;
  runtime::dds::Participant pub("recorder_test_pub");
  const std::string nav = unique_topic("nav"), truth = unique_topic("truth");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(pub, nav);
  runtime::dds::Writer<msg::GroundTruth, msg::GroundTruthPubSubType> wt(pub, truth);
  MemoryStorage storage;
  RecorderOptions o;
  o.topics = {nav, truth};
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(2, 10s));
  ASSERT_TRUE(w.wait_for_readers(1, 10s));
  ASSERT_TRUE(wt.wait_for_readers(1, 10s));
  const auto before_ns = static_cast<uint64_t>(
      std::chrono::system_clock::now().time_since_epoch() / std::chrono::nanoseconds(1));
  for (int k = 0; k < 50; ++k) w.write(estimate(k));
  msg::GroundTruth g;
  g.stamp_ns(7);
  g.x_m(3.0);
  wt.write(g);
  ASSERT_TRUE(w.wait_for_acknowledgments(10s));
  ASSERT_TRUE(wt.wait_for_acknowledgments(10s));
  rec.stop();

  ASSERT_EQ(storage.bag->channels.size(), 2u);
  const recorder::storage::Channel* nav_ch = nullptr;
  recorder::storage::ChannelId nav_id = 0;
  for (std::size_t i = 0; i < storage.bag->channels.size(); ++i)
    if (storage.bag->channels[i].topic == nav) {
      nav_ch = &storage.bag->channels[i];
      nav_id = static_cast<recorder::storage::ChannelId>(i + 1);
    }
  ASSERT_NE(nav_ch, nullptr);
  EXPECT_EQ(nav_ch->message_encoding, "cdr");
  EXPECT_EQ(nav_ch->schema.name, "sbnav::msg::NavEstimate");
  EXPECT_EQ(nav_ch->schema.encoding, "omgidl");
  EXPECT_NE(nav_ch->schema.data.find("struct NavEstimate"), std::string::npos);
  EXPECT_EQ(nav_ch->metadata.at("reliability"), "reliable");
  EXPECT_EQ(nav_ch->metadata.at("durability"), "volatile");

  ASSERT_EQ(storage.bag->messages.size(), 51u);
  int k = 0;
  for (const auto& m : storage.bag->messages) {
    if (m.channel != nav_id) continue;
    // The bytes are the writer's serialization: the generated type decodes them.
    msg::NavEstimatePubSubType pst;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(m.data.size()));
    std::memcpy(payload.data, m.data.data(), m.data.size());
    payload.length = static_cast<uint32_t>(m.data.size());
    msg::NavEstimate e;
    ASSERT_TRUE(pst.deserialize(&payload, &e));
    EXPECT_EQ(e, estimate(k));
    EXPECT_EQ(m.sequence, static_cast<uint32_t>(k + 1));
    EXPECT_GE(m.log_time_ns, before_ns);
    EXPECT_GE(m.publish_time_ns, before_ns - 1'000'000'000ull);  // source clock, same host
    EXPECT_LE(m.publish_time_ns, m.log_time_ns + 1'000'000'000ull);
    ++k;
  }
  EXPECT_EQ(k, 50);

  const RecorderStats s = rec.stats();
  ASSERT_EQ(s.topics.size(), 2u);
  EXPECT_EQ(s.messages, 51u);
  EXPECT_EQ(s.lost, 0u);
  const auto& tn = s.topics[0].topic == nav ? s.topics[0] : s.topics[1];
  EXPECT_EQ(tn.received, 50u);
  ASSERT_EQ(tn.writers.size(), 1u);
  EXPECT_EQ(tn.writers[0].first_sequence, 1);
  EXPECT_EQ(tn.writers[0].last_sequence, 50);
  const auto j = s.to_json();
  EXPECT_EQ(j["topics"][nav]["received"], 50);
  EXPECT_EQ(j["lost"], 0);
}

TEST(Recorder, samples_written_before_it_matched_are_counted_lost_from_the_sequence) {
  runtime::dds::Participant pub("recorder_test_late");
  const std::string nav = unique_topic("late_nav");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(pub, nav);
  for (int k = 0; k < 5; ++k) w.write(estimate(k));  // nobody listens: gone for a volatile reader
  MemoryStorage storage;
  RecorderOptions o;
  o.topics = {nav};
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(1, 10s));
  ASSERT_TRUE(w.wait_for_readers(1, 10s));
  for (int k = 5; k < 8; ++k) w.write(estimate(k));
  ASSERT_TRUE(w.wait_for_acknowledgments(10s));
  rec.stop();
  const RecorderStats s = rec.stats();
  ASSERT_EQ(s.topics.size(), 1u);
  EXPECT_EQ(s.topics[0].received, 3u);
  EXPECT_EQ(s.topics[0].lost, 5u);
  EXPECT_EQ(s.lost, 5u);
  EXPECT_EQ(s.topics[0].writers.at(0).first_sequence, 6);
}

TEST(Recorder, exclude_regex_refuses_a_topic_and_says_so) {
  runtime::dds::Participant pub("recorder_test_excl");
  const std::string keep = unique_topic("keep/nav"), drop = unique_topic("drop/nav");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> wk(pub, keep);
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> wd(pub, drop);
  MemoryStorage storage;
  RecorderOptions o;
  o.topics = {keep, drop};
  o.exclude = "/drop/";
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(1, 10s));
  ASSERT_TRUE(wk.wait_for_readers(1, 10s));
  wk.write(estimate(1));
  wd.write(estimate(2));
  ASSERT_TRUE(wk.wait_for_acknowledgments(10s));
  std::this_thread::sleep_for(200ms);
  rec.stop();
  const RecorderStats s = rec.stats();
  ASSERT_EQ(s.topics.size(), 1u);
  EXPECT_EQ(s.topics[0].topic, keep);
  ASSERT_EQ(s.refused.size(), 1u);
  EXPECT_EQ(s.refused[0].first, drop);
  EXPECT_EQ(s.refused[0].second, "excluded");
  EXPECT_EQ(wd.matched(), 0);
}

TEST(Recorder, chunks_are_flushed_every_second_of_mission_time) {
  runtime::dds::Participant pub("recorder_test_chunks");
  const std::string nav = unique_topic("chunk_nav");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(pub, nav);
  MemoryStorage storage;
  RecorderOptions o;
  o.topics = {nav};
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(1, 10s));
  ASSERT_TRUE(w.wait_for_readers(1, 10s));
  for (int k = 0; k <= 100; ++k) w.write(estimate(k));  // 0 .. 10 s at 10 Hz
  ASSERT_TRUE(w.wait_for_acknowledgments(10s));
  rec.stop();
  // A chunk holds the samples of [t0, t0 + 1 s): flushes before the samples at 1 s, 2 s...
  std::vector<std::size_t> expected;
  for (std::size_t s = 1; s <= 10; ++s) expected.push_back(10 * s);
  EXPECT_EQ(storage.bag->flush_after, expected);
}

// On the mission clock (a simulation), log_time is each message's mission stamp, as rosbag2
// logs with use_sim_time, so a mission simulated in a fraction of a second still spans its
// 10 s; a message without a mission stamp (Health, on the wall clock) is logged at the latest
// mission stamp received before it. publish_time stays the DDS source time (wall clock).
TEST(Recorder, on_the_mission_clock_log_time_is_the_messages_mission_stamp) {
  runtime::dds::Participant pub("recorder_test_mission_clock");
  const std::string nav = unique_topic("mc_nav");
  const std::string health = unique_topic("mc_health");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(pub, nav);
  runtime::dds::Writer<msg::Health, msg::HealthPubSubType> wh(pub, health);
  MemoryStorage storage;
  RecorderOptions o;
  o.topics = {nav, health};
  o.clock = BagClock::kMission;
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(2, 10s));
  ASSERT_TRUE(w.wait_for_readers(1, 10s));
  ASSERT_TRUE(wh.wait_for_readers(1, 10s));
  const auto before_ns = static_cast<uint64_t>(
      std::chrono::system_clock::now().time_since_epoch() / std::chrono::nanoseconds(1));
  msg::Health h;
  h.stamp_ns(static_cast<long long>(before_ns));
  h.component_name("test");
  wh.write(h);  // before any mission stamp: at 0
  ASSERT_TRUE(wh.wait_for_acknowledgments(10s));
  for (int k = 0; k <= 100; ++k) w.write(estimate(k));  // 0 .. 10 s at 10 Hz
  ASSERT_TRUE(w.wait_for_acknowledgments(10s));
  wh.write(h);  // after the one at 10 s
  ASSERT_TRUE(wh.wait_for_acknowledgments(10s));
  rec.stop();
  ASSERT_EQ(storage.bag->messages.size(), 103u);
  std::vector<uint64_t> nav_times, health_times;
  for (const auto& m : storage.bag->messages) {
    const bool is_nav = storage.bag->channels.at(m.channel - 1).topic == nav;
    (is_nav ? nav_times : health_times).push_back(m.log_time_ns);
    EXPECT_GE(m.publish_time_ns, before_ns - 1'000'000'000ull);  // still the source clock
  }
  ASSERT_EQ(nav_times.size(), 101u);
  for (std::size_t k = 0; k < nav_times.size(); ++k) EXPECT_EQ(nav_times[k], k * 100'000'000ull) << k;
  EXPECT_EQ(health_times, (std::vector<uint64_t>{0, 10'000'000'000ull}));
  EXPECT_EQ(to_string(BagClock::kMission), std::string("mission"));
  EXPECT_EQ(parse_bag_clock("utc"), BagClock::kUtc);
  EXPECT_THROW(parse_bag_clock("gps"), std::invalid_argument);
}

TEST(Recorder, a_storage_failure_stops_writing_is_reported_and_samples_are_still_counted) {
  runtime::dds::Participant pub("recorder_test_full");
  const std::string nav = unique_topic("full_nav");
  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(pub, nav);
  MemoryStorage storage;
  storage.bag->fail_at_write = 3;
  RecorderOptions o;
  o.topics = {nav};
  Recorder rec(o, storage.writer);
  ASSERT_TRUE(rec.wait_for_topics(1, 10s));
  ASSERT_TRUE(w.wait_for_readers(1, 10s));
  for (int k = 0; k < 10; ++k) w.write(estimate(k));
  ASSERT_TRUE(w.wait_for_acknowledgments(10s));
  rec.stop();
  EXPECT_EQ(storage.bag->messages.size(), 3u);
  EXPECT_NE(rec.failure().find("No space left on device"), std::string::npos);
  const RecorderStats s = rec.stats();
  EXPECT_EQ(s.topics.at(0).received, 10u);
  EXPECT_NE(s.storage_error.find("No space left on device"), std::string::npos);
}

TEST(Recorder, leading_int64_reads_both_byte_orders_and_refuses_short_or_unknown_payloads) {
  const uint8_t le[12] = {0, 1, 0, 0, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01};
  const uint8_t be[12] = {0, 0, 0, 0, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08};
  EXPECT_EQ(leading_int64(le, 12), 0x0102030405060708);
  EXPECT_EQ(leading_int64(be, 12), 0x0102030405060708);
  EXPECT_EQ(leading_int64(le, 11), std::nullopt);
  const uint8_t pl[12] = {0, 3, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8};  // PL_CDR_LE: not plain
  EXPECT_EQ(leading_int64(pl, 12), std::nullopt);
  EXPECT_TRUE(mission_stamped("sbnav::msg::NavEstimate"));
  EXPECT_FALSE(mission_stamped("sbnav::msg::Health"));  // wall clock
  EXPECT_FALSE(mission_stamped("geometry_msgs::msg::Pose"));
}

// A recorded bag of `n` NavEstimates 0.1 s apart in log time, on `topic`.
MockReader nav_bag(const std::string& topic, int n) {
  recorder::storage::Channel c;
  c.topic = topic;
  c.message_encoding = "cdr";
  c.schema = *builtin_schema("sbnav::msg::NavEstimate");
  c.metadata = {{"dds_type", "sbnav::msg::NavEstimate"}, {"reliability", "reliable"},
                {"durability", "volatile"}};
  auto bag = std::make_shared<MockBag>();
  bag->channels.push_back(c);
  msg::NavEstimatePubSubType pst;
  for (int k = 0; k < n; ++k) {
    msg::NavEstimate e = estimate(k);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(pst.m_typeSize);
    EXPECT_TRUE(pst.serialize(&e, &payload));
    bag->messages.push_back({1, static_cast<uint32_t>(k + 1),
                             1'000'000'000ull + 100'000'000ull * static_cast<uint64_t>(k), 0,
                             std::vector<uint8_t>(payload.data, payload.data + payload.length)});
  }
  return MockReader(bag);
}

struct Collector {
  Collector(runtime::dds::Participant& p, const std::string& topic)
      : reader(p, topic, [this](const msg::NavEstimate& e) {
          std::lock_guard<std::mutex> lock(m);
          got.push_back(e);
        }) {}
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return got.size();
  }
  std::mutex m;
  std::vector<msg::NavEstimate> got;
  runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType> reader;
};

TEST(Player, fast_play_republishes_every_sample_unchanged_on_the_remapped_topic) {
  const std::string from = unique_topic("play_nav"), to = unique_topic("play_nav_remapped");
  MockReader bag = nav_bag(from, 200);
  runtime::dds::Participant sub("player_test_sub");
  Collector c(sub, to);
  PlayOptions o;
  o.fast = true;
  o.remap = parse_remaps({from + ":=" + to});
  o.wait_for_readers = 1;
  const PlayStats s = play(bag, o);
  EXPECT_EQ(s.published, 200u);
  EXPECT_EQ(s.per_topic.at(to), 200u);
  ASSERT_EQ(c.size(), 200u);  // acknowledged before play returned
  for (int k = 0; k < 200; ++k) EXPECT_EQ(c.got[static_cast<std::size_t>(k)], estimate(k)) << k;
}

TEST(Player, paced_play_follows_log_time_at_the_rate_and_start_skips) {
  const std::string topic = unique_topic("paced_nav");
  MockReader bag = nav_bag(topic, 11);  // 1.0 s of log time
  runtime::dds::Participant sub("player_test_paced");
  Collector c(sub, topic);
  PlayOptions o;
  o.rate = 2.0;     // 0.5 s of wall time for the bag...
  o.start_s = 0.45; // ...minus the first 0.45 s of it (5 samples): 0.275 s
  o.wait_for_readers = 1;
  const auto t0 = std::chrono::steady_clock::now();
  const PlayStats s = play(bag, o);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(s.skipped, 5u);
  EXPECT_EQ(s.published, 6u);
  EXPECT_GE(wall_s, 0.24);  // never faster than the bag at 2x
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c.got.front(), estimate(5));
}

TEST(Player, topic_filters_loop_and_bad_arguments) {
  const std::string topic = unique_topic("filter_nav");
  {
    MockReader bag = nav_bag(topic, 3);
    PlayOptions o;
    o.fast = true;
    o.exclude = "filter_";
    EXPECT_EQ(play(bag, o).published, 0u);
  }
  {
    MockReader bag = nav_bag(topic, 3);
    runtime::dds::Participant sub("player_test_loop");
    Collector c(sub, topic);
    std::atomic<bool> stop{false};
    PlayOptions o;
    o.fast = true;
    o.loop = true;
    o.wait_for_readers = 1;
    std::thread stopper([&] {
      while (c.size() < 9) std::this_thread::sleep_for(1ms);
      stop = true;
    });
    const PlayStats s = play(bag, o, &stop);
    stopper.join();
    EXPECT_GE(s.loops, 2u);
    EXPECT_GE(s.published, 9u);
  }
  MockReader bag = nav_bag(topic, 3);
  PlayOptions o;
  o.topics = {"rt/nope"};
  EXPECT_THROW(play(bag, o), std::runtime_error);
  o.topics.clear();
  o.remap = {{"rt/nope", "rt/x"}};
  EXPECT_THROW(play(bag, o), std::runtime_error);
  EXPECT_THROW(parse_remaps({"a:="}), std::invalid_argument);
  EXPECT_THROW(parse_remaps({"a"}), std::invalid_argument);
  EXPECT_THROW(parse_remaps({"a:=b", "a:=c"}), std::invalid_argument);
  EXPECT_EQ(parse_remaps({"a:=b"}).at("a"), "b");
}

}  // namespace
}  // namespace sbnav::recorder::dds
