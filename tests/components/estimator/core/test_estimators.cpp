// Estimators behind one interface: the registry, the `estimators:` list and its map form, several
// estimators of one type in one mission, and errors that name file, line and column.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/paper_bank.hpp"
#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/world.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::sim;
namespace fs = std::filesystem;

const std::string kHead = R"(mission: short
duration_s: 1200
world: shared
acoustic:
  cycle_s: 20
  range_sigma_fraction: 0.001
auvs:
  - name: auv1
    depth_m: 200
    speed_mps: 1.0
    path: {straight: {heading_deg: 30}}
    sensors: {speed_bias_mps: 0.02, speed_sigma_mps: 0.05, heading_bias_deg: 0.5, heading_sigma_deg: 0.5}
    prior: {sigma_m: 2}
beacons:
  - name: asv1
    start: {x_m: 0, y_m: 300}
    adaptive: {radius_m: 300, step_deg: 25}
)";

const std::string kTwoPfs = R"(estimators:
  - {name: dr, type: dr}
  - {name: ekf, type: ekf, gate_nis: 25}
  - {name: pf, type: pf, particles: 300, disc_radius_m: 4}
  - {name: pf3k, type: pf, particles: 3000, disc_radius_m: 4}
)";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(const std::string& yaml) {
  try {
    parse_mission(yaml, "m.yaml");
  } catch (const MissionError& e) {
    return e.what();
  }
  return "";
}

const Series& series(const MissionResult& r, const std::string& est) {
  for (const auto& s : r.series)
    if (s.estimator == est) return s;
  throw std::runtime_error("no series " + est);
}

void expect_same_series(const Series& a, const Series& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size()) << a.estimator;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].est_m, b.samples[i].est_m) << a.estimator << " sample " << i;
    ASSERT_EQ(a.samples[i].p_m2, b.samples[i].p_m2) << a.estimator << " sample " << i;
    ASSERT_EQ(a.samples[i].n_eff, b.samples[i].n_eff) << a.estimator << " sample " << i;
  }
}

TEST(EstimatorRegistry, knows_dr_ekf_and_pf_and_refuses_an_unknown_type_naming_the_known_ones) {
  EXPECT_EQ(estimator::estimator_type_names(), "dr, ekf, pf, ekf_aug, pf_aug");
  ASSERT_NE(estimator::find_estimator_type("pf"), nullptr);
  EXPECT_FALSE(estimator::find_estimator_type("dr")->uses_ranges);
  EXPECT_TRUE(estimator::find_estimator_type("ekf")->uses_ranges);
  EXPECT_EQ(estimator::find_estimator_type("kalman"), nullptr);
  estimator::EstimatorConfig c;
  c.name = "k1";
  c.type = "kalman";
  try {
    estimator::make_estimator(c, {});
    FAIL() << "no exception";
  } catch (const estimator::UnknownEstimatorType& e) {
    EXPECT_NE(std::string(e.what()).find("'kalman'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("known: dr, ekf, pf, ekf_aug, pf_aug"), std::string::npos) << e.what();
  }
  estimator::BankConfig bc;
  bc.estimators.push_back(c);
  EXPECT_THROW(estimator::EstimatorBank{bc}, estimator::UnknownEstimatorType);
}

TEST(EstimatorBank, refuses_two_estimators_of_the_same_name) {
  estimator::BankConfig bc = test::PaperBank{};
  bc.estimators.push_back(bc.estimators.back());
  EXPECT_THROW(estimator::EstimatorBank{bc}, std::invalid_argument);
}

// Every estimator dead reckons with its own DR model: the same positions, its own covariance.
TEST(EstimatorBank, each_estimator_assumes_its_own_dr_model) {
  estimator::BankConfig bc;
  bc.estimators.push_back({"dr", "dr", {}, {}, nullptr, 1, std::nullopt});
  estimator::DrErrorModel wide;
  wide.speed_bias_sigma_mps = 0.1;
  bc.estimators.push_back({"dr_wide", "dr", wide, {}, nullptr, 1, std::nullopt});
  estimator::EstimatorBank bank(bc);
  for (std::int64_t k = 0; k <= 100; ++k) bank.add_dr({k * 100'000'000, 1.0, 0.3, 50.0});
  const auto a = bank.estimate_at("dr", 10'000'000'000);
  const auto b = bank.estimate_at("dr_wide", 10'000'000'000);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->x_m, b->x_m);
  EXPECT_GT(b->p_m2.trace(), a->p_m2.trace());
}

TEST(EstimatorList, two_pfs_of_different_sizes_give_different_and_deterministic_outputs) {
  const Mission m = parse_mission(kHead + kTwoPfs, "two_pfs.yaml");
  ASSERT_EQ(m.estimators.size(), 4u);
  const MissionResult a = run_mission(m, 3);
  const MissionResult b = run_mission(m, 3);
  ASSERT_EQ(a.series.size(), 4u);
  EXPECT_EQ(a.series[3].estimator, "pf3k");
  EXPECT_EQ(summary_json(m, a, false).dump(), summary_json(m, b, false).dump());
  for (const std::string e : {"pf", "pf3k"}) expect_same_series(series(a, e), series(b, e));
  EXPECT_NE(series(a, "pf").samples.back().est_m, series(a, "pf3k").samples.back().est_m);
  EXPECT_GT(series(a, "pf3k").samples.back().n_eff, series(a, "pf").samples.back().n_eff);
  // Both filters work: well under the DR error at the end.
  const double dr = error_stats(series(a, "dr"), m.acoustic.cycle_ns).final_m;
  for (const std::string e : {"pf", "pf3k"})
    EXPECT_LT(error_stats(series(a, e), m.acoustic.cycle_ns).final_m, 0.5 * dr) << e;
}

// The first PF keeps the random stream "pf/<auv>" it had before there could be several: in a
// shared world, adding a second PF changes none of the others' numbers.
TEST(EstimatorList, a_second_pf_leaves_the_first_ones_numbers_unchanged) {
  const Mission two = parse_mission(kHead + kTwoPfs, "two_pfs.yaml");
  const Mission one = parse_mission(kHead + R"(estimators:
  - {name: dr, type: dr}
  - {name: ekf, type: ekf, gate_nis: 25}
  - {name: pf, type: pf, particles: 300, disc_radius_m: 4}
)", "one_pf.yaml");
  const MissionResult a = run_mission(two, 4), b = run_mission(one, 4);
  for (const std::string e : {"dr", "ekf", "pf"}) expect_same_series(series(a, e), series(b, e));
  EXPECT_EQ(estimator::random_stream(two.estimators, 2, "auv1"), "pf/auv1");
  EXPECT_EQ(estimator::random_stream(two.estimators, 3, "auv1"), "estimator/pf3k/auv1");
}

// Per-estimator worlds are named after the filters, whatever their names; DR runs in each and
// is reported from the first.
TEST(EstimatorList, per_estimator_worlds_and_the_guide_take_any_names) {
  std::string head = kHead;
  head.replace(head.find("world: shared"), 13, "world: per_estimator");
  const Mission m = parse_mission(head + R"(estimators:
  - {name: plain, type: dr}
  - {name: small, type: pf, particles: 200}
  - {name: big, type: pf, particles: 2000}
)", "worlds.yaml");
  const auto plans = plan_worlds(m);
  ASSERT_EQ(plans.size(), 2u);
  EXPECT_EQ(plans[0].name, "small");
  EXPECT_EQ(plans[1].name, "big");
  EXPECT_EQ(plans[1].guide, "big");
  EXPECT_EQ(plans[0].recorded, (std::set<std::string>{"plain", "small"}));
  EXPECT_EQ(plans[1].enabled, (std::set<std::string>{"plain", "big"}));
  const MissionResult r = run_mission(m, 1);
  ASSERT_EQ(r.series.size(), 3u);
  EXPECT_EQ(r.series[0].estimator, "plain");
  EXPECT_EQ(r.series[2].world, "big");

  const Mission shared = parse_mission(kHead + "guide: pf3k\n" + kTwoPfs, "guide.yaml");
  EXPECT_EQ(shared.guide, "pf3k");
  EXPECT_EQ(plan_worlds(shared).at(0).guide, "pf3k");
}

TEST(EstimatorList, bad_entries_are_errors_naming_file_line_column_and_key) {
  struct Case {
    std::string yaml, where, what;
  };
  const std::vector<Case> cases = {
      {"estimators:\n  - {name: dr, type: dr}\n  - {name: k, type: kalman}\n", "m.yaml:20:",
       "'estimators[1].type': unknown estimator type 'kalman' (known: dr, ekf, pf, ekf_aug, pf_aug)"},
      {"estimators:\n  - {name: dr, type: dr}\n  - {name: p, type: pf, particels: 10}\n", "m.yaml:20:",
       "'estimators[1].particels': unknown key"},
      {"estimators:\n  - {name: dr, type: dr}\n  - {name: dr, type: ekf}\n", "m.yaml:20:",
       "'estimators[1].name': duplicate estimator name 'dr'"},
      {"estimators:\n  - {name: dr, type: dr, gate_nis: 3}\n", "m.yaml:19:", "'estimators[0].gate_nis': unknown key"},
      {"estimators:\n  - {name: e, type: ekf, gate_nis: -1}\n", "m.yaml:19:", "'estimators[0].gate_nis'"},
      {"estimators:\n  - {name: 'a b', type: ekf}\n", "m.yaml:19:", "'estimators[0].name': must be 1-64"},
      {"estimators:\n  - {name: e, type: ekf, range_model: {sigma_m: 0, fraction: 0}}\n", "m.yaml:19:",
       "sigma_m or fraction must be > 0"},
      {"estimators: []\n", "m.yaml:18:", "'estimators': needs at least one estimator"},
      {"guide: pf9\nestimators:\n  - {name: pf, type: pf}\n", "m.yaml:18:", "'guide': no estimator named 'pf9'"},
      // The map form keeps its own checks.
      {"estimators:\n  ekf: {gate_nis: 3, gate: 4}\n", "m.yaml:19:", "'estimators.ekf.gate': unknown key"},
      {"estimators:\n  dr: false\n  ekf: {enabled: false}\n  pf: {enabled: false}\n", "m.yaml:19:",
       "every estimator is disabled"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(kHead + c.yaml);
    EXPECT_NE(e.find(c.what), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_EQ(e.rfind(c.where, 0), 0u) << c.yaml << " -> " << e;
    EXPECT_TRUE(std::regex_search(e, std::regex("^m\\.yaml:[0-9]+:[0-9]+: "))) << e;
  }
}

// An estimator fed from its vehicle's estimators file, written from the mission, runs exactly the
// bank the simulator derives: every mission, world and AUV, through a file and back.
class FileBankLink : public NavigationLink {
 public:
  FileBankLink(const Mission& m, std::uint64_t seed, const WorldPlan& plan) {
    for (const auto& a : m.auvs) {
      const std::string text = vehicle_estimators_yaml(m, vehicle_estimators(m, a, seed, plan.enabled));
      banks_.emplace_back(estimator::parse_vehicle_estimators(text, "vehicle.yaml").bank());
    }
  }
  void dr_sample(std::size_t auv, const estimator::DrSample& s) override { banks_[auv].add_dr(s); }
  void schedule(std::size_t, int, std::int64_t) override {}
  void ping(std::size_t auv, int, std::int64_t, std::int64_t, const std::optional<estimator::RangeObs>& obs) override {
    if (obs) banks_[auv].add_range(*obs);
  }
  std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& e, std::int64_t t) override {
    return banks_[auv].estimate_at(e, t);
  }
  estimator::BankCounters counters(std::size_t auv) const override { return banks_[auv].counters(); }

 private:
  std::vector<estimator::EstimatorBank> banks_;
};

class VehicleFile : public ::testing::TestWithParam<std::string> {};

TEST_P(VehicleFile, written_from_the_mission_gives_the_simulators_numbers_bit_for_bit) {
  const fs::path src = SBNAV_SOURCE_DIR;
  std::string text = read_text(src / "missions" / (GetParam() + ".yaml"));
  text = std::regex_replace(text, std::regex("\nduration_s: [0-9.]+\n"), "\nduration_s: 1800\n");
  const Mission m = parse_mission(text, GetParam() + ".yaml");
  for (const auto& plan : plan_worlds(m))
    for (const auto& a : m.auvs) {
      const auto v = vehicle_estimators(m, a, 2, plan.enabled);
      const auto back = estimator::parse_vehicle_estimators(vehicle_estimators_yaml(m, v), "v.yaml");
      EXPECT_EQ(back.prior.x_m, v.prior.x_m);
      EXPECT_EQ(back.prior.sigma_m, v.prior.sigma_m);
      EXPECT_EQ(back.dr_model.heading_bias_sigma_rad, v.dr_model.heading_bias_sigma_rad);
      EXPECT_EQ(back.dr_model.heading_sigma_rad, v.dr_model.heading_sigma_rad);
      EXPECT_EQ(back.dr_model.speed_bias_sigma_mps, v.dr_model.speed_bias_sigma_mps);
      EXPECT_EQ(back.range_model.abs_sigma_m, v.range_model.abs_sigma_m);
      EXPECT_EQ(back.range_model.fraction, v.range_model.fraction);
      EXPECT_EQ(back.output_period_ns, output_period_ns(m));
      EXPECT_EQ(back.run, plan.enabled);
      EXPECT_EQ(back.vehicle, a.name);
      EXPECT_EQ(back.seed, 2u);
    }
  const MissionResult direct = run_mission(m, 2);
  const MissionResult filed = run_with_links(
      m, 2, [&](const WorldPlan& plan) { return std::make_unique<FileBankLink>(m, 2, plan); });
  EXPECT_EQ(summary_json(m, direct, false).dump(), summary_json(m, filed, false).dump());
  ASSERT_EQ(direct.series.size(), filed.series.size());
  for (std::size_t i = 0; i < direct.series.size(); ++i) expect_same_series(direct.series[i], filed.series[i]);
}

INSTANTIATE_TEST_SUITE_P(Missions, VehicleFile,
                         ::testing::Values("paper_sim", "faulty_channel", "hil_short", "multi_auv",
                                           "novik_bay_2014", "unknown_start"));

TEST(VehicleFile, errors_name_file_line_column_and_key) {
  const std::string head = "output_period_s: 5\nprior: {x_m: 0, y_m: 0}\n";
  auto error_of = [](const std::string& yaml) {
    try {
      estimator::parse_vehicle_estimators(yaml, "v.yaml");
    } catch (const estimator::VehicleConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of(head + "estimators:\n  - {name: dr, type: dr}\n"), "");
  EXPECT_NE(error_of(head + "run: [ekf]\nestimators:\n  - {name: dr, type: dr}\n").find("v.yaml:3:7: 'run': no estimator named 'ekf'"),
            std::string::npos)
      << error_of(head + "run: [ekf]\nestimators:\n  - {name: dr, type: dr}\n");
  EXPECT_NE(error_of("prior: {x_m: 0, y_m: 0}\n").find("'output_period_s': required"), std::string::npos);
  EXPECT_NE(error_of(head + "mission: x\n").find("v.yaml:3:1: 'mission': unknown key"), std::string::npos)
      << error_of(head + "mission: x\n");
  EXPECT_NE(error_of(head + "estimators:\n  - {name: u, type: ukf}\n").find("v.yaml:4:"), std::string::npos);
}

// Each checked-in mission against the map form it had before the list (its copy in the fuzz
// corpus): the same estimators, the same numbers, bit for bit (cut to 30 min to stay quick;
// tests/system/test_golden.cpp compares the full missions with the recorded outputs).
class MapForm : public ::testing::TestWithParam<std::string> {};

TEST_P(MapForm, gives_the_same_outputs_as_the_list_form) {
  const fs::path src = SBNAV_SOURCE_DIR;
  std::string list = read_text(src / "missions" / (GetParam() + ".yaml"));
  const std::string old = read_text(src / "sim/core/fuzz/corpus" / (GetParam() + ".yaml"));
  const auto cut = [](std::string s) {
    const std::regex duration("\nduration_s: [0-9.]+\n");
    return std::regex_replace(s, duration, "\nduration_s: 1800\n");
  };
  // The list mission with its estimators replaced by the map form: the rest stays the list
  // mission's, whatever changed there since the copy.
  const auto at = [](const std::string& s) {
    const auto k = s.find("\nestimators:");
    EXPECT_NE(k, std::string::npos);
    return k;
  };
  ASSERT_EQ(old.substr(at(old) + 1).rfind("estimators:\n  dr:", 0), 0u) << "not the map form";
  const std::string mapped = list.substr(0, at(list)) + old.substr(at(old));
  Mission a = parse_mission(cut(list), "list.yaml");
  const Mission b = parse_mission(cut(mapped), "map.yaml");
  // The map form knows the paper's filters only: the list's later additions are left out.
  a.estimators.erase(std::remove_if(a.estimators.begin(), a.estimators.end(),
                                    [&](const estimator::EstimatorEntry& e) {
                                      for (const auto& f : b.estimators)
                                        if (f.name == e.name) return false;
                                      return true;
                                    }),
                     a.estimators.end());
  ASSERT_EQ(a.estimators.size(), b.estimators.size());
  for (std::size_t i = 0; i < a.estimators.size(); ++i) {
    EXPECT_EQ(a.estimators[i].name, b.estimators[i].name);
    EXPECT_EQ(a.estimators[i].type, b.estimators[i].type);
  }
  const MissionResult ra = run_mission(a, 2), rb = run_mission(b, 2);
  ASSERT_EQ(ra.series.size(), rb.series.size());
  for (std::size_t i = 0; i < ra.series.size(); ++i) {
    EXPECT_EQ(ra.series[i].estimator, rb.series[i].estimator);
    EXPECT_EQ(ra.series[i].world, rb.series[i].world);
    expect_same_series(ra.series[i], rb.series[i]);
  }
  EXPECT_EQ(summary_json(a, ra, false).dump(), summary_json(b, rb, false).dump());
}

INSTANTIATE_TEST_SUITE_P(Missions, MapForm,
                         ::testing::Values("paper_sim", "faulty_channel", "hil_short", "multi_auv",
                                           "novik_bay_2014", "unknown_start"));

}  // namespace
