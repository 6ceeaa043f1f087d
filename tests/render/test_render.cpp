#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "canvas.hpp"  // internals: ticks, decimation
#include "sbnav/render/render.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;
using namespace sbnav::render;

namespace {

const Rgb kBlackC{0, 0, 0};
const Rgb kVermillion{213, 94, 0};
const Rgb kBlue{0, 114, 178};
const Rgb kGreen{0, 158, 115};
const Rgb kOrange{230, 159, 0};
const Rgb kSky{86, 180, 233};

std::size_t count_colour(const Image& im, const PixelRect& r, Rgb c, int tol = 12,
                         const std::vector<PixelRect>& except = {}) {
  std::size_t n = 0;
  for (int y = std::max(0, r.y); y < std::min(im.info.height_px, r.y + r.height); ++y) {
    for (int x = std::max(0, r.x); x < std::min(im.info.width_px, r.x + r.width); ++x) {
      bool skip = false;
      for (const auto& e : except) {
        skip = skip || (x >= e.x && x < e.x + e.width && y >= e.y && y < e.y + e.height);
      }
      if (skip) continue;
      const std::uint8_t* p = &im.bgr[(static_cast<std::size_t>(y) * im.info.width_px + x) * 3];
      if (std::abs(p[0] - c.b) <= tol && std::abs(p[1] - c.g) <= tol &&
          std::abs(p[2] - c.r) <= tol) {
        ++n;
      }
    }
  }
  return n;
}

const Image* find(const Drawing& d, ImageKind k, const std::string& vehicle = "auv1") {
  for (const auto& im : d.images) {
    if (im.info.kind == k && (k == ImageKind::overview || im.info.vehicle == vehicle)) return &im;
  }
  return nullptr;
}

bool any_contains(const std::vector<std::string>& v, const std::string& part) {
  for (const auto& s : v) {
    if (s.find(part) != std::string::npos) return true;
  }
  return false;
}

Scene small_circle() {
  synth::Config c;
  c.duration_s = 1800.0;
  return synth::circle_scene(c);
}

// A fresh folder under the system temp folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "sbnav_render_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path, ec);
  }
};

}  // namespace

TEST(Trajectory, images_have_the_requested_size) {
  Options o;
  o.width_px = 1000;
  o.height_px = 700;
  const Drawing d = draw_scene(small_circle(), o);
  ASSERT_EQ(d.images.size(), 2u);
  for (const auto& im : d.images) {
    EXPECT_EQ(im.info.width_px, 1000);
    EXPECT_EQ(im.info.height_px, 700);
    EXPECT_EQ(im.bgr.size(), 1000u * 700u * 3u);
  }
  EXPECT_EQ(d.images[0].info.relative_path, fs::path("auv1/trajectory.png"));
  EXPECT_EQ(d.images[1].info.relative_path, fs::path("auv1/errors.png"));
}

TEST(Trajectory, every_series_is_drawn_in_its_palette_colour) {
  const Scene full = small_circle();
  const Drawing d = draw_scene(full, Options{});
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im);
  ASSERT_TRUE(im->info.map);
  const PixelRect plot = im->info.map->plot;
  const std::vector<PixelRect> except{im->info.legend};
  struct Case {
    std::string name;
    Rgb colour;
  };
  for (const Case& c : {Case{"truth", kBlackC}, Case{"dr", kVermillion}, Case{"ekf", kBlue},
                        Case{"pf", kGreen}, Case{"asv1", kOrange}}) {
    Scene without = full;
    if (c.name == "truth") {
      without.vehicles[0].truth.reset();
    } else if (c.name == "asv1") {
      without.beacons.clear();
    } else {
      auto& e = without.vehicles[0].estimates;
      e.erase(std::remove_if(e.begin(), e.end(), [&](const Series& s) { return s.name == c.name; }),
              e.end());
    }
    const Drawing dw = draw_scene(without, Options{});
    const Image* w = find(dw, ImageKind::trajectory);
    ASSERT_TRUE(w);
    const std::size_t with_n = count_colour(*im, plot, c.colour, 12, except);
    const std::size_t without_n =
        count_colour(*w, w->info.map->plot, c.colour, 12, {w->info.legend});
    EXPECT_GT(with_n, without_n + 300) << c.name << ": " << with_n << " vs " << without_n;
  }
}

TEST(Trajectory, legend_has_a_swatch_of_every_series) {
  const Drawing d = draw_scene(small_circle(), Options{});
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im);
  std::vector<std::string> labels;
  for (const auto& e : im->info.legend_entries) labels.push_back(e.label);
  for (const char* l : {"truth", "DR", "EKF", "PF", "asv1", "95% error ellipse", "start", "end"}) {
    EXPECT_NE(std::find(labels.begin(), labels.end(), l), labels.end()) << l;
  }
  for (Rgb c : {kBlackC, kVermillion, kBlue, kGreen, kOrange}) {
    EXPECT_GE(count_colour(*im, im->info.legend, c, 4), 20u)
        << int(c.r) << "," << int(c.g) << "," << int(c.b);
  }
  // The legend is drawn beside the map or inside it, but always on the image.
  const PixelRect& L = im->info.legend;
  EXPECT_GE(L.x, 0);
  EXPECT_GE(L.y, 0);
  EXPECT_LE(L.x + L.width, im->info.width_px);
  EXPECT_LE(L.y + L.height, im->info.height_px);
  EXPECT_GT(L.width, 100);
}

namespace {
void expect_all_points_inside(const Scene& s, const Options& o) {
  const Drawing d = draw_scene(s, o);
  for (const auto& im : d.images) {
    if (!im.info.map) continue;
    const MapTransform& t = *im.info.map;
    std::size_t checked = 0;
    auto check = [&](const std::vector<TrackPoint>& pts, const std::string& what) {
      for (const auto& p : pts) {
        const Pixel px = t.to_pixel(p.x_m, p.y_m);
        ASSERT_TRUE(t.plot.contains(px.x, px.y))
            << what << " at (" << p.x_m << ", " << p.y_m << ") -> (" << px.x << ", " << px.y
            << ") outside " << t.plot.x << "," << t.plot.y << " " << t.plot.width << "x"
            << t.plot.height;
        ++checked;
      }
    };
    for (const auto& v : s.vehicles) {
      if (im.info.kind == ImageKind::trajectory && v.vehicle != im.info.vehicle) continue;
      if (v.truth) check(v.truth->pts, v.vehicle + "/truth");
      for (const auto& e : v.estimates) check(e.pts, v.vehicle + "/" + e.name);
      check(v.gnss_fixes, v.vehicle + "/gnss");
    }
    for (const auto& b : s.beacons) check(b.track.pts, b.name);
    EXPECT_GT(checked, 1000u);
    // One scale on both axes, and the plot inside the image.
    EXPECT_GT(t.px_per_m, 0.0);
    EXPECT_GE(t.plot.x, 0);
    EXPECT_LE(t.plot.x + t.plot.width, im.info.width_px);
    EXPECT_LE(t.plot.y + t.plot.height, im.info.height_px);
  }
}
}  // namespace

TEST(Trajectory, axis_range_contains_every_point) {
  expect_all_points_inside(small_circle(), Options{});
  Options small;
  small.width_px = 800;
  small.height_px = 600;
  expect_all_points_inside(small_circle(), small);
  synth::Config straight = synth::paper_config();
  straight.duration_s = 3600.0;
  straight.dr_period_s = 1.0;
  expect_all_points_inside(synth::circle_scene(straight), Options{});  // tall and thin
  Scene wide = small_circle();
  for (auto& p : wide.vehicles[0].truth->pts) p.y_m *= 6.0;  // wide and flat
  expect_all_points_inside(wide, Options{});
}

TEST(Trajectory, one_metre_is_the_same_on_both_axes) {
  // An exact circle of 500 m: its black pixels must span as many columns as rows.
  Scene s;
  s.mission_name = "circle";
  VehicleData v;
  v.vehicle = "auv1";
  v.truth = Series{"truth", {}};
  for (int i = 0; i <= 3600; ++i) {
    const double a = 2.0 * M_PI * i / 3600.0;
    TrackPoint p;
    p.stamp_ns = static_cast<std::int64_t>(i) * 1'000'000'000;
    p.x_m = 500.0 * std::cos(a);
    p.y_m = 500.0 * std::sin(a);
    v.truth->pts.push_back(p);
  }
  s.vehicles.push_back(v);
  Options o;
  o.width_px = 1400;  // not square: the plot must still be
  o.height_px = 800;
  const Drawing d = draw_scene(s, o);
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im);
  const MapTransform& t = *im->info.map;
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
  // Scan an annulus around the circle (so that axes, arrow and markers do not count).
  const Pixel c = t.to_pixel(0.0, 0.0);
  const double r_px = 500.0 * t.px_per_m;
  for (int y = 0; y < im->info.height_px; ++y) {
    for (int x = 0; x < im->info.width_px; ++x) {
      const double rr = std::hypot(x - c.x, y - c.y);
      if (std::fabs(rr - r_px) > 6.0) continue;
      const std::uint8_t* p = &im->bgr[(static_cast<std::size_t>(y) * im->info.width_px + x) * 3];
      if (p[0] < 60 && p[1] < 60 && p[2] < 60) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  ASSERT_GT(x1, x0);
  // The start and end markers sit on top (north): compare left, right and bottom radii.
  const double right = x1 - c.x;
  const double left = c.x - x0;
  const double bottom = y1 - c.y;
  EXPECT_NEAR(right, left, 1.5);
  EXPECT_NEAR(bottom, right, 1.5) << "circle drawn " << left + right << " wide, bottom radius "
                                  << bottom;
  EXPECT_NEAR(right, r_px, 3.0);
  EXPECT_GT(r_px, 200.0);
}

TEST(Trajectory, title_names_mission_vehicle_and_end_errors) {
  const Drawing d = draw_scene(small_circle(), Options{});
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im);
  const std::string& title = im->info.title;
  EXPECT_EQ(title.rfind("synthetic auv1 \xe2\x80\x94 end error DR ", 0), 0u) << title;
  for (const auto& st : d.stats) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s %.1f m", series_label(st.series).c_str(), st.end_m);
    if (st.end_m < 1.0)
      std::snprintf(buf, sizeof buf, "%s %.2f m", series_label(st.series).c_str(), st.end_m);
    EXPECT_NE(title.find(buf), std::string::npos) << buf << " not in " << title;
  }
}

TEST(Trajectory, end_detail_inset_is_drawn_when_there_is_room) {
  const Drawing d = draw_scene(small_circle(), Options{});
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im && im->info.inset);
  const PixelRect in = *im->info.inset;
  EXPECT_GT(in.width, 200);
  EXPECT_EQ(in.width, in.height);
  // Inside the image, right of the map, and with the filters' colours in it.
  EXPECT_GE(in.x, im->info.map->plot.x + im->info.map->plot.width);
  EXPECT_LE(in.x + in.width, im->info.width_px);
  EXPECT_GT(count_colour(*im, in, kBlue), 30u);
  EXPECT_GT(count_colour(*im, in, kGreen), 30u);
  Options no;
  no.end_inset = false;
  const Drawing d2 = draw_scene(small_circle(), no);
  EXPECT_FALSE(find(d2, ImageKind::trajectory)->info.inset);
}

TEST(Trajectory, range_circles_are_drawn_for_the_chosen_cycles) {
  Options o;
  o.range_circles = 4;
  const Drawing d = draw_scene(small_circle(), o);
  const Image* im = find(d, ImageKind::trajectory);
  std::vector<std::string> labels;
  for (const auto& e : im->info.legend_entries) labels.push_back(e.label);
  EXPECT_NE(std::find(labels.begin(), labels.end(), "range circle"), labels.end());
  const Rgb purple{204, 121, 167};
  EXPECT_GT(count_colour(*im, im->info.map->plot, purple, 12, {im->info.legend}), 300u);
  const Drawing none = draw_scene(small_circle(), Options{});
  const Image* n = find(none, ImageKind::trajectory);
  EXPECT_LT(count_colour(*n, n->info.map->plot, purple, 12, {n->info.legend}), 20u);
}

TEST(Trajectory, without_truth_says_so_and_shows_the_gnss_fixes) {
  Scene s = small_circle();
  auto& v = s.vehicles[0];
  v.gnss_fixes = {v.truth->pts.front(), v.truth->pts.back()};
  v.gnss_fixes[1].x_m += 3.0;
  v.gnss_fixes[1].y_m += 4.0;
  const TrackPoint surf = v.gnss_fixes[1];
  // The EKF ends exactly on the true end: 5 m from the surfacing fix.
  v.estimates[1].pts.back().x_m = v.truth->pts.back().x_m;
  v.estimates[1].pts.back().y_m = v.truth->pts.back().y_m;
  v.truth.reset();
  const Drawing d = draw_scene(s, Options{});
  ASSERT_EQ(d.images.size(), 1u);
  const Image& im = d.images[0];
  EXPECT_NE(im.info.title.find("no ground truth"), std::string::npos) << im.info.title;
  EXPECT_NE(im.info.title.find("EKF 5.0 m"), std::string::npos) << im.info.title;
  EXPECT_TRUE(any_contains(d.warnings, "no ground truth; no errors.png"));
  EXPECT_GT(count_colour(im, im.info.map->plot, kSky, 12, {im.info.legend}), 40u);
  for (const auto& st : d.stats) {
    EXPECT_TRUE(std::isnan(st.rms_m));
    EXPECT_EQ(st.compared, 0u);
  }
  (void)surf;
}

TEST(Errors, has_three_panels_on_one_time_axis) {
  const Drawing d = draw_scene(small_circle(), Options{});
  const Image* im = find(d, ImageKind::errors);
  ASSERT_TRUE(im);
  ASSERT_EQ(im->info.panels.size(), 3u);
  EXPECT_EQ(im->info.panels[0].quantity, "horizontal");
  EXPECT_EQ(im->info.panels[1].quantity, "north");
  EXPECT_EQ(im->info.panels[2].quantity, "east");
  for (std::size_t i = 0; i < 3; ++i) {
    const PanelInfo& p = im->info.panels[i];
    EXPECT_EQ(p.rect.x, im->info.panels[0].rect.x);
    EXPECT_EQ(p.rect.width, im->info.panels[0].rect.width);
    EXPECT_GT(p.rect.height, 200);
    if (i > 0) {
      EXPECT_GT(p.rect.y, im->info.panels[i - 1].rect.y + im->info.panels[i - 1].rect.height);
    }
  }
  EXPECT_EQ(im->info.panels[0].value_min_m, 0.0);
  EXPECT_EQ(im->info.panels[1].value_min_m, -im->info.panels[1].value_max_m);
  EXPECT_DOUBLE_EQ(im->info.time_min_s, 0.0);
  EXPECT_DOUBLE_EQ(im->info.time_max_s, 1800.0);
  // Every estimator's colour in every panel.
  for (const auto& p : im->info.panels) {
    for (Rgb c : {kVermillion, kBlue, kGreen}) EXPECT_GT(count_colour(*im, p.rect, c), 100u);
  }
}

TEST(Errors, keep_the_filters_readable_and_note_dr_off_scale) {
  const Drawing d = draw_scene(small_circle(), Options{});
  const Image* im = find(d, ImageKind::errors);
  ASSERT_TRUE(im);
  const Scene s = small_circle();
  for (const auto& p : im->info.panels) {
    EXPECT_EQ(p.clipped, std::vector<std::string>{"DR"}) << p.quantity;
    EXPECT_LT(p.value_max_m, 15.0) << p.quantity;
    EXPECT_GT(p.value_max_m, 2.0) << p.quantity;
  }
  // Every filter error lies inside its panel's range.
  for (const auto& e : s.vehicles[0].estimates) {
    if (e.name == "dr") continue;
    for (const auto& es : errors_against_truth(*s.vehicles[0].truth, e)) {
      EXPECT_LE(es.horizontal_m, im->info.panels[0].value_max_m);
      EXPECT_LE(std::fabs(es.dx_m), im->info.panels[1].value_max_m);
      EXPECT_LE(std::fabs(es.dy_m), im->info.panels[2].value_max_m);
    }
  }
}

TEST(Errors, a_filter_starting_far_off_does_not_set_the_scale) {
  Scene s = small_circle();
  auto& ekf = s.vehicles[0].estimates[1];
  for (std::size_t i = 0; i < 5; ++i) {  // 5 of 91 points: 300 m off with a wide covariance
    ekf.pts[i].x_m += 300.0;
    ekf.pts[i].cov_xx_m2 = ekf.pts[i].cov_yy_m2 = 1e4;
    ekf.pts[i].cov_xy_m2 = 0.0;
  }
  const Drawing d = draw_scene(s, Options{});
  const Image* im = find(d, ImageKind::errors);
  ASSERT_TRUE(im);
  EXPECT_LT(im->info.panels[0].value_max_m, 15.0);
  EXPECT_TRUE(any_contains(im->info.panels[0].clipped, "EKF"));
}

TEST(Stats, are_computed_on_every_point) {
  // Truth at 1 Hz along north; the estimate at 10 Hz, 1 m east of it, with one 100 m spike.
  Series truth{"truth", {}};
  for (int i = 0; i <= 1000; ++i) {
    TrackPoint p;
    p.stamp_ns = static_cast<std::int64_t>(i) * 1'000'000'000;
    p.x_m = i;
    truth.pts.push_back(p);
  }
  Series est{"ekf", {}};
  for (int i = 0; i <= 10000; ++i) {
    TrackPoint p;
    p.stamp_ns = static_cast<std::int64_t>(i) * 100'000'000;
    p.x_m = i * 0.1;
    p.y_m = i == 5000 ? 100.0 : 1.0;
    p.has_cov = true;
    p.cov_xx_m2 = p.cov_yy_m2 = 1.0;
    est.pts.push_back(p);
  }
  Scene s;
  s.mission_name = "stats";
  VehicleData v;
  v.vehicle = "auv1";
  v.truth = truth;
  v.estimates.push_back(est);
  s.vehicles.push_back(v);
  const Drawing d = draw_scene(s, Options{});
  ASSERT_EQ(d.stats.size(), 1u);
  const SeriesStats& st = d.stats[0];
  EXPECT_EQ(st.points, 10001u);
  EXPECT_EQ(st.valid_points, 10001u);
  EXPECT_EQ(st.compared, 10001u);
  EXPECT_NEAR(st.rms_m, std::sqrt((10000.0 * 1.0 + 100.0 * 100.0) / 10001.0), 1e-9);
  EXPECT_NEAR(st.max_m, 100.0, 1e-9);
  EXPECT_NEAR(st.end_m, 1.0, 1e-9);
  EXPECT_NEAR(st.end_dx_m, 0.0, 1e-9);
  EXPECT_NEAR(st.end_dy_m, 1.0, 1e-9);
  EXPECT_EQ(st.end_stamp_ns, 1000'000'000'000);
  EXPECT_NEAR(st.inside_95_fraction, 10000.0 / 10001.0, 1e-12);
}

TEST(Stats, errors_interpolate_truth_linearly_and_never_extrapolate) {
  Series truth{"truth", {}};
  for (auto [t, x, y] : {std::tuple{10.0, 10.0, 20.0}, std::tuple{0.0, 0.0, 0.0}}) {  // unsorted
    TrackPoint p;
    p.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    p.x_m = x;
    p.y_m = y;
    truth.pts.push_back(p);
  }
  Series est{"pf", {}};
  for (double t : {-1.0, 0.0, 2.5, 10.0, 11.0}) {
    TrackPoint p;
    p.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    p.x_m = t + 0.5;
    p.y_m = 2.0 * t - 0.25;
    p.has_cov = true;
    p.cov_xx_m2 = 4.0;
    p.cov_yy_m2 = 1.0;
    p.cov_xy_m2 = 0.0;
    est.pts.push_back(p);
  }
  TrackPoint nan = est.pts[2];
  nan.x_m = std::nan("");
  est.pts.push_back(nan);
  const auto e = errors_against_truth(truth, est);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].stamp_ns, 0);
  EXPECT_EQ(e[1].stamp_ns, 2'500'000'000);
  EXPECT_EQ(e[2].stamp_ns, 10'000'000'000);
  for (const auto& s : e) {
    EXPECT_NEAR(s.dx_m, 0.5, 1e-12);
    EXPECT_NEAR(s.dy_m, -0.25, 1e-12);
    EXPECT_NEAR(s.horizontal_m, std::hypot(0.5, 0.25), 1e-12);
    EXPECT_TRUE(s.has_cov);
    EXPECT_NEAR(s.sigma_x_m, 2.0, 1e-12);
    EXPECT_NEAR(s.sigma_y_m, 1.0, 1e-12);
    EXPECT_NEAR(s.sigma_major_m, 2.0, 1e-12);
    EXPECT_NEAR(s.nis, 0.25 / 4.0 + 0.0625, 1e-12);
  }
}

TEST(Stats, without_truth_the_offset_from_the_last_gnss_fix_is_reported) {
  auto scene_with_fix_at = [](double fix_t) {
    Scene s;
    VehicleData v;
    v.vehicle = "auv1";
    Series est{"ekf", {}};
    for (int i = 0; i <= 100; ++i) {
      TrackPoint p;
      p.stamp_ns = static_cast<std::int64_t>(i) * 1'000'000'000;
      p.x_m = i;
      est.pts.push_back(p);
    }
    v.estimates.push_back(est);
    TrackPoint fix;
    fix.stamp_ns = static_cast<std::int64_t>(fix_t * 1e9);
    fix.x_m = std::min(fix_t, 100.0) + 3.0;
    fix.y_m = 4.0;
    v.gnss_fixes = {fix};
    s.vehicles.push_back(v);
    return draw_scene(s, Options{}).stats.at(0).gnss_end_offset_m;
  };
  EXPECT_NEAR(scene_with_fix_at(50.5), 5.0, 1e-9);    // interpolated at the fix
  EXPECT_NEAR(scene_with_fix_at(120.0), 5.0, 1e-9);   // 20 s after the end: the last estimate
  EXPECT_TRUE(std::isnan(scene_with_fix_at(200.0)));  // too long after
}

TEST(BadInput, empty_series_one_point_nan_and_broken_covariances_render_with_warnings) {
  Scene s = small_circle();
  auto& v = s.vehicles[0];
  v.truth->pts.resize(1);      // one point of truth
  v.estimates[0].pts.clear();  // empty DR
  for (std::size_t i = 0; i < v.estimates[1].pts.size(); i += 3) {
    v.estimates[1].pts[i].x_m = std::nan("");  // a third of the EKF is NaN
  }
  v.estimates[2].pts[4].cov_xx_m2 = -1.0;  // broken covariances
  v.estimates[2].pts[5].cov_xy_m2 = 1e9;
  v.estimates[2].pts[6].cov_yy_m2 = std::numeric_limits<double>::infinity();
  std::swap(v.estimates[2].pts[10], v.estimates[2].pts[20]);  // out of order
  v.estimates[2].pts.insert(v.estimates[2].pts.begin() + 31, v.estimates[2].pts[30]);  // sent twice
  v.estimates[2].pts.insert(v.estimates[2].pts.begin() + 41, v.estimates[2].pts[40]);
  v.estimates[2].pts[41].x_m += 1.0;  // same stamp, another value: kept
  v.ranges[0].horizontal_range_m = std::nan("");
  v.ranges[1].horizontal_range_m = -3.0;
  Drawing d;
  ASSERT_NO_THROW(d = draw_scene(s, Options{}));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/dr: empty series; not drawn"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/ekf: 31 of 91 points skipped"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/pf: 3 covariances not finite or not positive"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/pf: stamps not in time order; sorted"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/pf: 1 repeated point (same stamp, same values"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1: 2 ranging cycles"));
  const Image* traj = find(d, ImageKind::trajectory);
  ASSERT_TRUE(traj);
  EXPECT_GT(count_colour(*traj, traj->info.map->plot, kBlue, 12, {traj->info.legend}), 100u);
  // One truth point overlaps only the estimates at that instant.
  const Image* err = find(d, ImageKind::errors);
  ASSERT_TRUE(err);
}

TEST(BadInput, a_scene_with_nothing_to_draw_warns_and_writes_nothing) {
  Scene s;
  s.warnings.push_back("from the decoder");
  Drawing d = draw_scene(s, Options{});
  EXPECT_TRUE(d.images.empty());
  ASSERT_GE(d.warnings.size(), 2u);
  EXPECT_EQ(d.warnings[0], "from the decoder");
  EXPECT_TRUE(any_contains(d.warnings, "no vehicles"));

  VehicleData v;
  v.vehicle = "auv1";
  v.truth = Series{"truth", {}};
  v.estimates.push_back(Series{"ekf", {}});
  TrackPoint nan;
  nan.x_m = std::nan("");
  v.estimates.push_back(Series{"pf", {nan, nan}});
  s.vehicles.push_back(v);
  d = draw_scene(s, Options{});
  EXPECT_TRUE(d.images.empty());
  EXPECT_TRUE(any_contains(d.warnings, "auv1: no truth, estimate or GNSS fix to draw"));
  EXPECT_TRUE(any_contains(d.warnings, "auv1/pf: no valid points"));
}

TEST(BadInput, huge_values_neither_crash_nor_squash_the_map) {
  Scene s = small_circle();
  auto& v = s.vehicles[0];
  v.estimates[1].pts[3].x_m = 1e300;
  v.estimates[1].pts[4].y_m = -1e300;
  v.estimates[2].pts[3].cov_xx_m2 = 1e300;
  v.estimates[2].pts[3].cov_yy_m2 = 1e300;
  v.ranges[0].horizontal_range_m = 1e300;
  v.ranges[1].beacon_x_m = 1e300;
  s.beacons[0].track.pts[2].x_m = std::numeric_limits<double>::infinity();
  Options o;
  o.range_circles = 100;
  Drawing d;
  ASSERT_NO_THROW(d = draw_scene(s, o));
  const Image* im = find(d, ImageKind::trajectory);
  ASSERT_TRUE(im);
  EXPECT_GT(im->info.map->px_per_m, 0.2);  // still about 2 km across, not 1e300 m
  EXPECT_TRUE(any_contains(d.warnings, "auv1/ekf: 2 of 91 points skipped"));
  EXPECT_TRUE(any_contains(d.warnings, "beacon asv1: 1 of"));
}

TEST(BadInput, extreme_stamps_neither_overflow_nor_crash) {
  Scene s;
  s.mission_name = "stamps";
  VehicleData v;
  v.vehicle = "auv1";
  const std::int64_t lo = std::numeric_limits<std::int64_t>::min();
  const std::int64_t hi = std::numeric_limits<std::int64_t>::max();
  v.truth = Series{"truth", {}};
  for (std::int64_t t : {lo, std::int64_t{0}, hi}) {
    TrackPoint p;
    p.stamp_ns = t;
    p.x_m = t == lo ? -100.0 : t == 0 ? 0.0 : 100.0;
    v.truth->pts.push_back(p);
  }
  Series ekf{"ekf", {}};
  for (std::int64_t t : {lo, lo / 2, std::int64_t{0}, hi / 2, hi}) {
    TrackPoint p;
    p.stamp_ns = t;
    p.x_m = static_cast<double>(t) / static_cast<double>(hi) * 100.0;
    p.y_m = 1.0;
    p.has_cov = true;
    p.cov_xx_m2 = p.cov_yy_m2 = 1.0;
    ekf.pts.push_back(p);
  }
  v.estimates.push_back(ekf);
  v.gnss_fixes.push_back(v.truth->pts.back());
  s.vehicles.push_back(v);
  Options o;
  o.ellipse_interval_s = 1e-9;
  Drawing d;
  ASSERT_NO_THROW(d = draw_scene(s, o));
  ASSERT_EQ(d.images.size(), 2u);
  ASSERT_EQ(d.stats.size(), 1u);
  EXPECT_EQ(d.stats[0].compared, 5u);
  EXPECT_NEAR(d.stats[0].rms_m, 1.0, 1e-6);  // interpolated across the whole int64 range
}

TEST(Options, bad_sizes_and_an_unknown_vehicle_are_clear_errors) {
  Options o;
  o.width_px = 10;
  try {
    draw_scene(small_circle(), o);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("image size 10x1200 out of range"), std::string::npos)
        << e.what();
  }
  Options n;
  n.ellipse_interval_s = std::nan("");
  EXPECT_THROW(draw_scene(small_circle(), n), RenderError);
  Options r;
  r.range_circles = -1;
  EXPECT_THROW(draw_scene(small_circle(), r), RenderError);
  Options v;
  v.vehicle = "auv9";
  try {
    draw_scene(small_circle(), v);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_STREQ(e.what(), "no vehicle 'auv9' in the scene (it has: auv1)");
  }
}

TEST(Files, writes_a_folder_per_vehicle_and_an_overview) {
  Scene s = small_circle();
  VehicleData two = s.vehicles[0];
  two.vehicle = "auv 2/x";  // not a file name
  for (auto& p : two.truth->pts) p.y_m += 300.0;
  s.vehicles.push_back(two);
  TempDir dir;
  const RenderResult r = render_scene(s, Options{}, dir.path);
  std::vector<std::string> rel;
  for (const auto& f : r.files) rel.push_back(fs::relative(f, dir.path).string());
  EXPECT_EQ(rel, (std::vector<std::string>{"auv1/trajectory.png", "auv1/errors.png",
                                           "auv_2_x/trajectory.png", "auv_2_x/errors.png",
                                           "overview.png"}));
  EXPECT_TRUE(
      any_contains(r.warnings, "auv 2/x: not a plain file name; written to folder auv_2_x"));
  for (const auto& f : r.files) {
    const cv::Mat m = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << f;
    EXPECT_EQ(m.cols, 1600);
    EXPECT_EQ(m.rows, 1200);
  }
  EXPECT_EQ(r.stats.size(), 6u);
  // Only one vehicle: no overview, still in its folder.
  Options one;
  one.vehicle = "auv1";
  TempDir d2;
  const RenderResult r2 = render_scene(s, one, d2.path);
  ASSERT_EQ(r2.files.size(), 2u);
  EXPECT_EQ(r2.files[0], d2.path / "auv1" / "trajectory.png");
}

TEST(Files, a_missing_or_unwritable_output_folder_is_a_clear_error) {
  TempDir dir;
  auto message = [&](const fs::path& out) -> std::string {
    try {
      render_scene(small_circle(), Options{}, out);
    } catch (const RenderError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message(dir.path / "nope"),
            "output folder " + (dir.path / "nope").string() + " does not exist");
  std::ofstream(dir.path / "file").put('x');
  EXPECT_EQ(message(dir.path / "file"),
            "output folder " + (dir.path / "file").string() + " is not a folder");
  fs::create_directory(dir.path / "blocked");
  std::ofstream(dir.path / "blocked" / "auv1").put('x');  // a file where the folder goes
  EXPECT_EQ(message(dir.path / "blocked")
                .rfind("cannot create folder " + (dir.path / "blocked" / "auv1").string(), 0),
            0u)
      << message(dir.path / "blocked");
  if (geteuid() != 0) {  // root writes anywhere
    fs::create_directory(dir.path / "ro");
    fs::permissions(dir.path / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_EQ(message(dir.path / "ro").rfind("cannot", 0), 0u) << message(dir.path / "ro");
  }
}

TEST(Golden, small_images_match_the_checked_in_ones) {
  const fs::path golden = fs::path(SBNAV_SOURCE_DIR) / "tests" / "data" / "render";
  Options o;
  o.width_px = 800;
  o.height_px = 600;
  o.range_circles = 3;
  const Drawing d = draw_scene(small_circle(), o);
  const bool update =
      std::getenv("SBNAV_UPDATE_GOLDEN") && std::string(std::getenv("SBNAV_UPDATE_GOLDEN")) == "1";
  for (const auto& im : d.images) {
    const std::string name =
        std::string(im.info.kind == ImageKind::errors ? "errors" : "trajectory") + "_800x600.png";
    const cv::Mat got(im.info.height_px, im.info.width_px, CV_8UC3,
                      const_cast<std::uint8_t*>(im.bgr.data()));
    if (update) {
      fs::create_directories(golden);
      ASSERT_TRUE(cv::imwrite((golden / name).string(), got));
      continue;
    }
    const cv::Mat want = cv::imread((golden / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(want.empty()) << "missing " << (golden / name)
                               << " (SBNAV_UPDATE_GOLDEN=1 writes it)";
    ASSERT_EQ(want.size(), got.size());
    cv::Mat diff;
    cv::absdiff(want, got, diff);
    const cv::Scalar mean = cv::mean(diff);
    const double mad = (mean[0] + mean[1] + mean[2]) / 3.0;
    std::vector<cv::Mat> ch;
    cv::split(diff, ch);
    cv::Mat big = (ch[0] > 40) | (ch[1] > 40) | (ch[2] > 40);
    const double frac = cv::countNonZero(big) / static_cast<double>(got.total());
    EXPECT_LT(mad, 1.0) << name << ": mean absolute difference " << mad
                        << " (SBNAV_UPDATE_GOLDEN=1 regenerates after a deliberate change)";
    EXPECT_LT(frac, 0.005) << name << ": " << frac * 100 << " % of pixels differ";
  }
  if (update) GTEST_SKIP() << "golden images written to " << golden;
}

TEST(Internals, tick_steps_are_one_two_or_five_times_a_power_of_ten) {
  using namespace sbnav::render::detail;
  EXPECT_DOUBLE_EQ(nice_step(0.37), 0.5);
  EXPECT_DOUBLE_EQ(nice_step(2.0), 2.0);
  EXPECT_DOUBLE_EQ(nice_step(7.0), 10.0);
  EXPECT_DOUBLE_EQ(nice_step(1234.0), 2000.0);
  EXPECT_DOUBLE_EQ(nice_floor(730.0), 500.0);
  EXPECT_DOUBLE_EQ(nice_floor(0.19), 0.1);
  EXPECT_EQ(ticks(-3.2, 7.1, 2.0), (std::vector<double>{-2, 0, 2, 4, 6}));
  EXPECT_EQ(tick_label(-1e-12, 0.5), "0.0");
  EXPECT_EQ(tick_label(2.5, 0.5), "2.5");
  EXPECT_EQ(tick_label(-1000.0, 500.0), "-1000");
  EXPECT_EQ(format_metres(146.24), "146.2 m");
  EXPECT_EQ(format_metres(0.917), "0.92 m");
  EXPECT_EQ(format_metres(21600.0), "21.60 km");
}

TEST(Internals, decimation_keeps_the_ends_and_the_extremes) {
  using namespace sbnav::render::detail;
  std::vector<cv::Point2d> line;
  for (int i = 0; i <= 100000; ++i) line.emplace_back(i * 0.01, 5.0);
  const auto d = decimate_distance(line, 1.0);
  EXPECT_EQ(d.size(), 1001u);
  EXPECT_EQ(d.front(), line.front());
  EXPECT_EQ(d.back(), line.back());
  // A NaN breaks the line and survives decimation as a break.
  line[50000].x = std::nan("");
  const auto b = decimate_distance(line, 1.0);
  EXPECT_EQ(std::count_if(b.begin(), b.end(), [](const cv::Point2d& p) { return std::isnan(p.x); }),
            1);
  // Columns: at most four points per pixel column, and each column's extremes kept.
  std::vector<cv::Point2d> noisy;
  sbnav::Rng rng(3);
  for (int i = 0; i < 100000; ++i) noisy.emplace_back(i * 0.005, rng.normal());
  noisy[777].y = 50.0;
  const auto c = decimate_columns(noisy);
  EXPECT_LE(c.size(), 4u * 500u);
  EXPECT_GE(c.size(), 3u * 500u);
  EXPECT_NE(std::find(c.begin(), c.end(), noisy[777]), c.end());
  EXPECT_EQ(c.front(), noisy.front());
  EXPECT_EQ(c.back(), noisy.back());
}
