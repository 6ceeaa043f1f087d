// The hardware-in-the-loop mission across three network namespaces (scripts/hil-run): the
// world (simulator, device emulators, gpsd), the ASV and the AUV, each with its own DDS domain
// and bag; the vehicles share nothing but the emulated acoustic link.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

json load(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error(p.string() + ": missing");
  return json::parse(in);
}

// Every message a host's components published is in its bag, and no writer has a hole, Health
// included: Health is transient-local (the last 32 samples), so what a component published
// before the recorder matched it reaches the recorder when it does. With `all_health`, every
// Health writer of the host has a stats file (the recorder's own included), and the bag holds
// exactly the Health messages they count; without (the world's emulators write none), at least.
void expect_complete(const fs::path& host, const std::vector<std::string>& component_stats,
                     bool all_health = true) {
  SCOPED_TRACE(host.string());
  const std::string health = "rt/sbnav/health";
  const json rec = load(host / "stats-recorder.json");
  std::uint64_t health_published = rec["published"].value(health, std::uint64_t{0});
  for (const auto& name : component_stats) {
    const json c = load(host / name);
    for (const auto& [topic, n] : c["published"].items()) {
      if (topic == health) {
        health_published += n.get<std::uint64_t>();
        continue;
      }
      ASSERT_TRUE(rec["recorded"].contains(topic)) << topic << " not recorded";
      EXPECT_EQ(rec["recorded"][topic].get<std::uint64_t>(), n.get<std::uint64_t>()) << topic;
    }
  }
  ASSERT_TRUE(rec["recorded"].contains(health)) << "no Health recorded";
  const auto health_recorded = rec["recorded"][health].get<std::uint64_t>();
  if (all_health) {
    EXPECT_EQ(health_recorded, health_published) << "Health messages recorded vs published";
  } else {
    EXPECT_GE(health_recorded, health_published) << "Health messages recorded vs published";
  }
  for (const auto& [topic, t] : rec["topics"].items()) {
    for (const auto& w : t["writers"]) {
      if (topic == health) {
        EXPECT_EQ(w["first_sequence"].get<std::uint64_t>(), 1u)
            << "Health writer " << w["guid"].get<std::string>() << " recorded from a later sample";
      }
      EXPECT_EQ(w["lost"].get<std::uint64_t>(), 0u)
          << topic << " writer " << w["guid"].get<std::string>() << " has holes";
    }
  }
}

TEST(Hil, short_mission_across_three_namespaces_matches_the_simulator) {
  const fs::path out = sbnav::test::fresh_temp_dir("sbnav_netns", "hil_short");
  const auto r = sbnav::test::run_command(std::string("SBNAV=") + SBNAV_BINARY + " " + SBNAV_SOURCE_DIR +
                                          "/scripts/hil-run missions/hil_short.yaml --out " + out.string());
  if (r.status == 77) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.status, 0) << r.output;

  // Accuracy: the AUV's estimates (its bag) against the world's truth (another bag), as
  // good as the same mission in the simulator, where the sensors and the channel have the
  // errors the emulators were given.
  std::map<std::string, json> hil, sim;
  const json accuracy = load(out / "accuracy.json"), summary = load(out / "sim" / "summary.json");
  for (const auto& s : accuracy) hil[s["series"].get<std::string>()] = s;
  for (const auto& [e, s] : summary["vehicles"]["auv1"].items()) sim[e] = s;
  for (const std::string e : {"dr", "ekf", "pf"}) {
    ASSERT_TRUE(hil.count(e)) << e << " missing from accuracy.json";
    ASSERT_TRUE(sim.count(e)) << e << " missing from the simulator's summary";
    EXPECT_GE(hil[e]["compared"].get<int>(), 25) << e << ": estimates every 5 s over 150 s";
  }
  const double sim_dr = sim["dr"]["rms_m"].get<double>();
  EXPECT_NEAR(hil["dr"]["rms_m"].get<double>(), sim_dr, 0.25 * sim_dr)
      << "the emulated DVL should drift as the simulated one";
  for (const std::string e : {"ekf", "pf"}) {
    const double h = hil[e]["rms_m"].get<double>(), s = sim[e]["rms_m"].get<double>();
    std::printf("%s: HIL RMS %.3f m, sim %.3f m; HIL end %.3f m\n", e.c_str(), h, s, hil[e]["end_m"].get<double>());
    EXPECT_LE(h, std::max(1.5 * s, s + 0.3)) << e;
    EXPECT_LT(h, sim_dr / 4.0) << e << " must use the ranges";
    EXPECT_LT(hil[e]["end_m"].get<double>(), 1.5) << e;
  }

  // The acoustic link carried the ranging: most cycles measured a range from an authenticated
  // beacon reply with a GNSS position that came through gpsd.
  const json modem = load(out / "auv" / "stats-modem.json")["counters"];
  EXPECT_GE(modem["cycle.measured"].get<int>(), 22) << "of 30 cycles, 10 % lost";
  EXPECT_EQ(modem["cycle.replies_rejected"].get<int>(), 0);

  expect_complete(out / "world", {"stats-sim.json"}, false);
  expect_complete(out / "auv", {"stats-dvl.json", "stats-modem.json", "stats-estimator.json"});
  expect_complete(out / "asv", {"stats-modem.json", "stats-gnss.json"});
  const json asv_rec = load(out / "asv" / "stats-recorder.json");
  EXPECT_GE(asv_rec["recorded"]["rt/sbnav/asv1/gnss"].get<int>(), 140) << "1 Hz fixes through gpsd";
  // The AUV's estimate reached the surface only through the pings (relayed by the beacon).
  EXPECT_GE(asv_rec["recorded"]["rt/sbnav/auv1/nav_relay"].get<int>(), 20) << "of 30 cycles";
  // Nothing from one host reached another by DDS: each bag has only its own host's topics.
  EXPECT_FALSE(asv_rec["recorded"].contains("rt/sbnav/auv1/nav"));
  EXPECT_FALSE(asv_rec["recorded"].contains("rt/sbnav/asv1/truth"));
  EXPECT_FALSE(load(out / "auv" / "stats-recorder.json")["recorded"].contains("rt/sbnav/auv1/truth"));
  // The AUV's bag, as a vehicle records it (no truth, no mission), replays with the vehicle's
  // estimators file: every filter comes back, with its difference from what ran at sea.
  const auto rp = sbnav::test::run_command(std::string(SBNAV_BINARY) + " replay " + (out / "auv" / "mission.mcap").string() +
                                           " --out " + (out / "replay").string() + " --estimators " +
                                           (out / "auv" / "estimators.yaml").string());
  EXPECT_EQ(rp.status, 0) << rp.output;
  if (rp.status == 0) {
    const json rj = load(out / "replay" / "replay.json");
    for (const std::string e : {"dr", "ekf", "pf"}) {
      const json& s = rj["estimators"]["rt/sbnav/auv1/nav"][e];
      EXPECT_GE(s["replayed"].get<int>(), 25) << e;
      EXPECT_GE(s["compared"].get<int>(), 25) << e;
      EXPECT_FALSE(s.contains("errors")) << e << ": the AUV's bag has no truth";
      std::printf("replay of the AUV bag, %s: max difference %.3g m from the estimates at sea\n", e.c_str(),
                  s["max_divergence_m"].get<double>());
    }
  }
  EXPECT_TRUE(fs::exists(out / "render" / "auv1" / "trajectory.png"));
  EXPECT_TRUE(fs::exists(out / "render" / "auv1" / "errors.png"));
  if (!::testing::Test::HasFailure()) fs::remove_all(out);  // kept for a look when it failed
}

}  // namespace
