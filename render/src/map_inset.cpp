/// @file
/// The end-detail inset: the tracks' last metres around the true end, at their own scale.

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "map_parts.hpp"

namespace sbnav::render::detail {

bool draw_end_inset(cv::Mat& img, const cv::Rect& r, const CleanVehicle& v,
                    const MapTransform& main_t, const Style& st) {
  if (r.empty() || on_image(img, r) != r) return false;
  double cn = 0.0;
  double ce = 0.0;
  if (v.truth) {
    cn = v.truth->pts.back().x_m;
    ce = v.truth->pts.back().y_m;
  } else if (!v.gnss.empty()) {
    cn = v.gnss.back().x_m;
    ce = v.gnss.back().y_m;
  } else {
    return false;
  }
  if (v.estimates.empty()) return false;
  struct End {
    const CleanSeries* s;
    double d;
    double r95;
    const TrackPoint* cov;
  };
  std::vector<End> ends;
  double d_min = std::numeric_limits<double>::infinity();
  for (const auto& s : v.estimates) {
    const TrackPoint& p = s.pts.back();
    End e{&s, std::hypot(p.x_m - cn, p.y_m - ce), 0.0, nullptr};
    for (auto it = s.pts.rbegin(); is_filter(s) && it != s.pts.rend() && it - s.pts.rbegin() < 64;
         ++it) {
      if (it->has_cov) {
        e.cov = &*it;
        const double a = it->cov_xx_m2;
        const double d = it->cov_yy_m2;
        const double lmax = 0.5 * (a + d) + std::hypot(0.5 * (a - d), it->cov_xy_m2);
        e.r95 = std::sqrt(kChi2Dof2P95 * std::max(lmax, 0.0));
        break;
      }
    }
    d_min = std::min(d_min, e.d);
    ends.push_back(e);
  }
  const double limit = 8.0 * std::max(d_min, 0.25);
  double half = 1.0;
  for (const auto& e : ends) {
    if (e.d > limit) continue;
    half = std::max({half, 1.35 * e.d, 1.1 * (e.d + e.r95)});
  }
  MapTransform t;
  t.px_per_m = r.width / (2.0 * half);
  t.east_min_m = ce - half;
  t.north_max_m = cn + half;
  t.plot = to_pixel_rect(r);

  // Where the inset is on the main map, when that is visible at all.
  const double main_px = 2.0 * half * main_t.px_per_m;
  if (main_px >= 6.0) {
    const cv::Point2d c = project(main_t, cn, ce);
    const cv::Rect box(static_cast<int>(c.x - main_px / 2), static_cast<int>(c.y - main_px / 2),
                       static_cast<int>(main_px), static_cast<int>(main_px));
    const cv::Rect plot = on_image(
        img, cv::Rect(main_t.plot.x, main_t.plot.y, main_t.plot.width, main_t.plot.height));
    if (!plot.empty()) {
      cv::Mat view = img(plot);
      cv::rectangle(view, box - plot.tl(), bgr(kMuted), 1, cv::LINE_8);
    }
  }

  img(r) = cv::Scalar(255, 255, 255);
  const double grid = nice_step(r.width / 5.0 / t.px_per_m);
  for (double e : ticks(t.east_min_m, t.east_max_m(), grid)) {
    const int x = static_cast<int>(std::lround(project(t, cn, e).x));
    cv::line(img, {x, r.y}, {x, r.y + r.height - 1}, bgr(kGrid), 1, cv::LINE_8);
  }
  for (double n : ticks(t.north_min_m(), t.north_max_m, grid)) {
    const int y = static_cast<int>(std::lround(project(t, n, ce).y));
    cv::line(img, {r.x, y}, {r.x + r.width - 1, y}, bgr(kGrid), 1, cv::LINE_8);
  }
  if (v.truth) draw_track(img, r, t, v.truth->pts, bgr(kBlack), st.line_px + 2);
  for (const auto& s : v.estimates) draw_track(img, r, t, s.pts, bgr(s.colour), st.line_px);
  for (const auto& e : ends) {
    if (e.cov) draw_ellipse_at(img, r, t, *e.cov, bgr(e.s->colour), st.thin_px, 2.0);
  }

  if (v.truth) {
    const auto& p = v.truth->pts.back();
    draw_marker(img, r, project(t, p.x_m, p.y_m), Marker::circle_filled, st.px(6.5), bgr(kBlack),
                1);
  }
  const cv::Point2d centre = project(t, cn, ce);
  int row = 0;
  for (const auto& e : ends) {
    const TrackPoint& p = e.s->pts.back();
    const cv::Point2d at = project(t, p.x_m, p.y_m);
    if (e.d <= limit) {
      draw_marker(img, r, at, Marker::circle_filled, st.px(7.5), bgr(kWhite), 1);
      draw_marker(img, r, at, Marker::circle_filled, st.px(5.5), bgr(e.s->colour), 1);
      continue;
    }
    // Off the inset: an arrow towards it, with its distance.
    const cv::Point2d u =
        (at - centre) / std::max(1e-9, std::hypot(at.x - centre.x, at.y - centre.y));
    const double hp = r.width / 2.0;
    const cv::Point2d a = centre + u * (0.50 * hp);
    const cv::Point2d b = centre + u * (0.90 * hp);
    cv::arrowedLine(img, a, b, bgr(e.s->colour), st.line_px, cv::LINE_AA, 0, 0.18);
    const std::string label = e.s->label + " " + format_metres(e.d);
    const TextBox tb = text_box(label, st.small_font, st.text_px);
    cv::Point2d lp = centre + u * (0.36 * hp);
    lp.y += row * (tb.height + st.px(4));
    const int lx = std::clamp(static_cast<int>(lp.x), r.x + tb.width / 2 + st.px(4),
                              r.x + r.width - tb.width / 2 - st.px(4));
    const int ly = std::clamp(static_cast<int>(lp.y) - tb.height / 2, r.y + st.px(4),
                              r.y + r.height - tb.height - st.px(4));
    put_text_halo(img, label, {lx, ly}, st.small_font, bgr(e.s->colour), st.text_px, Align::centre);
    ++row;
  }
  for (const auto& g : v.gnss) {
    draw_marker(img, r, project(t, g.x_m, g.y_m), Marker::diamond_open, st.px(9),
                bgr(series_colour("gnss")), st.line_px);
  }
  draw_scale_bar(img, r, t.px_per_m, st);
  put_text_halo(img, "end detail", {r.x + st.px(10), r.y + st.px(8)}, st.small_font, bgr(kMuted),
                st.text_px);
  cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
  return true;
}

}  // namespace sbnav::render::detail
