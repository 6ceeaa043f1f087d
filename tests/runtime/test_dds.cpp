#include <gtest/gtest.h>

#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <condition_variable>
#include <cstdlib>
#include <string>
#include <mutex>
#include <vector>

#include "sbnav/runtime/dds.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;

TEST(DdsRuntime, shipped_profiles_give_lossless_writers_and_readers) {
  rt::load_profiles();
  auto* f = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  eprosima::fastdds::dds::DataWriterQos w;
  eprosima::fastdds::dds::DataReaderQos r;
  rt::Participant p("qos_test");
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
  EXPECT_EQ(rt::dds_log_level(), "error");
  for (const std::string level : {"error", "warning", "info"}) {
    ::setenv("SBNAV_DDS_LOG", level.c_str(), 1);
    EXPECT_EQ(rt::dds_log_level(), level);
  }
  for (const std::string bad : {"WARNING", "debug", "2"}) {
    ::setenv("SBNAV_DDS_LOG", bad.c_str(), 1);
    try {
      rt::dds_log_level();
      ADD_FAILURE() << bad << " accepted";
    } catch (const rt::DdsError& e) {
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
  EXPECT_EQ(rt::topic_name("", "auv1", "dvl"), "rt/sbnav/auv1/dvl");
  EXPECT_EQ(rt::topic_name("ekf", "auv1", "nav"), "rt/sbnav/ekf/auv1/nav");
}

// Two participants in one process: every sample arrives, in order, bit for bit.
TEST(DdsRuntime, write_does_not_drop_messages_when_reader_is_slow) {
  rt::Participant a("writer_side"), b("reader_side");
  const std::string topic = "rt/sbnav/test/" + std::to_string(::getpid()) + "/depth";
  std::mutex m;
  std::condition_variable cv;
  std::vector<double> got;
  rt::Reader<msg::Depth, msg::DepthPubSubType> reader(b, topic, [&](const msg::Depth& d) {
    if (got.size() % 1000 == 0) std::this_thread::sleep_for(1ms);  // a slow reader
    std::lock_guard<std::mutex> lock(m);
    got.push_back(d.depth_m());
    cv.notify_all();
  });
  rt::Writer<msg::Depth, msg::DepthPubSubType> writer(a, topic);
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
