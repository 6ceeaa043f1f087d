// Extra states (biases, current, scales) through the outputs of the in-process simulation:
// the registry's run-time extension, the simulator's truth of each state, summary.json and
// estimates.csv. The estimator is tests/support/extras_estimator.hpp's, whose states have
// known values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/world.hpp"
#include "support/extras_estimator.hpp"

namespace {
using namespace sbnav;
namespace fs = std::filesystem;

// 20 min of the paper's geometry with every true extra state non-zero: a DVL scale factor,
// a heading bias that drifts, a current, a sound speed the AUV does not assume.
std::string mission_text(const std::string& extras_entry) {
  return R"(
mission: extras
seed: 3
duration_s: 1200
dr_period_s: 0.1
world: per_estimator
current: {north_mps: 0.05, east_mps: -0.1}
acoustic:
  cycle_s: 50
  sound_speed_true_mps: 1490
  sound_speed_assumed_mps: 1500
  range_sigma_m: 0.0
  range_sigma_fraction: 0.001
auvs:
  - name: auv1
    start: {x_m: 0, y_m: 0, heading_deg: 0}
    depth_m: 500
    speed_mps: 1.0
    path:
      straight: {heading_deg: 0}
    sensors:
      speed_bias_mps: 0.01
      speed_sigma_mps: 0.05
      heading_bias_deg: 0.1
      heading_sigma_deg: 0.5
      depth_sigma_m: 0.0
      heading_bias_drift: {sigma_deg: 1.0, tau_s: 600}
      dvl: {scale_factor: 1.01}
    prior: {error_sigma_m: 0.0, sigma_m: 1.0}
beacons:
  - name: asv1
    depth_m: 1
    max_speed_mps: 4
    start: {x_m: 0, y_m: 500}
    adaptive: {pattern: circle, radius_m: 500, step_deg: 20}
estimators:
  - name: dr
    type: dr
  - name: ekf
    type: ekf
)" + extras_entry;
}

const std::string kExtras = R"(  - name: xt
    type: extras_test
)";

const sim::Series& series(const sim::MissionResult& r, const std::string& est) {
  for (const auto& s : r.series)
    if (s.estimator == est) return s;
  throw std::runtime_error("no series " + est);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ExtraStates : public testing::Test {
 protected:
  void SetUp() override { test::register_extras_test_type(); }
};

TEST_F(ExtraStates, a_type_registered_at_run_time_is_found_and_a_second_registration_is_refused) {
  const auto* t = estimator::find_estimator_type("extras_test");
  ASSERT_NE(t, nullptr);
  EXPECT_NE(estimator::estimator_type_names().find("extras_test"), std::string::npos);
  EXPECT_EQ(estimator::estimator_types().front().name, "dr") << "built-in types first";
  EXPECT_THROW(estimator::register_estimator_type(test::extras_test_type()), std::invalid_argument);
  estimator::EstimatorType nameless = test::extras_test_type();
  nameless.name = "";
  EXPECT_THROW(estimator::register_estimator_type(nameless), std::invalid_argument);
  estimator::EstimatorType no_make = test::extras_test_type();
  no_make.name = "extras_test_without_make";
  no_make.make = nullptr;
  EXPECT_THROW(estimator::register_estimator_type(no_make), std::invalid_argument);
  EXPECT_EQ(estimator::find_estimator_type("extras_test_without_make"), nullptr);
  // A built-in name is taken too.
  estimator::EstimatorType ekf = test::extras_test_type();
  ekf.name = "ekf";
  EXPECT_THROW(estimator::register_estimator_type(ekf), std::invalid_argument);
}

TEST_F(ExtraStates, a_registered_type_runs_in_a_bank_and_reports_its_states) {
  estimator::BankConfig cfg;
  estimator::EstimatorConfig c;
  c.name = "xt";
  c.type = "extras_test";
  cfg.estimators.push_back(c);
  estimator::EstimatorBank bank(cfg);
  for (int i = 0; i <= 20; ++i) bank.add_dr({i * 100'000'000LL, 1.0, 0.0, 10.0});
  estimator::RangeObs obs;
  obs.stamp_ns = 1'000'000'000;
  obs.beacon_m = {0.0, 100.0, 1.0};
  obs.range_m = 100.0;
  bank.add_range(obs);
  const auto e = bank.estimate_at("xt", 2'000'000'000);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->extra.size(), 2u);
  EXPECT_EQ(e->extra[0].name, "speed_bias_mps");
  EXPECT_DOUBLE_EQ(e->extra[0].value, test::kBias0 + test::kBiasStep);
  EXPECT_DOUBLE_EQ(e->extra[0].sigma, test::kSigma0 / 2.0);
  EXPECT_EQ(e->extra[1].name, "range_scale");
}

TEST_F(ExtraStates, the_simulation_reports_each_estimated_state_with_its_truth) {
  const sim::Mission m = sim::parse_mission(mission_text(kExtras), "test");
  const sim::MissionResult r = sim::run_mission(m, 3);
  const sim::Series& xt = series(r, "xt");
  ASSERT_FALSE(xt.samples.empty());
  const sim::Sample& last = xt.samples.back();
  ASSERT_EQ(last.extra.size(), 2u);
  ASSERT_EQ(last.extra_truth.size(), 2u);
  EXPECT_DOUBLE_EQ(last.extra_truth[0], 0.01) << "speed bias";
  EXPECT_DOUBLE_EQ(last.extra_truth[1], 1490.0 / 1500.0) << "range scale: true over assumed";
  // Accepted ranges advance the test estimator's bias: 23 cycles in 20 min, minus the first.
  EXPECT_GT(last.extra[0].value, test::kBias0 + 10 * test::kBiasStep);
  // The paper's filters carry none.
  for (const auto& s : series(r, "ekf").samples) {
    EXPECT_TRUE(s.extra.empty());
    EXPECT_TRUE(s.extra_truth.empty());
  }
}

TEST_F(ExtraStates, the_truth_has_every_state_the_simulator_knows_and_nan_for_others) {
  sim::ExtraTruth x;
  x.speed_bias_mps = 1;
  x.speed_scale = 2;
  x.heading_bias_rad = 3;
  x.current_n_mps = 4;
  x.current_e_mps = 5;
  x.range_scale = 6;
  for (int s = 0; s < estimator::kAugStateCount; ++s)
    EXPECT_EQ(x.value(estimator::aug_state_name(static_cast<estimator::AugState>(s))), s + 1.0) << s;
  EXPECT_TRUE(std::isnan(x.value("mystery_state")));
  EXPECT_TRUE(std::isnan(x.value("")));
}

TEST_F(ExtraStates, estimates_csv_gets_a_column_triple_per_state_empty_where_an_estimator_lacks_it) {
  const sim::Mission m = sim::parse_mission(mission_text(kExtras), "test");
  const sim::MissionResult r = sim::run_mission(m, 3);
  const fs::path dir = fs::temp_directory_path() / ("sbnav_extras_" + std::to_string(::getpid()));
  sim::write_outputs(m, r, dir.string());
  std::istringstream csv(slurp(dir / "estimates.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t_s,vehicle,estimator,world,x_m,y_m,true_x_m,true_y_m,err_m,err_x_m,err_y_m,pxx_m2,pxy_m2,pyy_m2,n_eff,"
            "speed_bias_mps,speed_bias_mps_sigma,true_speed_bias_mps,range_scale,range_scale_sigma,true_range_scale");
  std::size_t ekf_rows = 0, xt_rows = 0;
  while (std::getline(csv, line)) {
    if (line.find(",ekf,") != std::string::npos) {
      ++ekf_rows;
      EXPECT_EQ(line.substr(line.size() - 6), ",,,,,,") << line;
    } else if (line.find(",xt,") != std::string::npos) {
      ++xt_rows;
      EXPECT_NE(line.find(",0.01,"), std::string::npos) << "the true speed bias: " << line;
    }
  }
  EXPECT_GT(ekf_rows, 0u);
  EXPECT_EQ(xt_rows, series(r, "xt").samples.size());

  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  const auto& xs = j["vehicles"]["auv1"]["xt"]["extra_states"];
  ASSERT_TRUE(xs.contains("speed_bias_mps")) << j.dump(2);
  const auto& sb = xs["speed_bias_mps"];
  const auto& last = series(r, "xt").samples.back().extra[0];
  EXPECT_EQ(sb["final"].get<double>(), last.value);
  EXPECT_EQ(sb["final_sigma"].get<double>(), last.sigma);
  EXPECT_EQ(sb["truth_final"].get<double>(), 0.01);
  EXPECT_EQ(sb["within_3sigma"].get<bool>(), std::fabs(last.value - 0.01) <= 3 * last.sigma);
  EXPECT_FALSE(j["vehicles"]["auv1"]["ekf"].contains("extra_states")) << "nothing added for the paper's filters";
  fs::remove_all(dir);
}

TEST_F(ExtraStates, without_extra_states_estimates_csv_has_the_columns_it_always_had) {
  const sim::Mission m = sim::parse_mission(mission_text(""), "test");
  const sim::MissionResult r = sim::run_mission(m, 3);
  EXPECT_TRUE(sim::extra_state_columns(r).empty());
  const fs::path dir = fs::temp_directory_path() / ("sbnav_noextras_" + std::to_string(::getpid()));
  sim::write_outputs(m, r, dir.string());
  std::istringstream csv(slurp(dir / "estimates.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,vehicle,estimator,world,x_m,y_m,true_x_m,true_y_m,err_m,err_x_m,err_y_m,pxx_m2,pxy_m2,pyy_m2,n_eff");
  fs::remove_all(dir);
}

TEST_F(ExtraStates, nan_and_unknown_states_are_reported_as_not_known_not_a_crash) {
  const sim::Mission nan_m = sim::parse_mission(mission_text(kExtras + "    mode: nan\n"), "test");
  const sim::MissionResult nan_r = sim::run_mission(nan_m, 3);
  const auto j = sim::extra_states_json(series(nan_r, "xt"));
  EXPECT_TRUE(j["speed_bias_mps"]["final"].is_null());
  EXPECT_TRUE(j["speed_bias_mps"]["within_3sigma"].is_null());
  EXPECT_EQ(j["speed_bias_mps"]["truth_final"].get<double>(), 0.01);

  const sim::Mission unk_m = sim::parse_mission(mission_text(kExtras + "    mode: unknown_name\n"), "test");
  const sim::MissionResult unk_r = sim::run_mission(unk_m, 3);
  const auto k = sim::extra_states_json(series(unk_r, "xt"));
  EXPECT_EQ(k["mystery_state"]["final"].get<double>(), 42.0);
  EXPECT_TRUE(k["mystery_state"]["truth_final"].is_null()) << "the simulator does not know it";
  EXPECT_TRUE(k["mystery_state"]["within_3sigma"].is_null());
  const fs::path dir = fs::temp_directory_path() / ("sbnav_unknown_" + std::to_string(::getpid()));
  sim::write_outputs(unk_m, unk_r, dir.string());
  std::istringstream csv(slurp(dir / "estimates.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_NE(header.find(",mystery_state,mystery_state_sigma,true_mystery_state"), std::string::npos);
  while (std::getline(csv, row))
    if (row.find(",xt,") != std::string::npos) {
      EXPECT_EQ(row.substr(row.size() - 6), ",42,1,") << "an unknown truth is an empty cell: " << row;
    }
  fs::remove_all(dir);
}

TEST_F(ExtraStates, the_true_heading_bias_drifts_and_the_current_is_reported_even_without_a_water_track_effect) {
  const sim::Mission m = sim::parse_mission(mission_text(kExtras), "test");
  // A world of its own: the truth straight from it, after a few steps.
  sim::World w(m, 3, sim::plan_worlds(m).front(), std::make_unique<sim::BankLink>(m, 3, sim::plan_worlds(m).front().enabled));
  w.start();
  const double first = w.extra_truth(0).heading_bias_rad;
  for (std::int64_t n = 1; n <= 3000; ++n) w.step(n);
  const sim::ExtraTruth x = w.extra_truth(0);
  EXPECT_NE(x.heading_bias_rad, first) << "Gauss-Markov drift on top of the fixed bias";
  EXPECT_NEAR(x.speed_scale, 0.01, 1e-15);
  EXPECT_NEAR(x.current_n_mps, 0.05, 1e-12);
  EXPECT_NEAR(x.current_e_mps, -0.1, 1e-12);
  EXPECT_DOUBLE_EQ(x.range_scale, 1490.0 / 1500.0);
}

}  // namespace
