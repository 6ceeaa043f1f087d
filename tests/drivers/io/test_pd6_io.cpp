// The PD6 DVL driver over loopback TCP against the PD6 emulator fed by a truth publisher.
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "pd6_component.hpp"
#include "dvl_outputs.hpp"
#include "io_test_util.hpp"
#include "pd6_emulator_component.hpp"
#include "sbnav/sim/emulators/pd6/pd6_emulator.hpp"
#include "sbnav/drivers/pd6/pd6.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::iotest;

constexpr double kSpeedMps = 1.2;
constexpr double kHeadingRad = 5.9;  // 338 deg
constexpr double kDepthM = 35.5;

TrueState auv(std::int64_t) { return {0.0, 0.0, kDepthM, kHeadingRad, kSpeedMps}; }

class Pd6Io : public DvlOutputsTest {
 protected:
  void SetUp() override { open("pd6_io_test"); }
  std::string dvl_yaml(int port, const std::string& extra = "") const {
    return "vehicle: auv1\nns: " + ns_ + "\nhost: 127.0.0.1\nport: " + std::to_string(port) +
           "\nhealth_period_s: 0.1\nbackoff_initial_s: 0.1\nbackoff_max_s: 0.4\n" + extra;
  }
  std::string health_name() const { return "dvl/" + ns_ + "/auv1"; }
};

int read_port(const std::string& path) {
  for (int i = 0; i < 200; ++i) {
    std::ifstream f(path);
    int port = 0;
    if (f >> port && port > 0) return port;
    std::this_thread::sleep_for(10ms);
  }
  return 0;
}

// GroundTruth -> pd6_emulator -> TCP -> dvl -> DvlVelocity, Attitude, Depth: the truth within
// the configured noise, one stamp per ensemble on all three.
TEST_F(Pd6Io, pd6_emulator_to_dvl_driver_gives_the_truth_within_noise) {
  TruthPublisher truth(*p_, ns_, {{"auv1", auv}});
  const std::string port_file = ::testing::TempDir() + "/pd6_port_" + ns_;
  struct Remove {
    std::string path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_port_file{port_file};
  Running emulator(sim::emulators::pd6::make_pd6_emulator_component(),
                   "ns: " + ns_ + "\nvehicle: auv1\nport_file: " + port_file +
                       "\nrate_hz: 20\nspeed_noise_mps: 0.002\nheading_noise_deg: 0.05\n"
                       "depth_noise_m: 0.02\naltitude_m: 12.5\nseed: 9\n");
  const int port = read_port(port_file);
  ASSERT_GT(port, 0);
  Running dvl(drivers::pd6::make_component(),
              dvl_yaml(port, "stamp_source: device\nmax_clock_offset_s: 5\n"));
  ASSERT_GE(wait_dvl(20, 10s), 20u);
  depth_.wait([](const auto& v) { return v.size() >= 20; }, 2s);
  att_.wait([](const auto& v) { return v.size() >= 20; }, 2s);
  const auto v = dvl_.all();
  const auto a = att_.all();
  const auto d = depth_.all();
  ASSERT_GE(a.size(), 20u);
  ASSERT_GE(d.size(), 20u);
  double sum = 0.0;
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_TRUE(v[k].valid());
    EXPECT_NEAR(v[k].vx_mps(), kSpeedMps, 0.01);  // 5 sigma + 1 mm/s steps
    EXPECT_NEAR(v[k].vy_mps(), 0.0, 1e-9);
    EXPECT_NEAR(v[k].bottom_range_m(), 12.5, 1e-9);
    EXPECT_NEAR(a[k].heading_rad(), kHeadingRad, 0.005);
    EXPECT_NEAR(d[k].depth_m(), kDepthM, 0.15);  // 0.1 m steps in :TS
    EXPECT_EQ(v[k].stamp_ns(), a[k].stamp_ns());
    EXPECT_EQ(v[k].stamp_ns(), d[k].stamp_ns());
    EXPECT_NEAR(static_cast<double>(v[k].stamp_ns() - utc_now_ns()) * 1e-9, 0.0, 10.0);
    EXPECT_EQ(v[k].stamp_ns() % 10'000'000, 0);  // :TS stamps come in 10 ms steps
    if (k > 0) {
      EXPECT_GT(v[k].stamp_ns(), v[k - 1].stamp_ns());
    }
    sum += v[k].vx_mps();
  }
  EXPECT_NEAR(sum / 20.0, kSpeedMps, 0.002);
  ASSERT_TRUE(health_->wait_counter(health_name(), "published", 20, 3s));
  EXPECT_EQ(health_->counter(health_name(), "pd6.garbage").value_or(99), 0u);
  EXPECT_EQ(health_->state(health_name()).value_or(0), static_cast<int>(runtime::dds::HealthState::kNormal));
}

// Garbage in the stream is counted and the good ensembles still come; the DVL vanishing and
// coming back is reported and survived.
TEST_F(Pd6Io, pd6_garbage_is_counted_and_driver_reconnects_after_emulator_restart) {
  sim::emulators::pd6::Pd6Config c;
  c.rate_hz = 20.0;
  sim::emulators::pd6::Pd6Emulator e(c);
  e.set_truth(kSpeedMps, kHeadingRad, kDepthM);
  e.start();
  Running dvl(drivers::pd6::make_component(), dvl_yaml(e.port()));
  ASSERT_GE(wait_dvl(5, 10s), 5u);
  for (int i = 0; i < 5; ++i)
    e.inject("garbage\r\n:XX,1,2\r\n:BS,+1,+2\r\n:SA,abc,1,2\r\n\x01\x02\r\n");
  std::size_t n = dvl_.all().size();
  ASSERT_GE(wait_dvl(n + 10, 5s), n + 10);
  ASSERT_TRUE(health_->wait(
      health_name(),
      [](const msg::Health& h) {
        std::uint64_t garbage = 0, unknown = 0, fields = 0;
        for (const auto& k : h.counters()) {
          if (k.name().to_string() == "pd6.garbage") garbage = k.value();
          if (k.name().to_string() == "pd6.unknown_sentence") unknown = k.value();
          if (k.name().to_string() == "pd6.bad_field_count") fields = k.value();
        }
        return garbage > 0 && unknown > 0 && fields > 0;
      },
      3s));
  for (const auto& m : dvl_.all()) EXPECT_NEAR(m.vx_mps(), kSpeedMps, 1e-3);

  e.stop();
  ASSERT_TRUE(health_->wait_counter(health_name(), "link.connect_failures", 1, 5s));
  EXPECT_EQ(health_->state(health_name()).value_or(0), static_cast<int>(runtime::dds::HealthState::kError));
  e.start();
  n = dvl_.all().size();
  ASSERT_GE(wait_dvl(n + 5, 5s), n + 5);
  ASSERT_TRUE(health_->wait_counter(health_name(), "link.connects", 2, 3s));
}

// The formatter's output parses back to what it was given.
TEST(Pd6Format, pd6_emulator_ensemble_parses_back) {
  const std::string text =
      sim::emulators::pd6::format_pd6_ensemble(1'716'000'000'120'000'000, 1.234, 0.5, 12.34, 7.5, 1.0, -2.0);
  drivers::pd6::Decoder dec;
  drivers::pd6::EnsembleBuilder b;
  std::optional<drivers::pd6::Ensemble> e;
  dec.feed(text, [&](const drivers::pd6::Sentence& s) {
    if (auto x = b.add(s)) e = x;
  });
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->complete);
  EXPECT_EQ(e->timing->time_ns, 1'716'000'000'120'000'000);
  EXPECT_NEAR(e->timing->depth_m, 12.3, 1e-9);
  EXPECT_NEAR(e->attitude->heading_rad, 0.5, 1e-4);
  const auto bv = drivers::pd6::body_velocity(*e->bottom_ship);
  EXPECT_TRUE(bv.valid);
  EXPECT_NEAR(bv.vx_mps, 1.234, 1e-12);
  EXPECT_NEAR(e->bottom_distance->range_m, 7.5, 1e-12);
  EXPECT_EQ(dec.counters().sentences, 6u);
}

}  // namespace
