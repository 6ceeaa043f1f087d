// The player with a bag recorded before members were appended to a type (upgrade.hpp): the
// samples reach today's typed readers, with the appended members at zero, and a payload the
// bag's own schema cannot decode is counted, not published.
#include <gtest/gtest.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "support/mock_storage.hpp"
#include "support/older_schemas.hpp"
#include "sbnav/recorder/dds/player.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::recorder::dds {
namespace {

const bool kDomain = [] {
  ::setenv("SBNAV_DOMAIN", std::to_string(150 + ::getpid() % 80).c_str(), 1);
  return true;
}();

const char* const kOldDvl = sbnav::test::kDvlVelocityBeforeWaterTrack;

using recorder::storage::testing::MockBag;
using recorder::storage::testing::MockReader;

MockReader old_dvl_bag(const std::string& topic, int n, bool with_a_broken_one) {
  recorder::storage::Channel c;
  c.topic = topic;
  c.message_encoding = "cdr";
  c.schema = {"sbnav::msg::DvlVelocity", "omgidl", kOldDvl};
  c.metadata = {{"dds_type", "sbnav::msg::DvlVelocity"}, {"reliability", "reliable"}, {"durability", "volatile"}};
  auto bag = std::make_shared<MockBag>();
  bag->channels.push_back(c);
  const auto reg = recorder::schema::TypeRegistry::from_idl(kOldDvl);
  for (int k = 0; k < n; ++k) {
    auto bytes = recorder::schema::encode_cdr(
        reg, "sbnav::msg::DvlVelocity",
        {{"stamp_ns", 100'000'000LL * k}, {"vx_mps", 1.0 + 0.01 * k}, {"vy_mps", 0.0}, {"vz_mps", 0.0},
         {"valid", k % 2 == 0}, {"bottom_range_m", 20.0}});
    if (with_a_broken_one && k == 3) bytes.resize(9);  // cut inside vx_mps
    bag->messages.push_back({1, static_cast<uint32_t>(k + 1), 1'000'000'000ull + 100'000'000ull * static_cast<uint64_t>(k), 0,
                             std::move(bytes)});
  }
  return MockReader(bag);
}

struct DvlCollector {
  DvlCollector(runtime::dds::Participant& p, const std::string& topic)
      : reader(p, topic, [this](const msg::DvlVelocity& d) {
          std::lock_guard<std::mutex> lock(m);
          got.push_back(d);
        }) {}
  std::vector<msg::DvlVelocity> samples() {
    std::lock_guard<std::mutex> lock(m);
    return got;
  }
  std::mutex m;
  std::vector<msg::DvlVelocity> got;
  runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType> reader;
};

TEST(PlayerUpgrade, an_older_bags_dvl_samples_reach_todays_readers_with_water_track_false) {
  const std::string topic = "rt/sbnav/test" + std::to_string(::getpid()) + "/old_dvl";
  MockReader bag = old_dvl_bag(topic, 20, false);
  runtime::dds::Participant sub("player_upgrade_sub");
  DvlCollector c(sub, topic);
  PlayOptions o;
  o.fast = true;
  o.wait_for_readers = 1;
  const PlayStats s = play(bag, o);
  EXPECT_EQ(s.published, 20u);
  EXPECT_EQ(s.upgraded, 20u);
  EXPECT_EQ(s.undecodable, 0u);
  const auto got = c.samples();  // acknowledged before play returned
  ASSERT_EQ(got.size(), 20u);
  for (int k = 0; k < 20; ++k) {
    const auto& d = got[static_cast<std::size_t>(k)];
    EXPECT_EQ(d.stamp_ns(), 100'000'000LL * k);
    EXPECT_EQ(d.vx_mps(), 1.0 + 0.01 * k);
    EXPECT_EQ(d.valid(), k % 2 == 0);
    EXPECT_EQ(d.bottom_range_m(), 20.0);
    EXPECT_FALSE(d.water_track());
  }
}

TEST(PlayerUpgrade, a_payload_its_own_schema_cannot_decode_is_counted_and_not_published) {
  const std::string topic = "rt/sbnav/test" + std::to_string(::getpid()) + "/old_dvl_broken";
  MockReader bag = old_dvl_bag(topic, 6, true);
  runtime::dds::Participant sub("player_upgrade_broken");
  DvlCollector c(sub, topic);
  PlayOptions o;
  o.fast = true;
  o.wait_for_readers = 1;
  const PlayStats s = play(bag, o);
  EXPECT_EQ(s.published, 5u);
  EXPECT_EQ(s.upgraded, 5u);
  EXPECT_EQ(s.undecodable, 1u);
  EXPECT_EQ(c.samples().size(), 5u);
}

}  // namespace
}  // namespace sbnav::recorder::dds
