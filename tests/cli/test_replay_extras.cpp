// The replay's divergence check of extra states (cli/replay_extras.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "replay_extras.hpp"

namespace {
using sbnav::cli::extra_divergence;
using sbnav::estimator::ExtraState;

TEST(ReplayExtras, equal_states_do_not_diverge_a_changed_or_missing_one_does) {
  const std::vector<ExtraState> rec = {{"speed_bias_mps", 0.01, 1e-4}, {"range_scale", std::nan(""), 0.5}};
  std::map<std::string, double> w;
  extra_divergence(rec, rec, w);
  EXPECT_EQ(w.at("speed_bias_mps"), 0.0);
  EXPECT_EQ(w.at("range_scale"), 0.0) << "NaN and NaN: the same";

  auto changed = rec;
  changed[0].value = 0.0105;
  extra_divergence(rec, changed, w);
  EXPECT_NEAR(w.at("speed_bias_mps"), 0.0005, 1e-15);
  changed = rec;
  changed[0].sigma = 2e-4;
  std::map<std::string, double> ws;
  extra_divergence(rec, changed, ws);
  EXPECT_NEAR(ws.at("speed_bias_mps"), 1e-4, 1e-18) << "a sigma that changed diverges too";

  std::map<std::string, double> wm;
  extra_divergence(rec, {rec[0]}, wm);
  EXPECT_TRUE(std::isinf(wm.at("range_scale"))) << "a state that went";
  std::map<std::string, double> wn;
  extra_divergence({}, rec, wn);
  EXPECT_TRUE(std::isinf(wn.at("speed_bias_mps"))) << "states that came";
  std::map<std::string, double> wnan;
  auto nan = rec;
  nan[0].value = std::nan("");
  extra_divergence(rec, nan, wnan);
  EXPECT_TRUE(std::isinf(wnan.at("speed_bias_mps"))) << "a value that became NaN";
  std::map<std::string, double> none;
  extra_divergence({}, {}, none);
  EXPECT_TRUE(none.empty()) << "the paper's filters: nothing to report";
}

}  // namespace
