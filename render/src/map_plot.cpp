// Maps in metres (trajectory.png, overview.png): east to the right, north up, one scale on both
// axes. The plot keeps the data's aspect ratio; the legend and the end-detail inset go into a
// column to its right when that costs the map little, the legend into an empty corner of the
// map otherwise.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "plots.hpp"

namespace sbnav::render::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Rgb kRangeAccepted{204, 121, 167};
const Rgb kRangeRejected{150, 150, 150};

struct Bounds {
  double e_lo = std::numeric_limits<double>::infinity();
  double e_hi = -std::numeric_limits<double>::infinity();
  double n_lo = std::numeric_limits<double>::infinity();
  double n_hi = -std::numeric_limits<double>::infinity();
  void add(double n, double e) {
    e_lo = std::min(e_lo, e);
    e_hi = std::max(e_hi, e);
    n_lo = std::min(n_lo, n);
    n_hi = std::max(n_hi, n);
  }
  void add(const std::vector<TrackPoint>& pts) {
    for (const auto& p : pts) add(p.x_m, p.y_m);
  }
  bool empty() const { return !(e_lo <= e_hi); }
};

struct Map {
  std::vector<const CleanVehicle*> vehicles;
  const std::vector<CleanSeries>* beacons = nullptr;
  bool overview = false;
  std::string title;
  std::string subtitle;
};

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

std::string scale_label(double m) {
  char buf[32];
  if (m >= 1000.0) {
    std::snprintf(buf, sizeof buf, "%g km", m / 1000.0);
  } else {
    std::snprintf(buf, sizeof buf, "%g m", m);
  }
  return buf;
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

// How many projected track points fall in `r` (to find an empty corner for the legend).
std::size_t points_in(const std::vector<std::vector<cv::Point2d>>& tracks, const cv::Rect& r) {
  std::size_t n = 0;
  for (const auto& t : tracks) {
    for (const auto& p : t) {
      if (p.x >= r.x && p.x < r.x + r.width && p.y >= r.y && p.y < r.y + r.height) ++n;
    }
  }
  return n;
}

struct Layout {
  MapTransform t;
  cv::Rect plot;
  double step_m = 1.0;
  bool side = false;  // legend (and inset) in a column right of the plot
  cv::Rect column;    // that column
};

double tick_step(double px_per_m, double lo, double hi, const Style& st) {
  double step = nice_step(st.px(75) / px_per_m);
  for (int i = 0; i < 8; ++i) {
    int widest = 0;
    for (double v : ticks(lo, hi, step)) {
      widest = std::max(widest, text_box(tick_label(v, step), st.tick_font, st.text_px).width);
    }
    if (step * px_per_m >= widest + st.px(16)) break;
    step = nice_step(step * 1.5);
  }
  return step;
}

Layout make_layout(cv::Rect avail, Bounds b, cv::Size legend, int column_min_w, const Style& st) {
  avail.width = std::max(avail.width, 40);  // tiny images with long labels: overlap, no crash
  avail.height = std::max(avail.height, 40);
  const double span_e0 = b.e_hi - b.e_lo;
  const double span_n0 = b.n_hi - b.n_lo;
  double span = std::max(span_e0, span_n0);
  if (!(span > 1.0)) span = 10.0;
  const double pad_m = 0.04 * span;
  const double ce = 0.5 * (b.e_lo + b.e_hi);
  const double cn = 0.5 * (b.n_lo + b.n_hi);
  double span_e = std::max(span_e0, 1e-3 * span) + 2.0 * pad_m;
  double span_n = std::max(span_n0, 1e-3 * span) + 2.0 * pad_m;

  const int gap = st.px(24);
  const int col_w = std::max(legend.width, column_min_w);
  const int region_a = avail.width - col_w - gap;
  const double kb = std::min(avail.width / span_e, avail.height / span_n);
  const double ka =
      region_a > 0.35 * avail.width ? std::min(region_a / span_e, avail.height / span_n) : 0.0;
  Layout L;
  L.side = ka >= 0.9 * kb;
  const double k = L.side ? ka : kb;
  const int region_w = L.side ? region_a : avail.width;
  // A track along one axis would make a sliver of a plot: show more of the other axis.
  span_e = std::max(span_e, 0.3 * region_w / k);
  span_n = std::max(span_n, 0.3 * avail.height / k);
  const int w = std::min(region_w, static_cast<int>(std::floor(span_e * k)));
  const int h = std::min(avail.height, static_cast<int>(std::floor(span_n * k)));
  int x = avail.x + (region_w - w) / 2;
  const int y = avail.y + (avail.height - h) / 2;
  if (L.side) {
    // Plot and column side by side, the pair centred; an inset as large as fits.
    const int avail_col = avail.width - w - gap;
    int used_col = legend.width;
    if (column_min_w > 0) {
      used_col = std::max(legend.width, std::min(avail_col, h - legend.height - gap));
    }
    used_col = std::min(used_col, avail_col);
    const int total = w + gap + used_col;
    x = avail.x + std::max(0, (avail.width - total) / 2);
    L.column = cv::Rect(x + w + gap, y, used_col, h);
  }
  L.plot = cv::Rect(x, y, w, h);
  L.t.px_per_m = k;
  L.t.east_min_m = ce - 0.5 * w / k;
  L.t.north_max_m = cn + 0.5 * h / k;
  L.t.plot = to_pixel_rect(L.plot);
  L.step_m = tick_step(k, L.t.east_min_m, L.t.east_max_m(), st);
  return L;
}

struct Margins {
  int left, right, top, bottom;
};

int title_block(cv::Mat* img, const std::string& title, const std::string& subtitle,
                const Style& st, double* title_font = nullptr) {
  const int w = img->cols;
  double tf = st.title_font;
  while (tf > 0.35 && text_box(title, tf, st.title_px).width > w - 2 * st.pad) tf *= 0.94;
  double sf = st.small_font;
  while (sf > 0.3 && text_box(subtitle, sf, st.text_px).width > w - 2 * st.pad) sf *= 0.94;
  if (title_font) *title_font = tf;
  const TextBox tb = text_box(title, tf, st.title_px);
  int y = st.pad + st.px(4);
  put_text(*img, title, {w / 2, y}, tf, bgr(kBlack), st.title_px, Align::centre);
  y += tb.height;
  if (!subtitle.empty()) {
    y += st.px(8);
    put_text(*img, subtitle, {w / 2, y}, sf, bgr(kMuted), st.text_px, Align::centre);
    y += text_box(subtitle, sf, st.text_px).height;
  }
  return y + st.px(18);
}

// The end detail: the last part of every track around the true end (or the last GNSS fix).
// Returns false when there is nothing to centre on.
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

Plot draw_map(const CleanScene& scene, const Map& m, const Options& opt, ImageKind kind) {
  Plot out;
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  out.img = cv::Mat(size, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat& img = out.img;
  (void)scene;

  Bounds b;
  bool any_truth = false;
  bool any_gnss = false;
  bool any_cov = false;
  for (const CleanVehicle* v : m.vehicles) {
    if (v->truth) {
      b.add(v->truth->pts);
      any_truth = true;
    }
    for (const auto& s : v->estimates) b.add(s.pts);
    b.add(v->gnss);
    any_gnss = any_gnss || !v->gnss.empty();
    any_cov = any_cov || has_any_cov(*v);
  }
  for (const auto& s : *m.beacons) b.add(s.pts);

  // Legend items.
  std::vector<LegendItem> items;
  if (any_truth) items.push_back({"truth", kBlack, Glyph::line, st.line_px + 2});
  for (const CleanVehicle* v : m.vehicles) {
    for (const auto& s : v->estimates) {
      bool seen = false;
      for (const auto& it : items) seen = seen || it.label == s.label;
      if (!seen) items.push_back({s.label, s.colour, Glyph::line, st.line_px});
    }
  }
  if (any_gnss) items.push_back({"GNSS fixes", series_colour("gnss"), Glyph::marker_diamond, 1});
  for (const auto& s : *m.beacons)
    items.push_back({s.name, s.colour, Glyph::thin_line, st.thin_px});
  const bool ellipses = any_cov && opt.ellipse_interval_s > 0.0;
  if (ellipses) items.push_back({"95% error ellipse", kMuted, Glyph::ellipse, st.thin_px});
  bool any_accepted = false;
  bool any_rejected = false;
  for (const CleanVehicle* v : m.vehicles) {
    for (std::size_t i : circle_cycles(*v, opt.range_circles)) {
      (v->ranges[i].accepted ? any_accepted : any_rejected) = true;
    }
  }
  if (any_accepted) items.push_back({"range circle", kRangeAccepted, Glyph::thin_line, st.thin_px});
  if (any_rejected) {
    items.push_back({"range circle, rejected", kRangeRejected, Glyph::dashed, st.thin_px});
  }
  items.push_back({"start", kBlack, Glyph::marker_open, st.line_px});
  items.push_back({"end", kBlack, Glyph::marker_filled, 1});
  cv::Size legend = legend_size(items, st, false);

  // Title, margins, layout (twice: the left margin depends on the tick labels).
  out.info.title = m.title;
  const int top = title_block(&img, m.title, m.subtitle, st);
  const TextBox tick_tb = text_box("0", st.tick_font, st.text_px);
  const TextBox label_tb = text_box("east [m]", st.label_font, st.text_px);
  const int tick_len = st.px(7);
  Margins mg{0, 2 * st.pad, top,
             tick_len + st.px(6) + tick_tb.height + st.px(12) + label_tb.height + st.pad};
  const bool want_inset = opt.end_inset && !m.overview && !m.vehicles.empty() &&
                          !m.vehicles[0]->estimates.empty() &&
                          (m.vehicles[0]->truth || !m.vehicles[0]->gnss.empty());
  const int column_min = want_inset ? st.px(330) : 0;
  int ylab_w = text_box("-00000", st.tick_font, st.text_px).width;
  Layout L;
  for (int pass = 0; pass < 2; ++pass) {
    mg.left = st.pad + label_tb.height + st.px(14) + ylab_w + st.px(8) + tick_len;
    const cv::Rect avail(mg.left, mg.top, size.width - mg.left - mg.right,
                         size.height - mg.top - mg.bottom);
    L = make_layout(avail, b, legend, column_min, st);
    int w = 0;
    for (double n : ticks(L.t.north_min_m(), L.t.north_max_m, L.step_m)) {
      w = std::max(w, text_box(tick_label(n, L.step_m), st.tick_font, st.text_px).width);
    }
    if (w == ylab_w) break;
    ylab_w = w;
  }
  const cv::Rect plot = L.plot;
  const MapTransform& t = L.t;
  out.info.map = t;

  // Grid.
  const std::vector<double> te = ticks(t.east_min_m, t.east_max_m(), L.step_m);
  const std::vector<double> tn = ticks(t.north_min_m(), t.north_max_m, L.step_m);
  for (double e : te) {
    const int x = static_cast<int>(std::lround(project(t, 0.0, e).x));
    cv::line(img, {x, plot.y}, {x, plot.y + plot.height - 1}, bgr(kGrid), 1, cv::LINE_8);
  }
  for (double n : tn) {
    const int y = static_cast<int>(std::lround(project(t, n, 0.0).y));
    cv::line(img, {plot.x, y}, {plot.x + plot.width - 1, y}, bgr(kGrid), 1, cv::LINE_8);
  }

  // Tracks: beacons under everything, truth under the estimates (a black casing where an
  // estimate lies on it), DR first, the filters last.
  std::vector<std::vector<cv::Point2d>> drawn;
  for (const auto& s : *m.beacons) {
    drawn.push_back(projected(t, s.pts));
    draw_polyline(img, plot, drawn.back(), bgr(s.colour), st.thin_px);
  }
  for (const CleanVehicle* v : m.vehicles)
    draw_range_circles(img, plot, t, *v, opt.range_circles, st);
  for (const CleanVehicle* v : m.vehicles) {
    if (v->truth) {
      drawn.push_back(projected(t, v->truth->pts));
      draw_polyline(img, plot, drawn.back(), bgr(kBlack), st.line_px + 2);
    }
  }
  for (const CleanVehicle* v : m.vehicles) {
    for (const auto& s : v->estimates) {
      drawn.push_back(projected(t, s.pts));
      draw_polyline(img, plot, drawn.back(), bgr(s.colour), st.line_px);
    }
  }
  int ellipses_drawn = 0;
  if (ellipses) {
    for (const CleanVehicle* v : m.vehicles) {
      for (const auto& s : v->estimates) {
        ellipses_drawn += draw_ellipses(img, plot, t, s, opt.ellipse_interval_s, st.thin_px,
                                        std::max(6.0, 3.0 * st.line_px));
      }
    }
  }
  std::vector<cv::Rect> name_boxes;
  for (const CleanVehicle* v : m.vehicles) {
    const TrackPoint* start = v->truth                ? &v->truth->pts.front()
                              : !v->estimates.empty() ? &v->estimates.front().pts.front()
                              : !v->gnss.empty()      ? &v->gnss.front()
                                                      : nullptr;
    if (start) {
      draw_marker(img, plot, project(t, start->x_m, start->y_m), Marker::circle_open, st.px(9),
                  bgr(kBlack), st.line_px);
    }
    auto end_marker = [&](const TrackPoint& p, Rgb c) {
      const cv::Point2d at = project(t, p.x_m, p.y_m);
      draw_marker(img, plot, at, Marker::circle_filled, st.px(7.5), bgr(kWhite), 1);
      draw_marker(img, plot, at, Marker::circle_filled, st.px(5.5), bgr(c), 1);
    };
    if (v->truth) end_marker(v->truth->pts.back(), kBlack);
    for (const auto& s : v->estimates) end_marker(s.pts.back(), s.colour);
    if (m.overview && start) {
      // The name next to the start, where it overlaps no name placed before.
      const cv::Point2d p = project(t, start->x_m, start->y_m);
      const TextBox tb = text_box(v->name, st.label_font, st.text_px);
      const int g = st.px(12);
      const int h = tb.height + st.px(4);
      const cv::Point cands[] = {{g, -h - g / 2},
                                 {g, g / 2},
                                 {-g - tb.width, -h - g / 2},
                                 {-g - tb.width, g / 2},
                                 {-tb.width / 2, -2 * h - g},
                                 {-tb.width / 2, h + g},
                                 {g, -2 * h - g},
                                 {g, h + g}};
      cv::Rect chosen;
      for (const cv::Point& c : cands) {
        const cv::Rect r(int(p.x) + c.x, int(p.y) + c.y, tb.width, tb.height);
        bool free = (r & plot) == r;
        for (const cv::Rect& o : name_boxes) free = free && (r & o).area() == 0;
        if (free) {
          chosen = r;
          break;
        }
      }
      if (chosen.area() == 0)
        chosen = cv::Rect(int(p.x) + g, int(p.y) + g / 2, tb.width, tb.height);
      put_text_halo(img, v->name, chosen.tl(), st.label_font, bgr(kBlack), st.text_px);
      name_boxes.push_back(chosen);
    }
  }

  // GNSS fixes last, as outlines: on a real mission they are the reference the end markers
  // are judged against.
  for (const CleanVehicle* v : m.vehicles) {
    for (const auto& g : v->gnss) {
      const cv::Point2d p = project(t, g.x_m, g.y_m);
      draw_marker(img, plot, p, Marker::diamond_open, st.px(9), bgr(series_colour("gnss")),
                  st.line_px);
      drawn.push_back({p});
    }
  }

  // Frame, ticks, labels.
  cv::rectangle(img, plot, bgr(kAxis), 1, cv::LINE_8);
  for (double e : te) {
    const int x = static_cast<int>(std::lround(project(t, 0.0, e).x));
    const int y = plot.y + plot.height;
    cv::line(img, {x, y}, {x, y + tick_len}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(e, L.step_m), {x, y + tick_len + st.px(6)}, st.tick_font, bgr(kBlack),
             st.text_px, Align::centre);
  }
  for (double n : tn) {
    const int y = static_cast<int>(std::lround(project(t, n, 0.0).y));
    cv::line(img, {plot.x - tick_len, y}, {plot.x - 1, y}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(n, L.step_m), {plot.x - tick_len - st.px(8), y - tick_tb.height / 2},
             st.tick_font, bgr(kBlack), st.text_px, Align::right);
  }
  put_text(img, "east [m]",
           {plot.x + plot.width / 2, plot.y + plot.height + tick_len + st.px(18) + tick_tb.height},
           st.label_font, bgr(kBlack), st.text_px, Align::centre);
  put_text_vertical(img, "north [m]",
                    {plot.x - tick_len - st.px(8) - ylab_w - st.px(14) - label_tb.height / 2,
                     plot.y + plot.height / 2},
                    st.label_font, bgr(kBlack), st.text_px);
  draw_north_arrow(img, plot, st);
  draw_scale_bar(img, plot, t.px_per_m, st);

  // Legend (and inset). No ellipse entry when all of them were too small to see, unless the
  // end detail will show the last ones.
  if (ellipses && ellipses_drawn == 0 && !(want_inset && L.side)) {
    items.erase(std::remove_if(items.begin(), items.end(),
                               [](const LegendItem& it) { return it.glyph == Glyph::ellipse; }),
                items.end());
    legend = legend_size(items, st, false);
  }
  cv::Rect legend_box;
  if (L.side) {
    legend_box = cv::Rect(L.column.x, L.column.y, legend.width, legend.height);
    const int inset_top = legend_box.y + legend.height + st.px(24);
    const int s = std::min(L.column.width, L.column.y + L.column.height - inset_top);
    if (want_inset && s >= st.px(160)) {
      const cv::Rect r(L.column.x, inset_top, s, s);
      if (draw_end_inset(img, r, *m.vehicles[0], t, st)) out.info.inset = to_pixel_rect(r);
    }
  } else {
    const int g = st.px(10);
    const cv::Rect tr(plot.x + plot.width - legend.width - g, plot.y + g, legend.width,
                      legend.height);
    const cv::Rect br(tr.x, plot.y + plot.height - legend.height - g, legend.width, legend.height);
    legend_box = points_in(drawn, br) < points_in(drawn, tr) ? br : tr;
  }
  legend_box &= cv::Rect(0, 0, size.width, size.height);
  draw_legend(img, legend_box, items, st, false);
  out.info.legend = to_pixel_rect(legend_box);
  out.info.legend_entries = legend_entries(items);
  out.info.kind = kind;
  out.info.width_px = size.width;
  out.info.height_px = size.height;
  return out;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? sep : "") + parts[i];
  return s;
}

std::string duration_of(const std::vector<const CleanVehicle*>& vs) {
  std::int64_t lo = std::numeric_limits<std::int64_t>::max();
  std::int64_t hi = std::numeric_limits<std::int64_t>::min();
  auto add = [&](const std::vector<TrackPoint>& p) {
    if (p.empty()) return;
    lo = std::min(lo, p.front().stamp_ns);
    hi = std::max(hi, p.back().stamp_ns);
  };
  for (const CleanVehicle* v : vs) {
    if (v->truth) add(v->truth->pts);
    for (const auto& s : v->estimates) add(s.pts);
  }
  if (lo > hi) return "";
  return format_duration(seconds(hi) - seconds(lo));
}

}  // namespace

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s)) return "n/a";
  if (s >= 3600.0) {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
  } else if (s >= 120.0) {
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  }
  return buf;
}

Plot draw_trajectory(const CleanScene& scene, const CleanVehicle& v, const Options& opt) {
  Map m;
  m.vehicles = {&v};
  m.beacons = &scene.beacons;
  const std::string head = scene.mission + " " + v.name + " \xe2\x80\x94 ";
  std::vector<std::string> ends;
  std::vector<std::string> rms;
  std::vector<std::string> gnss;
  for (std::size_t i = 0, k = 0; i < v.stats.size(); ++i) {
    const SeriesStats& s = v.stats[i];
    if (s.valid_points == 0) continue;
    const std::string& label = v.estimates[k++].label;
    if (s.compared > 0) {
      ends.push_back(label + " " + format_metres(s.end_m));
      rms.push_back(label + " " + format_metres(s.rms_m));
    }
    if (std::isfinite(s.gnss_end_offset_m))
      gnss.push_back(label + " " + format_metres(s.gnss_end_offset_m));
  }
  if (v.truth) {
    m.title =
        head + (ends.empty() ? "no estimate overlaps the truth" : "end error " + join(ends, ", "));
  } else {
    m.title = head + "no ground truth";
    if (!gnss.empty()) m.title += "; end offset from last GNSS fix " + join(gnss, ", ");
  }
  std::vector<std::string> sub;
  const std::string d = duration_of(m.vehicles);
  if (!d.empty()) sub.push_back(d);
  if (!rms.empty()) sub.push_back("RMS error " + join(rms, ", "));
  bool cov = has_any_cov(v);
  if (cov && opt.ellipse_interval_s > 0.0) {
    sub.push_back("95% ellipses every " + format_duration(opt.ellipse_interval_s));
  }
  const std::size_t circles = circle_cycles(v, opt.range_circles).size();
  if (circles > 0) {
    sub.push_back(std::to_string(circles) + " of " + std::to_string(v.ranges.size()) +
                  " range circles");
  }
  m.subtitle = join(sub, ";   ");
  Plot p = draw_map(scene, m, opt, ImageKind::trajectory);
  p.info.vehicle = v.name;
  p.info.relative_path = std::filesystem::path(v.folder) / "trajectory.png";
  return p;
}

Plot draw_overview(const CleanScene& scene, const Options& opt) {
  Map m;
  m.overview = true;
  m.beacons = &scene.beacons;
  std::vector<std::string> names;
  for (const auto& v : scene.vehicles) {
    if (!v.truth && v.estimates.empty() && v.gnss.empty()) continue;
    m.vehicles.push_back(&v);
    names.push_back(v.name);
  }
  m.title = scene.mission + " \xe2\x80\x94 " + std::to_string(m.vehicles.size()) + " vehicles";
  std::vector<std::string> sub{join(names, ", ")};
  const std::string d = duration_of(m.vehicles);
  if (!d.empty()) sub.push_back(d);
  m.subtitle = join(sub, ";   ");
  Plot p = draw_map(scene, m, opt, ImageKind::overview);
  p.info.relative_path = "overview.png";
  return p;
}

}  // namespace sbnav::render::detail
