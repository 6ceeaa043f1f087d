// errors.png with the posterior bound of a filter (sbnav run's bags): a dashed curve in the
// filter's colour in the horizontal panel, labelled in the legend; without one, as before.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "sbnav/render/render.hpp"
#include "synthetic.hpp"

using namespace sbnav::render;

namespace {

const Rgb kBlue{0, 114, 178};  // EKF

Scene scene_with(bool bound) {
  synth::Config c;
  c.duration_s = 1800.0;
  Scene s = synth::circle_scene(c);
  if (bound) {
    BoundCurve b{"ekf", {}};
    for (double t = 50.0; t <= 1800.0; t += 50.0) b.pts.push_back({synth::ns(t), 0.4});
    s.vehicles.front().bounds.push_back(b);
  }
  return s;
}

const Image& errors_of(const Drawing& d) {
  for (const auto& im : d.images)
    if (im.info.kind == ImageKind::errors) return im;
  throw std::runtime_error("no errors.png");
}

// EKF-blue pixels on the row band where the horizontal panel shows `v_m`.
std::size_t blue_on_row(const Image& im, double v_m) {
  const PanelInfo& p = im.info.panels.front();
  const double y = p.rect.y - 0.5 + (p.value_max_m - v_m) / (p.value_max_m - p.value_min_m) * p.rect.height;
  std::size_t n = 0;
  for (int yy = static_cast<int>(std::lround(y)) - 1; yy <= static_cast<int>(std::lround(y)) + 1; ++yy) {
    for (int x = p.rect.x + 2; x < p.rect.x + p.rect.width - 2; ++x) {
      const std::uint8_t* px = &im.bgr[(static_cast<std::size_t>(yy) * im.info.width_px + x) * 3];
      if (std::abs(px[0] - kBlue.b) <= 40 && std::abs(px[1] - kBlue.g) <= 40 && std::abs(px[2] - kBlue.r) <= 40) ++n;
    }
  }
  return n;
}

}  // namespace

TEST(Bound, is_a_labelled_dashed_curve_in_the_filters_colour) {
  const Drawing with = draw_scene(scene_with(true), Options{});
  const Drawing without = draw_scene(scene_with(false), Options{});
  const Image& a = errors_of(with);
  const Image& b = errors_of(without);
  bool labelled = false;
  for (const auto& e : a.info.legend_entries)
    if (e.label == "EKF posterior bound (1 sigma, sqrt trace)" && e.colour == kBlue) labelled = true;
  EXPECT_TRUE(labelled);
  for (const auto& e : b.info.legend_entries) EXPECT_EQ(e.label.find("bound"), std::string::npos) << e.label;
  // The bound does not set the scale.
  EXPECT_DOUBLE_EQ(a.info.panels.front().value_max_m, b.info.panels.front().value_max_m);
  // Dashed along the whole panel: about half the columns on its row, far more than the errors
  // cross it by chance.
  const std::size_t on = blue_on_row(a, 0.4), off = blue_on_row(b, 0.4);
  const auto width = static_cast<std::size_t>(a.info.panels.front().rect.width);
  EXPECT_GT(on, width / 3) << "with " << on << ", without " << off;
  EXPECT_GT(on, off + width / 4);
}

TEST(Bound, of_a_series_not_drawn_is_left_out_with_a_warning) {
  Scene s = scene_with(false);
  s.vehicles.front().bounds.push_back({"ukf", {{synth::ns(50.0), 1.0}}});
  const Drawing d = draw_scene(s, Options{});
  const Drawing plain = draw_scene(scene_with(false), Options{});
  EXPECT_EQ(errors_of(d).bgr, errors_of(plain).bgr);
  bool warned = false;
  for (const auto& w : d.warnings) warned = warned || w.find("bound of ukf") != std::string::npos;
  EXPECT_TRUE(warned);
}
