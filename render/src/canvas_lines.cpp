/// @file
/// Clipped anti-aliased polylines in double precision, dashes, markers, ellipses, decimation.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"

namespace sbnav::render::detail {
namespace {

constexpr int kShift = 4;       // sub-pixel bits of OpenCV's fixed-point drawing
constexpr double kOne = 1 << kShift;

cv::Point fixed(cv::Point2d p, cv::Point origin) {
  return {static_cast<int>(std::lround((p.x - origin.x) * kOne)),
          static_cast<int>(std::lround((p.y - origin.y) * kOne))};
}

bool finite(cv::Point2d p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// Liang-Barsky: clips segment a-b to r (doubles); false when nothing is left.
bool clip_segment(cv::Point2d& a, cv::Point2d& b, const cv::Rect2d& r, bool& cut_a, bool& cut_b) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - r.x, r.x + r.width - a.x, a.y - r.y, r.y + r.height - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
  }
  cut_a = t0 > 0.0;
  cut_b = t1 < 1.0;
  const cv::Point2d a0 = a;
  if (cut_a) a = a0 + t0 * cv::Point2d(dx, dy);
  if (cut_b) b = a0 + t1 * cv::Point2d(dx, dy);
  return true;
}

void draw_runs(cv::Mat& img, const cv::Rect& clip, const std::vector<std::vector<cv::Point>>& runs,
               const cv::Scalar& colour, int thickness) {
  if (runs.empty()) return;
  cv::Mat view = img(clip);
  cv::polylines(view, runs, false, colour, thickness, cv::LINE_AA, kShift);
}

}  // namespace

void draw_polyline(cv::Mat& img, const cv::Rect& clip_rect, const std::vector<cv::Point2d>& pts,
                   const cv::Scalar& colour, int thickness, bool closed) {
  const cv::Rect clip = on_image(img, clip_rect);
  if (pts.size() < 2 || clip.width <= 0 || clip.height <= 0) return;
  const double grow = thickness + 3.0;
  const cv::Rect2d box(clip.x - grow, clip.y - grow, clip.width + 2 * grow, clip.height + 2 * grow);
  std::vector<std::vector<cv::Point>> runs;
  std::vector<cv::Point> run;
  bool open = false;  // the run's last point is the previous segment's unclipped end
  const std::size_t n = pts.size();
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    cv::Point2d a = pts[i];
    cv::Point2d b = pts[(i + 1) % n];
    if (!finite(a) || !finite(b)) {
      if (run.size() >= 2) runs.push_back(run);
      run.clear();
      open = false;
      continue;
    }
    bool cut_a = false;
    bool cut_b = false;
    if (!clip_segment(a, b, box, cut_a, cut_b)) {
      if (run.size() >= 2) runs.push_back(run);
      run.clear();
      open = false;
      continue;
    }
    if (!open || cut_a) {
      if (run.size() >= 2) runs.push_back(run);
      run.clear();
      run.push_back(fixed(a, clip.tl()));
    }
    run.push_back(fixed(b, clip.tl()));
    open = !cut_b;
    if (cut_b) {
      runs.push_back(run);
      run.clear();
    }
  }
  if (run.size() >= 2) runs.push_back(run);
  draw_runs(img, clip, runs, colour, thickness);
}

void draw_dashed(cv::Mat& img, const cv::Rect& clip, const std::vector<cv::Point2d>& pts,
                 const cv::Scalar& colour, int thickness, double on_px, double off_px) {
  const double period = on_px + off_px;
  std::vector<cv::Point2d> out;  // dashes separated by NaN points
  const cv::Point2d gap(std::numeric_limits<double>::quiet_NaN(), 0.0);
  double phase = 0.0;  // distance into the current period
  bool drawing = false;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const cv::Point2d a = pts[i];
    const cv::Point2d b = pts[i + 1];
    if (!finite(a) || !finite(b)) {
      if (drawing) out.push_back(gap);
      drawing = false;
      continue;
    }
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len > 1e6) {  // far off the image; not worth dashing
      if (drawing) out.push_back(gap);
      drawing = false;
      continue;
    }
    double s = 0.0;
    while (s < len) {
      const bool on = phase < on_px;
      const double left = on ? on_px - phase : period - phase;
      const double step = std::min(left, len - s);
      const cv::Point2d p0 = a + (s / len) * (b - a);
      const cv::Point2d p1 = a + ((s + step) / len) * (b - a);
      if (on) {
        if (!drawing) out.push_back(p0);
        out.push_back(p1);
        drawing = true;
      } else if (drawing) {
        out.push_back(gap);
        drawing = false;
      }
      s += step;
      phase += step;
      if (phase >= period) phase -= period;
    }
  }
  draw_polyline(img, clip, out, colour, thickness);
}

void draw_marker(cv::Mat& img, const cv::Rect& clip_rect, cv::Point2d at, Marker m,
                 double radius_px, const cv::Scalar& colour, int thickness) {
  const cv::Rect clip = on_image(img, clip_rect);
  if (!finite(at) || clip.width <= 0 || clip.height <= 0) return;
  const double r = radius_px;
  if (at.x < clip.x - 2 * r || at.y < clip.y - 2 * r || at.x > clip.x + clip.width + 2 * r ||
      at.y > clip.y + clip.height + 2 * r) {
    return;
  }
  cv::Mat view = img(clip);
  const cv::Point c = fixed(at, clip.tl());
  const int rr = static_cast<int>(std::lround(r * kOne));
  auto poly = [&](std::initializer_list<cv::Point2d> offs) {
    std::vector<cv::Point> p;
    for (const auto& o : offs) p.push_back(fixed(at + o, clip.tl()));
    cv::fillConvexPoly(view, p, colour, cv::LINE_AA, kShift);
  };
  switch (m) {
    case Marker::circle_open:
      cv::circle(view, c, rr, colour, thickness, cv::LINE_AA, kShift);
      break;
    case Marker::circle_filled:
      cv::circle(view, c, rr, colour, cv::FILLED, cv::LINE_AA, kShift);
      break;
    case Marker::square_filled:
      poly({{-r, -r}, {r, -r}, {r, r}, {-r, r}});
      break;
    case Marker::diamond_filled:
      poly({{0, -1.3 * r}, {1.3 * r, 0}, {0, 1.3 * r}, {-1.3 * r, 0}});
      break;
    case Marker::diamond_open: {
      std::vector<cv::Point> p;
      for (const auto& o : {cv::Point2d{0, -1.3 * r}, cv::Point2d{1.3 * r, 0},
                            cv::Point2d{0, 1.3 * r}, cv::Point2d{-1.3 * r, 0}}) {
        p.push_back(fixed(at + o, clip.tl()));
      }
      cv::polylines(view, std::vector<std::vector<cv::Point>>{p}, true, colour, thickness,
                    cv::LINE_AA, kShift);
      break;
    }
    case Marker::cross:
      cv::line(view, fixed(at + cv::Point2d(-r, -r), clip.tl()),
               fixed(at + cv::Point2d(r, r), clip.tl()), colour, thickness, cv::LINE_AA, kShift);
      cv::line(view, fixed(at + cv::Point2d(-r, r), clip.tl()),
               fixed(at + cv::Point2d(r, -r), clip.tl()), colour, thickness, cv::LINE_AA, kShift);
      break;
  }
}

std::vector<cv::Point2d> ellipse_points(cv::Point2d centre_px, double cov_xx_m2, double cov_xy_m2,
                                        double cov_yy_m2, double k2, double px_per_m,
                                        int segments) {
  const double a = cov_xx_m2;
  const double b = cov_xy_m2;
  const double d = cov_yy_m2;
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(d) || a < 0.0 || d < 0.0) {
    return {};
  }
  // Major axis at angle theta from north towards east.
  const double theta = 0.5 * std::atan2(2.0 * b, a - d);
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double l1 = a * c * c + 2.0 * b * s * c + d * s * s;
  const double l2 = a * s * s - 2.0 * b * s * c + d * c * c;
  if (!(l1 > 0.0) || l2 < -1e-9 * l1) return {};
  const double r1 = std::sqrt(k2 * l1) * px_per_m;
  const double r2 = std::sqrt(k2 * std::max(l2, 0.0)) * px_per_m;
  if (!std::isfinite(r1) || r1 > 1e7) return {};
  std::vector<cv::Point2d> out;
  out.reserve(static_cast<std::size_t>(segments));
  for (int i = 0; i < segments; ++i) {
    const double t = 2.0 * CV_PI * i / segments;
    const double n = r1 * c * std::cos(t) - r2 * s * std::sin(t);
    const double e = r1 * s * std::cos(t) + r2 * c * std::sin(t);
    out.emplace_back(centre_px.x + e, centre_px.y - n);
  }
  return out;
}

std::vector<cv::Point2d> decimate_distance(const std::vector<cv::Point2d>& pts, double min_px) {
  std::vector<cv::Point2d> out;
  if (pts.empty()) return out;
  out.reserve(std::min<std::size_t>(pts.size(), 4096));
  const double min2 = min_px * min_px;
  bool have_last = false;
  cv::Point2d last;
  std::size_t last_index = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const cv::Point2d& p = pts[i];
    if (!finite(p)) {
      if (have_last && last_index != i - 1) out.push_back(pts[i - 1]);  // end of this piece
      if (!out.empty() && finite(out.back())) out.push_back(p);
      have_last = false;
      continue;
    }
    if (!have_last) {
      out.push_back(p);
      last = p;
      last_index = i;
      have_last = true;
      continue;
    }
    const double dx = p.x - last.x;
    const double dy = p.y - last.y;
    if (dx * dx + dy * dy >= min2) {
      out.push_back(p);
      last = p;
      last_index = i;
    }
  }
  if (have_last && last_index != pts.size() - 1) out.push_back(pts.back());
  return out;
}

std::vector<cv::Point2d> decimate_columns(const std::vector<cv::Point2d>& pts) {
  std::vector<cv::Point2d> out;
  out.reserve(std::min<std::size_t>(pts.size(), 8192));
  std::size_t first = 0;
  std::size_t lo = 0;
  std::size_t hi = 0;
  std::size_t last = 0;
  bool open = false;
  double column = 0.0;
  auto flush = [&] {
    if (!open) return;
    std::size_t idx[4] = {first, lo, hi, last};
    std::sort(idx, idx + 4);
    for (int k = 0; k < 4; ++k) {
      if (k == 0 || idx[k] != idx[k - 1]) out.push_back(pts[idx[k]]);
    }
    open = false;
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const cv::Point2d& p = pts[i];
    if (!finite(p)) {
      flush();
      if (!out.empty() && finite(out.back())) out.push_back(p);
      continue;
    }
    const double col = std::floor(p.x);
    if (open && col == column) {
      if (p.y < pts[lo].y) lo = i;
      if (p.y > pts[hi].y) hi = i;
      last = i;
      continue;
    }
    flush();
    open = true;
    column = col;
    first = lo = hi = last = i;
  }
  flush();
  return out;
}

}  // namespace sbnav::render::detail
