/// @file
/// Marks drawn on a map: tracks, 95 % ellipses, range circles, the scale bar and the north arrow.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "map_parts.hpp"

namespace sbnav::render::detail {
namespace {

std::string scale_label(double m) {
  char buf[32];
  if (m >= 1000.0) {
    std::snprintf(buf, sizeof buf, "%g km", m / 1000.0);
  } else {
    std::snprintf(buf, sizeof buf, "%g m", m);
  }
  return buf;
}

}  // namespace

cv::Point2d project(const MapTransform& t, double n, double e) {
  const Pixel p = t.to_pixel(n, e);
  return {p.x, p.y};
}

std::vector<cv::Point2d> projected(const MapTransform& t, const std::vector<TrackPoint>& pts) {
  std::vector<cv::Point2d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(project(t, p.x_m, p.y_m));
  return decimate_distance(out, 1.0);
}

void draw_track(cv::Mat& img, const cv::Rect& clip, const MapTransform& t,
                const std::vector<TrackPoint>& pts, const cv::Scalar& colour, int thickness) {
  draw_polyline(img, clip, projected(t, pts), colour, thickness);
}

bool draw_ellipse_at(cv::Mat& img, const cv::Rect& clip, const MapTransform& t, const TrackPoint& p,
                     const cv::Scalar& colour, int thickness, double min_across_px) {
  const auto pts = ellipse_points(project(t, p.x_m, p.y_m), p.cov_xx_m2, p.cov_xy_m2, p.cov_yy_m2,
                                  kChi2Dof2P95, t.px_per_m);
  if (pts.empty()) return false;
  double r = 0.0;
  for (const auto& q : pts) r = std::max(r, std::hypot(q.x - pts[0].x, q.y - pts[0].y));
  if (r < min_across_px) return false;  // hidden under the track anyway
  draw_polyline(img, clip, pts, colour, thickness, true);
  return true;
}

// Ellipses are the filters': DR's own covariance grows without bound and would bury the map.
bool is_filter(const CleanSeries& s) { return s.name != "dr"; }

// Periodic 95 % ellipses: at the first point with a covariance at or after each multiple of
// the interval from the series' start. Returns how many were large enough to draw.
int draw_ellipses(cv::Mat& img, const cv::Rect& clip, const MapTransform& t, const CleanSeries& s,
                  double interval_s, int thickness, double min_across_px) {
  if (!(interval_s > 0.0) || s.pts.empty() || !is_filter(s)) return 0;
  const std::int64_t t0 = s.pts.front().stamp_ns;
  const double span_s = static_cast<double>(stamp_diff(t0, s.pts.back().stamp_ns)) * 1e-9;
  interval_s = std::max(interval_s, span_s / 10000.0);  // at most 10 000 ellipses
  int count = 0;
  double next_s = 0.0;
  for (const TrackPoint& p : s.pts) {
    if (!p.has_cov) continue;
    const double at_s = static_cast<double>(stamp_diff(t0, p.stamp_ns)) * 1e-9;
    if (at_s < next_s) continue;
    if (draw_ellipse_at(img, clip, t, p, bgr(s.colour), thickness, min_across_px)) ++count;
    next_s = (std::floor(at_s / interval_s) + 1.0) * interval_s;
  }
  return count;
}

std::vector<std::size_t> circle_cycles(const CleanVehicle& v, int wanted) {
  std::vector<std::size_t> out;
  if (wanted <= 0 || v.ranges.empty()) return out;
  const std::size_t n = v.ranges.size();
  const std::size_t every =
      (n + static_cast<std::size_t>(wanted) - 1) / static_cast<std::size_t>(wanted);
  for (std::size_t i = 0; i < n && out.size() < static_cast<std::size_t>(wanted); i += every) {
    out.push_back(i);
  }
  return out;
}

void draw_range_circles(cv::Mat& img, const cv::Rect& clip, const MapTransform& t,
                        const CleanVehicle& v, int wanted, const Style& st) {
  for (std::size_t i : circle_cycles(v, wanted)) {
    const RangeCycle& r = v.ranges[i];
    const cv::Point2d c = project(t, r.beacon_x_m, r.beacon_y_m);
    const double rad = r.horizontal_range_m * t.px_per_m;
    const int n = static_cast<int>(std::clamp(rad * 0.5, 48.0, 2000.0));
    std::vector<cv::Point2d> pts;
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * CV_PI * k / n;
      pts.emplace_back(c.x + rad * std::cos(a), c.y + rad * std::sin(a));
    }
    if (r.accepted) {
      draw_polyline(img, clip, pts, bgr(kRangeAccepted), st.thin_px, true);
    } else {
      pts.push_back(pts.front());
      draw_dashed(img, clip, pts, bgr(kRangeRejected), st.thin_px, st.px(8), st.px(6));
    }
    draw_marker(img, clip, c, Marker::circle_filled, st.px(3.5),
                bgr(r.accepted ? kRangeAccepted : kRangeRejected), 1);
  }
}

bool has_any_cov(const CleanVehicle& v) {
  for (const auto& s : v.estimates) {
    if (!is_filter(s)) continue;
    for (const auto& p : s.pts) {
      if (p.has_cov) return true;
    }
  }
  return false;
}

void draw_scale_bar(cv::Mat& img, const cv::Rect& plot, double px_per_m, const Style& st) {
  const double len_m = nice_floor(0.2 * plot.width / px_per_m);
  const int len = static_cast<int>(std::lround(len_m * px_per_m));
  if (len < st.px(20)) return;
  const std::string label = scale_label(len_m);
  const TextBox tb = text_box(label, st.small_font, st.text_px);
  const int x0 = plot.x + st.px(22);
  const int y = plot.y + plot.height - st.px(22);
  const int tick = st.px(7);
  const int th = std::max(2, st.line_px);
  for (const auto& [colour, w] : {std::pair{kWhite, th + 4}, std::pair{kBlack, th}}) {
    cv::line(img, {x0, y}, {x0 + len, y}, bgr(colour), w, cv::LINE_8);
    cv::line(img, {x0, y}, {x0, y - tick}, bgr(colour), w, cv::LINE_8);
    cv::line(img, {x0 + len, y}, {x0 + len, y - tick}, bgr(colour), w, cv::LINE_8);
  }
  put_text_halo(img, label, {x0 + len / 2, y - tick - tb.height - st.px(3)}, st.small_font,
                bgr(kBlack), st.text_px, Align::centre);
}

void draw_north_arrow(cv::Mat& img, const cv::Rect& plot, const Style& st) {
  const int x = plot.x + st.px(30);
  const int top = plot.y + st.px(14);
  const TextBox tb = text_box("N", st.label_font, st.title_px);
  const int tip = top + tb.height + st.px(4);
  const int tail = tip + st.px(46);
  const int half = st.px(9);
  if (tail + st.px(8) > plot.y + plot.height || plot.width < st.px(60)) return;
  put_text_halo(img, "N", {x, top}, st.label_font, bgr(kBlack), st.title_px, Align::centre);
  cv::line(img, {x, tip + st.px(10)}, {x, tail}, bgr(kWhite), std::max(2, st.line_px) + 4,
           cv::LINE_AA);
  cv::line(img, {x, tip + st.px(10)}, {x, tail}, bgr(kBlack), std::max(2, st.line_px), cv::LINE_AA);
  std::vector<cv::Point> head = {
      {x, tip}, {x + half, tip + st.px(20)}, {x, tip + st.px(14)}, {x - half, tip + st.px(20)}};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{head}, bgr(kBlack), cv::LINE_AA);
}

}  // namespace sbnav::render::detail
