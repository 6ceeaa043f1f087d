// Extra states through the estimator component: NavEstimate carries them, bad ones (over
// the bound, a name too long, NaN) are refused or counted, never a crash, and a process that
// dies resumes from its checkpoint with them. The estimator is the test type of
// tests/support/extras_estimator.hpp, registered at run time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <sbnav/msg/AcousticRangePubSubTypes.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "estimator_component.hpp"
#include "nav_message.hpp"
#include "sbnav/runtime/dds/component.hpp"
#include "sbnav/runtime/dds/dds.hpp"

#include "support/extras_estimator.hpp"
#include "support/inbox.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr std::int64_t kSNs = 1'000'000'000;
constexpr std::int64_t kDrPeriodNs = 100'000'000;

std::optional<std::uint64_t> counter(const msg::Health& h, const std::string& name) {
  for (const auto& c : h.counters())
    if (c.name().to_string() == name) return c.value();
  return std::nullopt;
}

struct Driver {
  Driver(const std::string& ns, const std::string& component)
      : p("extras_test_driver_" + ns),
        nav(p, runtime::dds::topic_name(ns, "auv1", "nav"), [this](const msg::NavEstimate& m) { navs.push(m); }),
        health(p, "rt/sbnav/health",
               [this, component](const msg::Health& h) {
                 if (h.component_name().to_string() == component) healths.push(h);
               }),
        dvl(p, runtime::dds::topic_name(ns, "auv1", "dvl")),
        attitude(p, runtime::dds::topic_name(ns, "auv1", "attitude")),
        depth(p, runtime::dds::topic_name(ns, "auv1", "depth")),
        range(p, runtime::dds::topic_name(ns, "auv1", "range")) {}
  bool connect() {
    return dvl.wait_for_readers(1, 10s) && attitude.wait_for_readers(1, 10s) && depth.wait_for_readers(1, 10s) &&
           range.wait_for_readers(1, 10s) && nav.wait_for_writers(1, 10s);
  }
  void dr(std::int64_t t) {
    msg::DvlVelocity v;
    v.stamp_ns(t);
    v.vx_mps(1.0);
    v.valid(true);
    v.bottom_range_m(10.0);
    dvl.write(v);
    msg::Attitude a;
    a.stamp_ns(t);
    a.heading_rad(0.0);
    attitude.write(a);
    msg::Depth d;
    d.stamp_ns(t);
    d.depth_m(3.0);
    depth.write(d);
  }
  /// The modem's schedule: the next ping in an hour (until then every instant can go out).
  void schedule() {
    msg::AcousticRange r;
    r.stamp_ns(0);
    r.transmit_ns(0);
    r.next_ping_ns(3600 * kSNs);
    r.status(2);
    r.range_m(std::nan(""));
    range.write(r);
  }
  /// A range at `t`; the next ping at `next_ns` (the estimator waits for it before publishing
  /// an instant past it, whichever topic's samples come first).
  void ranging(std::int64_t t, std::int64_t next_ns = -1) {
    msg::AcousticRange r;
    r.stamp_ns(t);
    r.transmit_ns(t - 40'000'000);
    r.next_ping_ns(next_ns >= 0 ? next_ns : t + 3600 * kSNs);
    r.beacon_id(0);
    r.status(0);
    r.beacon_x_m(0.0);
    r.beacon_y_m(60.0);
    r.beacon_z_m(1.0);
    r.beacon_sigma_m(0.02);
    r.travel_time_s(0.04);
    r.two_way(false);
    r.sound_speed_mps(1500.0);
    r.range_m(60.0);
    range.write(r);
  }
  test::Inbox<msg::NavEstimate> navs;
  test::Inbox<msg::Health> healths;
  runtime::dds::Participant p;
  runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType> nav;
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> health;
  runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType> dvl;
  runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType> attitude;
  runtime::dds::Writer<msg::Depth, msg::DepthPubSubType> depth;
  runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType> range;
};

struct ReleaseGuard {
  runtime::dds::Component* c;
  ~ReleaseGuard() {
    if (c) c->release();
  }
};

std::optional<msg::NavEstimate> find(const std::vector<msg::NavEstimate>& v, const std::string& name, std::int64_t t) {
  for (const auto& m : v)
    if (m.estimator().to_string() == name && m.stamp_ns() == t) return m;
  return std::nullopt;
}

class EstimatorExtras : public ::testing::Test {
 protected:
  void SetUp() override {
    test::register_extras_test_type();
    const int pid = static_cast<int>(::getpid());
    ASSERT_EQ(setenv("SBNAV_DOMAIN", std::to_string(pid % 200 + 10).c_str(), 1), 0);
    static int index = 0;
    ns_ = "x" + std::to_string(pid) + "n" + std::to_string(index++);
    component_ = "estimator/" + ns_ + "/auv1";
    dir_ = fs::temp_directory_path() / ("sbnav_extras_" + ns_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// An estimators file with DR and the test estimator in `mode`.
  std::string estimators_file(const std::string& mode) const {
    const fs::path f = dir_ / ("estimators_" + mode + ".yaml");
    std::ofstream(f) << "vehicle: auv1\nseed: 1\noutput_period_s: 1\n"
                        "prior: {x_m: 0, y_m: 0, sigma_m: 1}\n"
                        "dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, "
                        "heading_bias_sigma_deg: 1, random_walk_m2ps: 0}\n"
                        "range_model: {sigma_m: 0.05, fraction: 0.0001}\n"
                        "estimators:\n  - name: dr\n    type: dr\n  - name: xt\n    type: extras_test\n    mode: "
                     << mode << "\n";
    return f.string();
  }
  runtime::dds::Params params(const std::string& mode, const std::string& extra = "") const {
    return runtime::dds::Params::from_text("estimators: \"" + estimators_file(mode) + "\"\nvehicle: auv1\nns: " + ns_ +
                                     "\nhealth_period_s: 0.05\n" + extra,
                                 "test_estimator_extras");
  }

  std::string ns_, component_;
  fs::path dir_;
};

TEST_F(EstimatorExtras, nav_estimate_carries_the_extra_states_and_their_sigmas) {
  Driver d(ns_, component_);
  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params p = params("normal");
  comp->configure(p);
  comp->activate();
  ASSERT_TRUE(d.connect());
  for (int k = 0; k <= 30; ++k) {
    d.dr(k * kDrPeriodNs);
    if (k == 15) d.ranging(k * kDrPeriodNs);
  }
  ASSERT_TRUE(d.navs.wait([&](const auto& v) { return find(v, "xt", 3 * kSNs).has_value(); }, 10s));
  const auto xt = *find(d.navs.all(), "xt", 3 * kSNs);
  ASSERT_EQ(xt.extra().size(), 2u);
  EXPECT_EQ(xt.extra()[0].name().to_string(), "speed_bias_mps");
  EXPECT_DOUBLE_EQ(xt.extra()[0].value(), test::kBias0 + test::kBiasStep);
  EXPECT_DOUBLE_EQ(xt.extra()[0].sigma(), test::kSigma0 / 2.0);
  EXPECT_EQ(xt.extra()[1].name().to_string(), "range_scale");
  const auto dr = find(d.navs.all(), "dr", 3 * kSNs);
  ASSERT_TRUE(dr);
  EXPECT_TRUE(dr->extra().empty());
  comp->deactivate();
  EXPECT_EQ(comp->failure(), "");
}

// More states than NavEstimate's bound, or a name over its bound: the position goes out, the
// extra states do not, and Health counts it (degraded). NaN states go out as "not known",
// counted too.
TEST_F(EstimatorExtras, extra_states_over_the_bounds_are_refused_and_counted_nan_ones_counted) {
  for (const std::string mode : {"too_many", "long_name", "nan"}) {
    SCOPED_TRACE(mode);
    const std::string ns = ns_ + mode.substr(0, 3);
    Driver d(ns, "estimator/" + ns + "/auv1");
    auto comp = estimator::make_estimator_component();
    ReleaseGuard guard{comp.get()};
    runtime::dds::Params p = runtime::dds::Params::from_text("estimators: \"" + estimators_file(mode) + "\"\nvehicle: auv1\nns: " + ns +
                                             "\nhealth_period_s: 0.05\n",
                                         "test");
    comp->configure(p);
    comp->activate();
    ASSERT_TRUE(d.connect());
    d.schedule();
    for (int k = 0; k <= 30; ++k) d.dr(k * kDrPeriodNs);
    ASSERT_TRUE(d.navs.wait([&](const auto& v) { return find(v, "xt", 3 * kSNs).has_value(); }, 10s));
    const auto xt = *find(d.navs.all(), "xt", 3 * kSNs);
    EXPECT_NEAR(xt.x_m(), 3.0, 1e-9) << "the position still goes out";
    const std::string which = mode == "nan" ? "extra_states_not_finite" : "extra_states_refused";
    ASSERT_TRUE(d.healths.wait(
        [&](const auto& v) { return !v.empty() && counter(v.back(), which).value_or(0) > 0; }, 10s));
    if (mode == "nan") {
      ASSERT_EQ(xt.extra().size(), 2u);
      EXPECT_TRUE(std::isnan(xt.extra()[0].value()));
    } else {
      EXPECT_TRUE(xt.extra().empty());
      EXPECT_EQ(static_cast<int>(d.healths.all().back().state()), 2) << "degraded";
    }
    comp->deactivate();
    EXPECT_EQ(comp->failure(), "");
    comp->release();
    guard.c = nullptr;
  }
}

// A process that dies (no clean shutdown: its checkpoint file stays as the last instant left
// it) and a new one started on the same checkpoint: the extra states carry on from there.
TEST_F(EstimatorExtras, a_restarted_process_resumes_the_extra_states_from_its_checkpoint) {
  const std::string ckpt = (dir_ / "xt.ckpt.json").string();
  const std::string opts = "checkpoint_file: \"" + ckpt + "\"\nresume: always\n";
  double bias_before = 0.0;
  {
    Driver d(ns_, component_);
    auto comp = estimator::make_estimator_component();
    ReleaseGuard guard{comp.get()};
    runtime::dds::Params p = params("normal", opts);
    comp->configure(p);
    comp->activate();
    ASSERT_TRUE(d.connect());
    for (int k = 0; k <= 40; ++k) {
      d.dr(k * kDrPeriodNs);
      if (k % 10 == 5) d.ranging(k * kDrPeriodNs, k < 35 ? (k + 10) * kDrPeriodNs : -1);  // 4 ranges
    }
    ASSERT_TRUE(d.navs.wait([&](const auto& v) { return find(v, "xt", 4 * kSNs).has_value(); }, 10s));
    bias_before = find(d.navs.all(), "xt", 4 * kSNs)->extra()[0].value();
    EXPECT_DOUBLE_EQ(bias_before, test::kBias0 + 4 * test::kBiasStep);
    // The checkpoint of the last instant has the extras (it is written after the publication).
    ASSERT_TRUE(d.navs.wait([&](const auto&) {
      std::ifstream in(ckpt);
      if (!in) return false;
      try {
        const auto j = nlohmann::json::parse(in);
        return j.at("stamp_ns").get<std::int64_t>() == 4 * kSNs;
      } catch (const std::exception&) {
        return false;
      }
    }, 10s));
    const auto j = nlohmann::json::parse(std::ifstream(ckpt));
    ASSERT_TRUE(j["estimators"]["xt"].contains("extra")) << j.dump();
    EXPECT_EQ(j["estimators"]["xt"]["extra"][0]["value"].get<double>(), bias_before);
    EXPECT_FALSE(j["estimators"]["dr"].contains("extra"));
    comp->deactivate();
  }
  ASSERT_TRUE(fs::exists(ckpt));
  Driver d(ns_, component_);
  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params p = params("normal", opts);
  comp->configure(p);
  comp->activate();
  ASSERT_TRUE(d.connect());
  for (int k = 45; k <= 70; ++k) {
    d.dr(k * kDrPeriodNs);
    if (k == 55) d.ranging(k * kDrPeriodNs);
  }
  ASSERT_TRUE(d.navs.wait([&](const auto& v) { return find(v, "xt", 7 * kSNs).has_value(); }, 10s));
  const auto first = find(d.navs.all(), "xt", 5 * kSNs);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->extra().size(), 2u);
  EXPECT_DOUBLE_EQ(first->extra()[0].value(), bias_before) << "resumed, not restarted from the prior";
  EXPECT_DOUBLE_EQ(find(d.navs.all(), "xt", 7 * kSNs)->extra()[0].value(), bias_before + test::kBiasStep);
  comp->deactivate();
  EXPECT_EQ(comp->failure(), "");
}

// The checkpoint's reader: extras round-trip (NaN as null), a checkpoint of before extras
// states had none resumes without, a bad one is an error naming it.
TEST(EstimatorCheckpoint, extras_round_trip_and_old_or_bad_checkpoints_are_handled) {
  estimator::Estimate e;
  e.estimator = "xt";
  e.stamp_ns = 5;
  e.extra = {{"speed_bias_mps", 0.0125, 1e-4}, {"range_scale", std::nan(""), 0.5}};
  std::map<std::string, msg::NavEstimate> last{{"xt", estimator::to_msg(e)}};
  const auto j = estimator::checkpoint_json(last, estimator::DrSample{5, 1.0, 0.0, 3.0});
  EXPECT_TRUE(j["estimators"]["xt"]["extra"][1]["value"].is_null());
  const estimator::ResumeState r = estimator::resume_from(nlohmann::json::parse(j.dump()));
  const auto& x = r.estimators.at("xt").extra;
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0].name, "speed_bias_mps");
  EXPECT_EQ(x[0].value, 0.0125);
  EXPECT_EQ(x[0].sigma, 1e-4);
  EXPECT_TRUE(std::isnan(x[1].value));

  auto old = j;
  old["estimators"]["xt"].erase("extra");
  EXPECT_TRUE(estimator::resume_from(old).estimators.at("xt").extra.empty());

  auto bad = j;
  bad["estimators"]["xt"]["extra"][0].erase("sigma");
  EXPECT_THROW(estimator::resume_from(bad), std::runtime_error);
  auto too_many = j;
  for (int i = 0; i < 8; ++i) too_many["estimators"]["xt"]["extra"].push_back({{"name", "s"}, {"value", 0}, {"sigma", 0}});
  try {
    estimator::resume_from(too_many);
    ADD_FAILURE() << "10 extra states accepted";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("at most 8"), std::string::npos) << err.what();
  }
}

TEST(EstimatorCheckpoint, to_msg_leaves_out_extra_states_over_the_bounds) {
  estimator::Estimate e;
  e.estimator = "xt";
  e.extra.assign(9, {"s", 1.0, 1.0});
  EXPECT_NE(estimator::extra_states_problem(e.extra), "");
  EXPECT_TRUE(estimator::to_msg(e).extra().empty());
  e.extra.assign(8, {std::string(32, 'n'), 1.0, 1.0});
  EXPECT_EQ(estimator::extra_states_problem(e.extra), "");
  EXPECT_EQ(estimator::to_msg(e).extra().size(), 8u);
  e.extra = {{std::string(33, 'n'), 1.0, 1.0}};
  EXPECT_NE(estimator::extra_states_problem(e.extra), "");
  e.extra = {{"", 1.0, 1.0}};
  EXPECT_NE(estimator::extra_states_problem(e.extra), "");
}

}  // namespace
