#include <gtest/gtest.h>

#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <sbnav/msg/ParticleCloudPubSubTypes.h>
#include <sbnav/msg/SoundSpeedProfilePubSubTypes.h>

#include <algorithm>
#include <array>
#include <map>
#include <condition_variable>
#include <cstdlib>
#include <string>
#include <mutex>
#include <vector>

#include "sbnav/runtime/dds/cdr.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"
#include "sbnav/runtime/dds/raw.hpp"
#include "sbnav/runtime/dds/topics.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;

TEST(DdsRuntime, shipped_profiles_give_lossless_writers_and_readers) {
  runtime::dds::load_profiles();
  auto* f = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  eprosima::fastdds::dds::DataWriterQos w;
  eprosima::fastdds::dds::DataReaderQos r;
  runtime::dds::Participant p("qos_test");
  ASSERT_EQ(p.publisher()->get_datawriter_qos_from_profile("sbnav_reliable_writer", w),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(p.subscriber()->get_datareader_qos_from_profile("sbnav_reliable_reader", r),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  (void)f;
  EXPECT_EQ(w.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.history().kind, eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(w.data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(r.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.history().kind, eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(r.data_sharing().kind(), eprosima::fastdds::dds::OFF);
}

// $SBNAV_DDS_LOG: error unless set; warning and info accepted; anything else a clear error.
TEST(DdsRuntime, dds_log_level_comes_from_the_environment_and_refuses_other_values) {
  const char* saved = std::getenv("SBNAV_DDS_LOG");
  const std::string keep = saved ? saved : "";
  ::unsetenv("SBNAV_DDS_LOG");
  EXPECT_EQ(runtime::dds::dds_log_level(), "error");
  for (const std::string level : {"error", "warning", "info"}) {
    ::setenv("SBNAV_DDS_LOG", level.c_str(), 1);
    EXPECT_EQ(runtime::dds::dds_log_level(), level);
  }
  for (const std::string bad : {"WARNING", "debug", "2"}) {
    ::setenv("SBNAV_DDS_LOG", bad.c_str(), 1);
    try {
      runtime::dds::dds_log_level();
      ADD_FAILURE() << bad << " accepted";
    } catch (const runtime::dds::DdsError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
    }
  }
  if (saved) {
    ::setenv("SBNAV_DDS_LOG", keep.c_str(), 1);
  } else {
    ::unsetenv("SBNAV_DDS_LOG");
  }
}

TEST(DdsRuntime, topic_names_follow_ros2_conventions) {
  EXPECT_EQ(runtime::dds::topic_name("", "auv1", "dvl"), "rt/sbnav/auv1/dvl");
  EXPECT_EQ(runtime::dds::topic_name("ekf", "auv1", "nav"), "rt/sbnav/ekf/auv1/nav");
}

TEST(DdsRuntime, topic_names_parse_back_into_their_parts) {
  for (const auto& [ns, vehicle, stream] :
       std::vector<std::array<std::string, 3>>{{"", "auv1", "dvl"}, {"ekf", "auv1", "nav"}}) {
    const auto t = runtime::dds::parse_topic_name(runtime::dds::topic_name(ns, vehicle, stream));
    ASSERT_TRUE(t);
    EXPECT_EQ(t->ns, ns);
    EXPECT_EQ(t->vehicle, vehicle);
    EXPECT_EQ(t->stream, stream);
  }
  // Not sbnav's form: health, other prefixes, too few or too many parts.
  for (const std::string& bad : {std::string(runtime::dds::kHealthTopic), std::string("rt/other/auv1/dvl"),
                                std::string("rt/sbnav/a/b/c/d"), std::string("sbnav/auv1/dvl"),
                                std::string("")})
    EXPECT_FALSE(runtime::dds::parse_topic_name(bad)) << bad;
}

// The raw endpoints the recorder and player use meet typed ones: bytes out equal bytes in,
// discovery reports the writer with its QoS, and the bytes decode into the type again.
TEST(DdsRuntime, raw_reader_and_writer_meet_typed_endpoints_bit_for_bit) {
  const std::string topic = runtime::dds::topic_name("test" + std::to_string(::getpid()), "auv1", "depth");
  std::mutex m;
  std::condition_variable cv;
  std::vector<runtime::dds::WriterDiscovery> found;
  runtime::dds::Participant a("typed_side"), b("raw_side", [&](const runtime::dds::WriterDiscovery& d) {
    std::lock_guard<std::mutex> lock(m);
    if (d.topic == topic) found.push_back(d);
    cv.notify_all();
  });
  // typed writer -> raw reader
  std::vector<std::vector<std::uint8_t>> raw_got;
  std::vector<runtime::dds::RawSampleInfo> infos;
  runtime::dds::RawReader raw_reader(b, topic, "sbnav::msg::Depth", runtime::dds::RawQos{}, [&](runtime::dds::RawReader& r) {
    std::vector<std::uint8_t> bytes;
    runtime::dds::RawSampleInfo info;
    while (r.take(bytes, info)) {
      std::lock_guard<std::mutex> lock(m);
      raw_got.push_back(bytes);
      infos.push_back(info);
      cv.notify_all();
    }
  });
  runtime::dds::Writer<msg::Depth, msg::DepthPubSubType> typed_writer(a, topic);
  ASSERT_TRUE(typed_writer.wait_for_readers(1, 10s));
  for (int i = 1; i <= 3; ++i) {
    msg::Depth d;
    d.stamp_ns(i);
    d.depth_m(10.0 * i);
    typed_writer.write(d);
  }
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return raw_got.size() == 3 && !found.empty(); }));
    EXPECT_EQ(found[0].type, "sbnav::msg::Depth");
    EXPECT_EQ(found[0].reliability, runtime::dds::Reliability::kReliable);
    EXPECT_EQ(found[0].durability, runtime::dds::Durability::kVolatile);
    EXPECT_FALSE(found[0].keyed);
    EXPECT_FALSE(found[0].removed);
    EXPECT_EQ(infos[0].writer, found[0].guid);
    EXPECT_FALSE(runtime::dds::guid_string(found[0].guid).empty());
  }
  runtime::dds::CdrDecoder dec;
  for (int i = 1; i <= 3; ++i) {
    msg::Depth d;
    ASSERT_TRUE((dec.decode<msg::Depth, msg::DepthPubSubType>(raw_got[i - 1].data(),
                                                                raw_got[i - 1].size(), d)));
    EXPECT_EQ(d.stamp_ns(), i);
    EXPECT_EQ(d.depth_m(), 10.0 * i);
    EXPECT_EQ(infos[i - 1].sequence, i);
  }
  const std::uint8_t garbage[3] = {0, 1, 0};
  msg::Depth d;
  EXPECT_FALSE((dec.decode<msg::Depth, msg::DepthPubSubType>(garbage, sizeof garbage, d)));

  // raw writer -> typed reader: the recorded bytes republished
  const std::string topic2 = runtime::dds::topic_name("test" + std::to_string(::getpid()), "auv2", "depth");
  std::vector<double> typed_got;
  runtime::dds::Reader<msg::Depth, msg::DepthPubSubType> typed_reader(a, topic2, [&](const msg::Depth& x) {
    std::lock_guard<std::mutex> lock(m);
    typed_got.push_back(x.depth_m());
    cv.notify_all();
  });
  runtime::dds::RawWriter raw_writer(b, topic2, "sbnav::msg::Depth", runtime::dds::RawQos{});
  ASSERT_TRUE(raw_writer.wait_for_readers(1, 10s));
  EXPECT_EQ(raw_writer.matched(), 1);
  for (const auto& bytes : raw_got) ASSERT_TRUE(raw_writer.write(bytes.data(), bytes.size()));
  EXPECT_TRUE(raw_writer.wait_for_acknowledgments(10s));
  std::unique_lock<std::mutex> lock(m);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return typed_got.size() == 3; }));
  EXPECT_EQ(typed_got, (std::vector<double>{10.0, 20.0, 30.0}));
}

// Health is transient-local with the last 32 samples: a reader that matches late, as the
// recorder does (it discovers the writer, then subscribes with the writer's durability), still
// gets a component's first messages, up to the depth; the discovery says what is offered.
TEST(DdsRuntime, health_published_before_a_late_recorder_matched_still_reaches_it) {
  runtime::dds::load_profiles();
  std::mutex m;
  std::condition_variable cv;
  std::vector<runtime::dds::WriterDiscovery> found;
  runtime::dds::Participant a("health_side");
  const std::string component = "health_test_" + std::to_string(::getpid());
  runtime::dds::HealthPublisher early(a, component + "_early");
  runtime::dds::HealthPublisher many(a, component + "_many");
  for (int i = 0; i < 5; ++i) early.publish(runtime::dds::HealthState::kBoot, {{"i", i}}, "");
  for (int i = 0; i < 40; ++i) many.publish(runtime::dds::HealthState::kNormal, {{"i", i}}, "");
  EXPECT_EQ(early.published(), 5u);
  runtime::dds::Participant b("late_recorder", [&](const runtime::dds::WriterDiscovery& d) {
    std::lock_guard<std::mutex> lock(m);
    if (d.topic == runtime::dds::kHealthTopic) found.push_back(d);
    cv.notify_all();
  });
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return found.size() >= 2; }));
    EXPECT_EQ(found[0].durability, runtime::dds::Durability::kTransientLocal);
    EXPECT_EQ(found[0].reliability, runtime::dds::Reliability::kReliable);
  }
  std::map<runtime::dds::Guid, std::vector<std::int64_t>> sequences;
  runtime::dds::RawQos q;
  q.durability = runtime::dds::Durability::kTransientLocal;
  runtime::dds::RawReader reader(b, runtime::dds::kHealthTopic, "sbnav::msg::Health", q,
                                 [&](runtime::dds::RawReader& r) {
                                   std::vector<std::uint8_t> bytes;
                                   runtime::dds::RawSampleInfo info;
                                   while (r.take(bytes, info)) {
                                     std::lock_guard<std::mutex> lock(m);
                                     sequences[info.writer].push_back(info.sequence);
                                     cv.notify_all();
                                   }
                                 });
  std::unique_lock<std::mutex> lock(m);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] {
    std::size_t n = 0;
    for (const auto& [g, v] : sequences) n += v.size();
    return n >= 5 + 32;
  }));
  ASSERT_EQ(sequences.size(), 2u);
  std::vector<std::vector<std::int64_t>> got;
  for (const auto& [g, v] : sequences) got.push_back(v);
  std::sort(got.begin(), got.end(), [](const auto& x, const auto& y) { return x.size() < y.size(); });
  EXPECT_EQ(got[0], (std::vector<std::int64_t>{1, 2, 3, 4, 5}));  // every one of them
  ASSERT_EQ(got[1].size(), 32u);                                  // the depth: the last 32
  EXPECT_EQ(got[1].front(), 9);
  EXPECT_EQ(got[1].back(), 40);
}

// fastddsgen 2.x serialises a bounded sequence of any length. The typed writer refuses a
// sample that breaks a bound of its IDL, for each kind of bounded field sbnav has: a sequence
// of structs (Health.counters <= 64), of structs with bounded strings (NavEstimate.extra <= 8)
// and of numbers (SoundSpeedProfile.depth_m, c_mps <= 10000). Unbounded sequences
// (ParticleCloud) pass. A bounded string cannot break its bound: fastddsgen makes it a
// fixed_string<N>, which keeps the first N characters. Refusals are counted per writer, per
// participant and in every Health the participant publishes.
TEST(DdsRuntime, a_sample_that_breaks_an_idl_bound_is_refused_counted_and_in_health) {
  runtime::dds::load_profiles();
  const std::string ns = "bounds" + std::to_string(::getpid());
  runtime::dds::Participant p("bounds_test");

  runtime::dds::Writer<msg::Health, msg::HealthPubSubType> health(p, runtime::dds::topic_name(ns, "auv1", "h"));
  msg::Health h;
  h.counters().resize(64);
  EXPECT_TRUE(health.write(h));
  h.counters().resize(65);
  EXPECT_EQ(msg::bounds::violation(h), "Health.counters: 65 elements, IDL bound 64");
  EXPECT_FALSE(health.write(h));
  EXPECT_EQ(health.published(), 1u);
  EXPECT_EQ(health.refused(), 1u);

  runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> nav(p, runtime::dds::topic_name(ns, "auv1", "nav"));
  msg::NavEstimate n;
  n.extra().resize(8);
  EXPECT_TRUE(nav.write(n));
  n.extra().resize(9);
  EXPECT_FALSE(nav.write(n));
  EXPECT_EQ(nav.refused(), 1u);

  runtime::dds::Writer<msg::SoundSpeedProfile, msg::SoundSpeedProfilePubSubType> ssp(
      p, runtime::dds::topic_name(ns, "auv1", "ssp"));
  msg::SoundSpeedProfile sp;
  sp.depth_m().assign(10000, 1.0);
  sp.c_mps().assign(10000, 1500.0);
  EXPECT_TRUE(ssp.write(sp));
  sp.depth_m().push_back(1.0);
  EXPECT_NE(msg::bounds::violation(sp).find("SoundSpeedProfile.depth_m: 10001"), std::string::npos);
  EXPECT_FALSE(ssp.write(sp));
  sp.depth_m().pop_back();
  sp.c_mps().push_back(1500.0);
  EXPECT_NE(msg::bounds::violation(sp).find("SoundSpeedProfile.c_mps: 10001"), std::string::npos);
  EXPECT_FALSE(ssp.write(sp));
  EXPECT_EQ(ssp.refused(), 2u);
  EXPECT_EQ(ssp.published(), 1u);

  runtime::dds::Writer<msg::ParticleCloud, msg::ParticleCloudPubSubType> cloud(
      p, runtime::dds::topic_name(ns, "auv1", "cloud"));
  msg::ParticleCloud c;
  c.x_m().assign(20000, 1.0f);
  c.y_m().assign(20000, 1.0f);
  c.weight().assign(20000, 1.0f);
  EXPECT_TRUE(msg::bounds::violation(c).empty());
  EXPECT_TRUE(cloud.write(c));

  msg::Counter named;
  named.name(std::string(100, 'x'));
  EXPECT_EQ(named.name().size(), 64u);  // the type holds the bound

  EXPECT_EQ(p.refused_out_of_bounds(), 4u);
  std::mutex m;
  std::condition_variable cv;
  std::vector<msg::Health> got;
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> reader(
      p, runtime::dds::kHealthTopic, [&](const msg::Health& x) {
        std::lock_guard<std::mutex> lock(m);
        got.push_back(x);
        cv.notify_all();
      });
  const std::string me = "bounds_test_" + std::to_string(::getpid());
  runtime::dds::HealthPublisher pub(p, me);
  ASSERT_TRUE(pub.wait_for_readers(1, 10s));
  pub.publish(runtime::dds::HealthState::kNormal, {{"own", 7}}, "");
  std::unique_lock<std::mutex> lock(m);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] {
    return std::any_of(got.begin(), got.end(), [&](const msg::Health& x) { return x.component_name() == me; });
  }));
  std::map<std::string, std::uint64_t> counters;
  for (const auto& x : got) {
    if (x.component_name() != me) continue;
    for (const auto& k : x.counters()) counters[k.name().to_string()] = k.value();
  }
  EXPECT_EQ(counters["dds.refused_out_of_bounds"], 4u);
  EXPECT_EQ(counters["own"], 7u);
}

TEST(DdsRuntime, a_raw_topic_refuses_a_second_type_under_the_same_name) {
  runtime::dds::Participant p("raw_types");
  const std::string topic = runtime::dds::topic_name("test" + std::to_string(::getpid()), "x", "blob");
  runtime::dds::RawWriter w(p, topic, "sbnav::test::A", runtime::dds::RawQos{});
  EXPECT_THROW(runtime::dds::RawWriter(p, topic, "sbnav::test::B", runtime::dds::RawQos{}), runtime::dds::DdsError);
}

// Two participants in one process: every sample arrives, in order, bit for bit.
TEST(DdsRuntime, write_does_not_drop_messages_when_reader_is_slow) {
  runtime::dds::Participant a("writer_side"), b("reader_side");
  const std::string topic = "rt/sbnav/test/" + std::to_string(::getpid()) + "/depth";
  std::mutex m;
  std::condition_variable cv;
  std::vector<double> got;
  runtime::dds::Reader<msg::Depth, msg::DepthPubSubType> reader(b, topic, [&](const msg::Depth& d) {
    if (got.size() % 1000 == 0) std::this_thread::sleep_for(1ms);  // a slow reader
    std::lock_guard<std::mutex> lock(m);
    got.push_back(d.depth_m());
    cv.notify_all();
  });
  runtime::dds::Writer<msg::Depth, msg::DepthPubSubType> writer(a, topic);
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    msg::Depth d;
    d.stamp_ns(i);
    d.depth_m(0.1 * i + 1e-13);
    writer.write(d);
  }
  std::unique_lock<std::mutex> lock(m);
  ASSERT_TRUE(cv.wait_for(lock, 30s, [&] { return got.size() == static_cast<std::size_t>(n); }))
      << got.size();
  for (int i = 0; i < n; ++i) ASSERT_EQ(got[i], 0.1 * i + 1e-13) << i;
  EXPECT_EQ(writer.published(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(reader.received(), static_cast<std::uint64_t>(n));
}

}  // namespace
