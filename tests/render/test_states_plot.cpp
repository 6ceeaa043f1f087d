// states.png: the extra states of the estimators (biases, current, scales) against time, with
// +/-3 sigma and the truth. A scene of its own: small_circle's vehicle plus two estimators
// that carry extra states.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "sbnav/render/render.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;
using namespace sbnav::render;

namespace {

const Rgb kBlue{0, 114, 178};

std::size_t count_colour(const Image& im, const PixelRect& r, Rgb c, int tol = 12) {
  std::size_t n = 0;
  for (int y = std::max(0, r.y); y < std::min(im.info.height_px, r.y + r.height); ++y)
    for (int x = std::max(0, r.x); x < std::min(im.info.width_px, r.x + r.width); ++x) {
      const std::uint8_t* p = &im.bgr[(static_cast<std::size_t>(y) * im.info.width_px + x) * 3];
      if (std::abs(p[0] - c.b) <= tol && std::abs(p[1] - c.g) <= tol && std::abs(p[2] - c.r) <= tol) ++n;
    }
  return n;
}

const Image* find_states(const Drawing& d) {
  for (const auto& im : d.images)
    if (im.info.kind == ImageKind::states) return &im;
  return nullptr;
}

bool any_contains(const std::vector<std::string>& v, const std::string& part) {
  for (const auto& s : v)
    if (s.find(part) != std::string::npos) return true;
  return false;
}

constexpr double kBiasMps = 0.01;
constexpr double kHeadingBiasRad = 0.1 * M_PI / 180.0;

/// 30 min: "ekf" (blue, no extra states) and two augmented filters converging on the true
/// speed and heading biases; "pf_aug" carries the speed bias only.
Scene scene_with_states() {
  synth::Config c;
  c.duration_s = 1800.0;
  Scene s = synth::circle_scene(c);
  VehicleData& v = s.vehicles.front();
  Series aug = v.estimates.back();
  aug.name = "ekf_aug";
  v.estimates.push_back(aug);
  aug.name = "pf_aug";
  v.estimates.push_back(aug);
  StateSeries sb{"speed_bias_mps", "ekf_aug", {}}, hb{"heading_bias_rad", "ekf_aug", {}}, psb{"speed_bias_mps", "pf_aug", {}};
  StateSeries tsb{"speed_bias_mps", "truth", {}}, thb{"heading_bias_rad", "truth", {}};
  for (double t = 0.0; t <= 1800.0; t += 50.0) {
    const double k = std::exp(-t / 300.0);
    sb.pts.push_back({synth::ns(t), kBiasMps * (1.0 - k), 0.002 * k + 0.0005});
    hb.pts.push_back({synth::ns(t), kHeadingBiasRad * (1.0 - k), 0.003 * k + 0.0002});
    psb.pts.push_back({synth::ns(t), kBiasMps * (1.0 - 0.8 * k), 0.002 * k + 0.0008});
  }
  for (double t = 0.0; t <= 1800.0; t += 10.0) {
    tsb.pts.push_back({synth::ns(t), kBiasMps, 0.0});
    thb.pts.push_back({synth::ns(t), kHeadingBiasRad, 0.0});
  }
  v.states = {sb, hb, psb};
  v.state_truths = {tsb, thb};
  return s;
}

TEST(States, one_panel_per_state_on_one_time_axis_with_each_estimator_and_the_truth) {
  const Drawing d = draw_scene(scene_with_states(), Options{});
  const Image* im = find_states(d);
  ASSERT_TRUE(im);
  EXPECT_EQ(im->info.relative_path, fs::path("auv1") / "states.png");
  ASSERT_EQ(im->info.panels.size(), 2u);
  EXPECT_EQ(im->info.panels[0].quantity, "speed_bias_mps");
  EXPECT_EQ(im->info.panels[1].quantity, "heading_bias_rad");
  EXPECT_EQ(im->info.panels[0].rect.x, im->info.panels[1].rect.x);
  EXPECT_GT(im->info.panels[1].rect.y, im->info.panels[0].rect.y + im->info.panels[0].rect.height);
  EXPECT_DOUBLE_EQ(im->info.time_min_s, 0.0);
  EXPECT_DOUBLE_EQ(im->info.time_max_s, 1800.0);
  // The truth and the converged +/-3 sigma inside the range; radians shown in degrees.
  const PanelInfo& sp = im->info.panels[0];
  EXPECT_LT(sp.value_min_m, kBiasMps - 3 * 0.0005);
  EXPECT_GT(sp.value_max_m, kBiasMps + 3 * 0.0005);
  const PanelInfo& hp = im->info.panels[1];
  EXPECT_LT(hp.value_min_m, 0.1);
  EXPECT_GT(hp.value_max_m, 0.1);
  EXPECT_LT(hp.value_max_m, 2.0) << "degrees, not radians x 57";
  // Legend: both augmented filters, the truth and the band; not the EKF, which has no state.
  std::vector<std::string> labels;
  for (const auto& e : im->info.legend_entries) labels.push_back(e.label);
  EXPECT_TRUE(any_contains(labels, "ekf_aug"));
  EXPECT_TRUE(any_contains(labels, "pf_aug"));
  EXPECT_TRUE(any_contains(labels, "truth"));
  EXPECT_TRUE(any_contains(labels, "3 sigma"));
  EXPECT_EQ(count_colour(*im, sp.rect, kBlue), 0u) << "the EKF carries no extra state";
  for (const auto& e : im->info.legend_entries) {
    if (e.label.find("ekf_aug") == std::string::npos) continue;
    for (const auto& p : im->info.panels) EXPECT_GT(count_colour(*im, p.rect, e.colour), 100u) << p.quantity;
  }
  EXPECT_GT(count_colour(*im, sp.rect, Rgb{0, 0, 0}, 30), 200u) << "the truth";
}

TEST(States, without_extra_states_there_is_no_states_png_and_a_note_says_so) {
  synth::Config c;
  c.duration_s = 1800.0;
  const Drawing d = draw_scene(synth::circle_scene(c), Options{});
  EXPECT_EQ(find_states(d), nullptr);
  EXPECT_TRUE(any_contains(d.notes, "auv1: no estimator carries extra states; no states.png"));
  EXPECT_FALSE(any_contains(d.warnings, "states")) << "a note, not a warning";
}

TEST(States, nan_values_bad_sigmas_and_unknown_names_render_with_warnings) {
  Scene s = scene_with_states();
  VehicleData& v = s.vehicles.front();
  v.states[0].pts[3].value = std::nan("");
  v.states[0].pts[4].value = INFINITY;
  v.states[0].pts[5].sigma = -1.0;
  v.states[0].pts[6].sigma = std::nan("");
  v.states.push_back({"mystery_state", "ekf_aug", {{0, 1.0, 0.1}, {synth::ns(900), 2.0, 0.1}}});
  v.states.push_back({"", "ekf_aug", {{0, 1.0, 0.1}}});  // no name: left out
  const Drawing d = draw_scene(s, Options{});
  const Image* im = find_states(d);
  ASSERT_TRUE(im);
  ASSERT_EQ(im->info.panels.size(), 3u);
  EXPECT_EQ(im->info.panels[2].quantity, "mystery_state") << "an unknown state gets a panel under its own name";
  EXPECT_TRUE(any_contains(d.warnings, "auv1: 2 non-finite extra state values skipped"));

  // Only non-finite values: nothing to draw.
  Scene only_nan = scene_with_states();
  for (auto& st : only_nan.vehicles.front().states)
    for (auto& p : st.pts) p.value = std::nan("");
  const Drawing dn = draw_scene(only_nan, Options{});
  EXPECT_EQ(find_states(dn), nullptr);
  EXPECT_TRUE(any_contains(dn.notes, "with a finite value; no states.png"));
}

TEST(States, render_scene_writes_states_png_beside_the_other_images) {
  const fs::path dir = fs::temp_directory_path() / ("sbnav_states_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const RenderResult r = render_scene(scene_with_states(), Options{}, dir);
  EXPECT_TRUE(fs::exists(dir / "auv1" / "states.png"));
  bool listed = false;
  for (const auto& f : r.files) listed = listed || f == dir / "auv1" / "states.png";
  EXPECT_TRUE(listed);
  fs::remove_all(dir);
}

TEST(Golden, states_image_matches_the_checked_in_one) {
  const fs::path golden = fs::path(SBNAV_SOURCE_DIR) / "tests" / "data" / "render" / "states_800x600.png";
  Options o;
  o.width_px = 800;
  o.height_px = 600;
  const Drawing d = draw_scene(scene_with_states(), o);
  const Image* im = find_states(d);
  ASSERT_TRUE(im);
  const cv::Mat got(im->info.height_px, im->info.width_px, CV_8UC3, const_cast<std::uint8_t*>(im->bgr.data()));
  if (std::getenv("SBNAV_UPDATE_GOLDEN") && std::string(std::getenv("SBNAV_UPDATE_GOLDEN")) == "1") {
    ASSERT_TRUE(cv::imwrite(golden.string(), got));
    GTEST_SKIP() << "golden image written to " << golden;
  }
  const cv::Mat want = cv::imread(golden.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(want.empty()) << "missing " << golden << " (SBNAV_UPDATE_GOLDEN=1 writes it)";
  ASSERT_EQ(want.size(), got.size());
  cv::Mat diff;
  cv::absdiff(want, got, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3.0, 1.0);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  const cv::Mat big = (ch[0] > 40) | (ch[1] > 40) | (ch[2] > 40);
  EXPECT_LT(cv::countNonZero(big) / static_cast<double>(got.total()), 0.005);
}

}  // namespace
