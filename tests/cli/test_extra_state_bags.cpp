// Bags with and without extra states, as the CLI reads them: a bag whose NavEstimates carry
// extra states (written here with the compiled types, as the recorder stores them) renders
// states.png and shows them in `bag cat`; the checked-in tests/data/bags/paper_15min.mcap,
// recorded before NavEstimate and GroundTruth had their appended fields, still decodes
// through its embedded schemas and renders without states.png (a note says so); and a bag
// of sbnav run turned into the old schemas (paper_15min has no DR topics to replay) replays
// with zero divergence.
#include <gtest/gtest.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <cmath>
#include <cstring>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <map>
#include <set>
#include <string>

#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/schema/builtin.hpp"
#include "support/process.hpp"

namespace {
using namespace sbnav;
namespace fs = std::filesystem;
using test::Outcome;

const fs::path kOldBag = fs::path(SBNAV_SOURCE_DIR) / "tests" / "data" / "bags" / "paper_15min.mcap";

Outcome sbnav_cmd(const std::string& args) { return test::run_command(std::string(SBNAV_BINARY) + " " + args); }

template <class PST, class T>
std::vector<std::uint8_t> serialize(T& m) {
  PST pst;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(pst.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(pst.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

recorder::storage::ChannelId channel(recorder::storage::Writer& w, const std::string& topic, const std::string& type) {
  const std::string* idl = recorder::schema::find_builtin_idl(type);
  EXPECT_NE(idl, nullptr) << type;
  return w.add_channel({topic, "cdr", {type, "omgidl", idl ? *idl : ""}, {}});
}

// 10 min of auv1: the truth (with the true states) every second, "ekf" without extra states
// and "xt" with two every 10 s; one xt value is NaN (skipped and counted by the renderer),
// and once a "big" one over NavEstimate's bound of 8 (skipped and counted).
void write_bag(const fs::path& path) {
  auto w = recorder::mcap::open_mcap_writer(path.string());
  const auto nav = channel(*w, "rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate");
  const auto truth = channel(*w, "rt/sbnav/auv1/truth", "sbnav::msg::GroundTruth");
  std::uint32_t seq = 0;
  auto put = [&](recorder::storage::ChannelId c, std::int64_t t, const std::vector<std::uint8_t>& bytes) {
    recorder::storage::MessageView m;
    m.channel = c;
    m.sequence = ++seq;
    m.log_time_ns = static_cast<std::uint64_t>(t);
    m.publish_time_ns = static_cast<std::uint64_t>(t);
    m.data = bytes.data();
    m.size = bytes.size();
    w->write(m);
  };
  for (int s = 0; s <= 600; ++s) {
    const std::int64_t t = s * 1'000'000'000LL;
    msg::GroundTruth g;
    g.stamp_ns(t);
    g.x_m(s * 1.0);
    g.speed_mps(1.0);
    g.speed_bias_mps(0.01);
    g.speed_scale(0.0);
    g.heading_bias_rad(0.001745 + 1e-6 * s);
    g.current_n_mps(0.0);
    g.current_e_mps(0.0);
    g.range_scale(1490.0 / 1500.0);
    put(truth, t, serialize<msg::GroundTruthPubSubType>(g));
    if (s % 10 != 0) continue;
    for (const std::string est : {"ekf", "xt"}) {
      msg::NavEstimate e;
      e.stamp_ns(t);
      e.estimator(est);
      e.x_m(s * 1.0 + 0.3);
      e.y_m(-0.2);
      e.cov_xx_m2(0.5);
      e.cov_yy_m2(0.5);
      e.initialised(true);
      if (est == "xt") {
        std::vector<msg::ExtraState> xs(2);
        xs[0].name("speed_bias_mps");
        xs[0].value(s == 300 ? std::nan("") : 0.01 + 0.005 * std::exp(-s / 100.0));
        xs[0].sigma(0.02 / (1.0 + s / 30.0));
        xs[1].name("range_scale");
        xs[1].value(1.0 - 0.0066 * (1.0 - std::exp(-s / 60.0)));
        xs[1].sigma(0.001);
        e.extra(xs);
      }
      put(nav, t, serialize<msg::NavEstimatePubSubType>(e));
    }
    if (s == 100) {  // more extra states than the bound (the compiled type does not check it)
      msg::NavEstimate big;
      big.stamp_ns(t);
      big.estimator("big");
      big.initialised(true);
      big.extra(std::vector<msg::ExtraState>(9));
      put(nav, t, serialize<msg::NavEstimatePubSubType>(big));
    }
  }
  w->close();
}

TEST(ExtraStateBags, a_bag_with_extra_states_renders_states_png_and_cat_shows_them) {
  const fs::path d = test::fresh_temp_dir("sbnav_extra_bags", "with");
  const fs::path bag = d / "extras.mcap";
  write_bag(bag);
  const Outcome r = sbnav_cmd("render " + bag.string() + " --out " + (d / "img").string() + " --size 800x600");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = cv::imread((d / "img" / "auv1" / "states.png").string());
  ASSERT_FALSE(img.empty()) << r.output;
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  EXPECT_NE(r.output.find("wrote " + (d / "img" / "auv1" / "states.png").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 non-finite extra state values skipped"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "img" / "auv1" / "errors.png"));
  EXPECT_NE(r.output.find("1 nav messages with more than 8 extra states (NavEstimate's bound) skipped"), std::string::npos)
      << r.output;

  const Outcome cat = sbnav_cmd("bag cat " + bag.string() + " --topic rt/sbnav/auv1/nav --json --limit 2");
  ASSERT_EQ(cat.status, 0) << cat.output;
  EXPECT_NE(cat.output.find("\"speed_bias_mps\""), std::string::npos) << cat.output;
  fs::remove_all(d);
}

TEST(ExtraStateBags, a_bag_recorded_before_the_extra_states_still_decodes_renders_and_has_no_states_png) {
  const fs::path d = test::fresh_temp_dir("sbnav_extra_bags", "old");
  const Outcome r = sbnav_cmd("render " + kOldBag.string() + " --out " + (d / "img").string() + " --size 800x600 --stats " +
                              (d / "stats.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(d / "img" / "auv1" / "states.png"));
  EXPECT_NE(r.output.find("auv1: no estimator carries extra states; no states.png"), std::string::npos) << r.output;
  // Every estimate of the old schema is there, compared with the old-schema truth.
  std::ifstream in(d / "stats.json");
  const auto stats = nlohmann::json::parse(in);
  std::set<std::string> seen;
  for (const auto& s : stats) {
    if (s["vehicle"] != "auv1") continue;
    seen.insert(s["series"].get<std::string>());
    EXPECT_GT(s["compared"].get<int>(), 10) << s.dump();
  }
  EXPECT_EQ(seen, (std::set<std::string>{"dr", "ekf", "pf"}));

  const Outcome cat = sbnav_cmd("bag cat " + kOldBag.string() + " --topic rt/sbnav/ekf/auv1/nav --json --limit 1");
  ASSERT_EQ(cat.status, 0) << cat.output;
  EXPECT_NE(cat.output.find("\"x_m\""), std::string::npos) << cat.output;
  EXPECT_EQ(cat.output.find("\"extra\""), std::string::npos) << "decoded with its own, older schema: " << cat.output;
  fs::remove_all(d);
}

// The schemas of NavEstimate and GroundTruth before their fields were appended (38bd2d3).
const char* const kOldGroundTruthIdl = R"(module sbnav {
module msg {
struct GroundTruth {
  long long stamp_ns;
  double x_m;
  double y_m;
  double depth_m;
  double heading_rad;
  double speed_mps;
};
};
};
)";

/// The NavEstimate IDL without its appended ExtraState and `extra`: the text of 38bd2d3.
std::string old_nav_idl() {
  const std::string* now = recorder::schema::find_builtin_idl("sbnav::msg::NavEstimate");
  std::string s = now ? *now : "";
  const auto a = s.find("// A state beyond");
  const auto b = s.find("// A position estimate");
  if (a != std::string::npos && b != std::string::npos) s.erase(a, b - a);
  const auto c = s.find("  // Appended after the fields above");
  const auto d = s.find("sequence<ExtraState, 8> extra;");
  if (c != std::string::npos && d != std::string::npos) s.erase(c, d + 31 - c);
  return s;
}

/// `in` as a bag of before the append: nav and truth channels with the old schemas and the
/// old bytes (a NavEstimate without extras is the old one plus the empty sequence's 4-byte
/// length; a GroundTruth the old one plus 6 doubles).
void write_old_schema_copy(const fs::path& in, const fs::path& out) {
  auto r = recorder::mcap::open_mcap_reader(in.string());
  auto w = recorder::mcap::open_mcap_writer(out.string());
  std::map<recorder::storage::ChannelId, recorder::storage::ChannelId> ids;
  std::map<recorder::storage::ChannelId, std::size_t> cut;
  for (const auto& c : r->channels()) {
    recorder::storage::Channel ch = c.channel;
    if (ch.schema.name == "sbnav::msg::NavEstimate") {
      ch.schema.data = old_nav_idl();
      cut[c.id] = 4;
    } else if (ch.schema.name == "sbnav::msg::GroundTruth") {
      ch.schema.data = kOldGroundTruthIdl;
      cut[c.id] = 48;
    }
    ids[c.id] = w->add_channel(ch);
  }
  for (const auto& [name, values] : r->metadata()) w->add_metadata(name, values);
  r->read([&](const recorder::storage::MessageView& m) {
    recorder::storage::MessageView v = m;
    v.channel = ids.at(m.channel);
    if (const auto it = cut.find(m.channel); it != cut.end()) {
      EXPECT_GT(m.size, it->second + 4);
      v.size = m.size - it->second;
      if (it->second == 4) {  // the compiled type cannot read the old bytes: the bag's schema must
        msg::NavEstimatePubSubType pst;
        eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(v.size));
        std::memcpy(payload.data, v.data, v.size);
        payload.length = static_cast<std::uint32_t>(v.size);
        msg::NavEstimate e;
        bool ok = false;
        try {
          ok = pst.deserialize(&payload, &e);
        } catch (const std::exception&) {
        }
        EXPECT_FALSE(ok) << "an old NavEstimate decoded with the new type";
      }
    }
    w->write(v);
    return true;
  });
  w->close();
}

/// `in` with an extra state added to every recorded "ekf" estimate: what a replay of the
/// unchanged EKF (which carries none) must call a divergence.
void write_copy_with_recorded_extras(const fs::path& in, const fs::path& out) {
  auto r = recorder::mcap::open_mcap_reader(in.string());
  auto w = recorder::mcap::open_mcap_writer(out.string());
  std::map<recorder::storage::ChannelId, recorder::storage::ChannelId> ids;
  std::set<recorder::storage::ChannelId> nav;
  for (const auto& c : r->channels()) {
    ids[c.id] = w->add_channel(c.channel);
    if (c.channel.schema.name == "sbnav::msg::NavEstimate") nav.insert(c.id);
  }
  for (const auto& [name, values] : r->metadata()) w->add_metadata(name, values);
  r->read([&](const recorder::storage::MessageView& m) {
    recorder::storage::MessageView v = m;
    v.channel = ids.at(m.channel);
    std::vector<std::uint8_t> bytes;
    if (nav.count(m.channel)) {
      msg::NavEstimatePubSubType pst;
      eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
      std::memcpy(payload.data, m.data, m.size);
      payload.length = static_cast<std::uint32_t>(m.size);
      msg::NavEstimate e;
      EXPECT_TRUE(pst.deserialize(&payload, &e));
      if (e.estimator().to_string() == "ekf") {
        std::vector<msg::ExtraState> xs(1);
        xs[0].name("speed_bias_mps");
        xs[0].value(0.01);
        xs[0].sigma(0.001);
        e.extra(xs);
        bytes = serialize<msg::NavEstimatePubSubType>(e);
        v.data = bytes.data();
        v.size = bytes.size();
      }
    }
    w->write(v);
    return true;
  });
  w->close();
}

// A mission recorded by sbnav run, its nav and truth topics turned into the old schema: the
// dynamic decoder reads them, the replay compares every recorded estimate and finds none
// changed, and the renderer draws them.
TEST(ExtraStateBags, a_bag_recorded_before_the_extra_states_replays_with_zero_divergence) {
  const fs::path d = test::fresh_temp_dir("sbnav_extra_bags", "replay");
  {
    std::ifstream in(fs::path(SBNAV_SOURCE_DIR) / "missions" / "paper_sim.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find("duration_s: 21600");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 17, "duration_s: 300");
    // A bag from before the extra states has the paper's estimators only.
    const auto aug = text.find("\n  # The augmented EKF");
    ASSERT_NE(aug, std::string::npos);
    text.erase(aug + 1);
    std::ofstream(d / "paper_5min.yaml") << text;
  }
  const Outcome run = sbnav_cmd("run " + (d / "paper_5min.yaml").string() + " --out " + (d / "run").string() + " -q");
  ASSERT_EQ(run.status, 0) << run.output;
  const fs::path old = d / "old.mcap";
  write_old_schema_copy(d / "run" / "mission.mcap", old);

  const Outcome cat = sbnav_cmd("bag cat " + old.string() + " --topic rt/sbnav/ekf/auv1/nav --json --limit 3");
  ASSERT_EQ(cat.status, 0) << cat.output;
  EXPECT_NE(cat.output.find("\"last_range_nis\""), std::string::npos) << cat.output;
  EXPECT_EQ(cat.output.find("\"extra\""), std::string::npos) << cat.output;

  const Outcome r = sbnav_cmd("replay " + old.string() + " --out " + (d / "replay").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "replay" / "replay.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["ok"].get<bool>()) << j.dump(2);
  std::size_t entries = 0;
  for (const auto& [topic, ests] : j["estimators"].items())
    for (const auto& [name, e] : ests.items()) {
      ++entries;
      EXPECT_EQ(e["max_divergence_m"].get<double>(), 0.0) << topic << " " << name;
      EXPECT_FALSE(e.contains("max_extra_state_divergence")) << "the paper's filters carry none";
      EXPECT_GT(e["compared"].get<int>(), 0);
      EXPECT_FALSE(e["errors"].is_null()) << "the old-schema truth was read: " << topic << " " << name;
    }
  EXPECT_GE(entries, 3u);

  const Outcome img = sbnav_cmd("render " + old.string() + " --out " + (d / "img").string() + " --size 800x600");
  ASSERT_EQ(img.status, 0) << img.output;
  EXPECT_TRUE(fs::exists(d / "img" / "auv1" / "errors.png"));
  EXPECT_FALSE(fs::exists(d / "img" / "auv1" / "states.png"));

  // Recorded estimates with an extra state the replayed EKF does not give back: a divergence.
  const fs::path extras = d / "extras.mcap";
  write_copy_with_recorded_extras(d / "run" / "mission.mcap", extras);
  const Outcome rx = sbnav_cmd("replay " + extras.string() + " --out " + (d / "replay_x").string());
  EXPECT_EQ(rx.status, 1) << rx.output;
  EXPECT_NE(rx.output.find("extra states diverge"), std::string::npos) << rx.output;
  std::ifstream inx(d / "replay_x" / "replay.json");
  const auto jx = nlohmann::json::parse(inx);
  EXPECT_FALSE(jx["ok"].get<bool>());
  bool seen = false;
  for (const auto& [topic, ests] : jx["estimators"].items()) {
    if (!ests.contains("ekf")) continue;
    const auto& e = ests["ekf"];
    if (!e.contains("max_extra_state_divergence")) continue;
    seen = true;
    EXPECT_EQ(e["max_divergence_m"].get<double>(), 0.0) << "the position is the same";
    EXPECT_EQ(e["max_extra_state_divergence"]["speed_bias_mps"], "only in one of them") << e.dump();
  }
  EXPECT_TRUE(seen) << jx.dump(2);
  fs::remove_all(d);
}

}  // namespace
