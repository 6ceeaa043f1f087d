// errors.png: horizontal, north and east error against time, one panel each on a shared time
// axis, every estimate with the 3-sigma envelope of its own covariance (dashed, same colour).
//
// Scale: DR drifts to hundreds of metres while the filters stay within metres, so each panel's
// range is set by the series that are comparable to the best one: a series whose 99th
// percentile (of |error| and of its envelope, from where it has settled, see settled_from) is
// more than 8 times the best series' is left out of the range, drawn clipped at the panel edge
// and named in an "off scale" note with its largest error. The range is 1.1 times the largest
// 99th percentile of the remaining series; any of them that still leaves it is noted too.
//
// A filter with a posterior bound (sbnav run's bags) gets it in the horizontal panel as a
// short-dashed curve in its colour, labelled in the legend; it does not set the scale, so an
// image without bounds is what it always was.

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
constexpr double kExcludeFactor = 8.0;

struct Line {
  const CleanSeries* s;
  const std::vector<ErrorSample>* e;
};

double value(const ErrorSample& e, int q) {
  return q == 0 ? e.horizontal_m : q == 1 ? e.dx_m : e.dy_m;
}

double envelope(const ErrorSample& e, int q) {
  if (!e.has_cov) return kNaN;
  return 3.0 * (q == 0 ? e.sigma_major_m : q == 1 ? e.sigma_x_m : e.sigma_y_m);
}

double p99(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::floor(0.99 * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// One point per pixel column: the highest (upper) or lowest on screen; NaN breaks kept.
std::vector<cv::Point2d> column_extreme(const std::vector<cv::Point2d>& pts, bool upper) {
  std::vector<cv::Point2d> out;
  bool open = false;
  double col = 0.0;
  cv::Point2d best;
  for (const auto& p : pts) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      if (open) out.push_back(best);
      open = false;
      if (!out.empty() && std::isfinite(out.back().x)) out.emplace_back(kNaN, kNaN);
      continue;
    }
    const double c = std::floor(p.x);
    if (open && c == col) {
      if (upper ? p.y < best.y : p.y > best.y) best = p;
      continue;
    }
    if (open) out.push_back(best);
    open = true;
    col = c;
    best = p;
  }
  if (open) out.push_back(best);
  return out;
}

struct Panel {
  int q = 0;
  double lo = 0.0;
  double hi = 1.0;
  double step = 1.0;
  cv::Rect rect;
  std::vector<std::pair<const CleanSeries*, double>> clipped;  // series, largest |error|
  double y(double v) const { return rect.y - 0.5 + (hi - v) / (hi - lo) * rect.height; }
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Where a series has settled: the first sample whose envelope (or, without covariances, whose
// |error|) is at most its median. A filter started far off converges within a few cycles and
// that start would otherwise set the whole panel's scale.
std::size_t settled_from(const std::vector<ErrorSample>& es, int q) {
  std::vector<double> env;
  std::vector<double> abs;
  for (const auto& e : es) {
    const double en = envelope(e, q);
    if (std::isfinite(en)) env.push_back(en);
    abs.push_back(std::fabs(value(e, q)));
  }
  const bool by_env = env.size() * 2 >= es.size();
  const double m = median(by_env ? env : abs);
  for (std::size_t i = 0; i < es.size(); ++i) {
    const double x = by_env ? envelope(es[i], q) : std::fabs(value(es[i], q));
    if (x <= m) return i;
  }
  return 0;
}

void scale_panel(Panel& p, const std::vector<Line>& lines) {
  std::vector<double> scale(lines.size(), 0.0);
  std::vector<double> peak(lines.size(), 0.0);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::vector<double> a;
    std::vector<double> env;
    a.reserve(lines[i].e->size());
    const std::size_t from = settled_from(*lines[i].e, p.q);
    for (std::size_t j = 0; j < lines[i].e->size(); ++j) {
      const ErrorSample& e = (*lines[i].e)[j];
      const double v = std::fabs(value(e, p.q));
      peak[i] = std::max(peak[i], v);
      if (j < from) continue;
      a.push_back(v);
      const double en = envelope(e, p.q);
      if (std::isfinite(en)) env.push_back(en);
    }
    scale[i] = std::max(p99(std::move(a)), p99(std::move(env)));
    best = std::min(best, scale[i]);
  }
  const double limit = kExcludeFactor * std::max(best, 1e-3);
  double range = 0.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (scale[i] <= limit) range = std::max(range, scale[i]);
  }
  range = range > 0.0 ? 1.1 * range : 1.0;
  p.hi = range;
  p.lo = p.q == 0 ? 0.0 : -range;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (peak[i] > range) p.clipped.emplace_back(lines[i].s, peak[i]);
  }
}

const char* quantity(int q) { return q == 0 ? "horizontal" : q == 1 ? "north" : "east"; }
const char* axis_label(int q) {
  return q == 0 ? "horizontal error [m]" : q == 1 ? "x (north) error [m]" : "y (east) error [m]";
}

}  // namespace

Plot draw_errors(const CleanScene& scene, const CleanVehicle& v, const Options& opt) {
  Plot out;
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  out.img = cv::Mat(size, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat& img = out.img;

  std::vector<Line> lines;
  for (std::size_t i = 0; i < v.estimates.size(); ++i) {
    if (!v.errors[i].empty()) lines.push_back({&v.estimates[i], &v.errors[i]});
  }
  std::int64_t t_lo = std::numeric_limits<std::int64_t>::max();
  std::int64_t t_hi = std::numeric_limits<std::int64_t>::min();
  for (const auto& l : lines) {
    t_lo = std::min(t_lo, l.e->front().stamp_ns);
    t_hi = std::max(t_hi, l.e->back().stamp_ns);
  }
  double ts_lo = seconds(t_lo);
  double ts_hi = seconds(t_hi);
  if (!(ts_hi > ts_lo)) {
    ts_lo -= 30.0;
    ts_hi += 30.0;
  }
  // Mission time from 0 when the stamps look like it (0 .. 30 days), else from the first.
  const bool mission_clock = t_lo >= 0 && ts_hi <= 30.0 * 86400.0;
  if (mission_clock && ts_lo < 0.05 * (ts_hi - ts_lo)) ts_lo = 0.0;  // the axis from 0
  const double origin = mission_clock ? 0.0 : ts_lo;
  const double span = ts_hi - ts_lo;
  const double unit = span <= 600.0 ? 1.0 : span <= 3.0 * 3600.0 ? 60.0 : 3600.0;
  const char* unit_name = unit == 1.0 ? "s" : unit == 60.0 ? "min" : "h";
  const std::string time_label =
      std::string(mission_clock ? "mission time [" : "time since first sample [") + unit_name + "]";

  // Title and legend.
  out.info.title =
      scene.mission + " " + v.name + " \xe2\x80\x94 position error, estimate minus truth";
  const int title_bottom = [&] {
    double tf = st.title_font;
    while (tf > 0.35 && text_box(out.info.title, tf, st.title_px).width > size.width - 2 * st.pad) {
      tf *= 0.94;
    }
    const int y = st.pad + st.px(4);
    put_text(img, out.info.title, {size.width / 2, y}, tf, bgr(kBlack), st.title_px, Align::centre);
    return y + text_box(out.info.title, tf, st.title_px).height;
  }();
  std::vector<LegendItem> items;
  for (const auto& l : lines) items.push_back({l.s->label, l.s->colour, Glyph::line, st.line_px});
  items.push_back({"+/-3 sigma of own covariance (horizontal: 3 sqrt(largest eigenvalue))", kMuted,
                   Glyph::dashed, st.line_px});
  const auto bound_colour = [&](const BoundCurve& b) {
    for (const auto& l : lines)
      if (l.s->name == b.estimator) return l.s->colour;
    return kMuted;
  };
  cv::Size lsz = legend_size(items, st, true);
  cv::Rect legend_box(std::max(0, (size.width - lsz.width) / 2), title_bottom + st.px(14),
                      std::min(lsz.width, size.width), lsz.height);
  draw_legend(img, legend_box, items, st, true);
  out.info.legend = to_pixel_rect(legend_box);
  out.info.legend_entries = legend_entries(items);
  // The bounds on a legend row of their own, under the first one.
  std::vector<LegendItem> bound_items;
  for (const auto& b : v.bounds)
    bound_items.push_back({series_label(b.estimator) + " posterior bound (1 sigma, sqrt trace)", bound_colour(b),
                           Glyph::dashed, st.line_px});
  if (!bound_items.empty()) {
    const cv::Size bsz = legend_size(bound_items, st, true);
    const cv::Rect bound_box(std::max(0, (size.width - bsz.width) / 2), legend_box.y + legend_box.height + st.px(6),
                             std::min(bsz.width, size.width), bsz.height);
    draw_legend(img, bound_box, bound_items, st, true);
    legend_box |= bound_box;
    out.info.legend = to_pixel_rect(legend_box);
    for (const auto& e : legend_entries(bound_items)) out.info.legend_entries.push_back(e);
  }

  // Panels: ranges first, since the left margin depends on their labels.
  std::vector<Panel> panels(3);
  for (int q = 0; q < 3; ++q) {
    panels[static_cast<std::size_t>(q)].q = q;
    scale_panel(panels[static_cast<std::size_t>(q)], lines);
  }
  const TextBox tick_tb = text_box("0", st.tick_font, st.text_px);
  const TextBox label_tb = text_box("error [m]", st.label_font, st.text_px);
  const int tick_len = st.px(7);
  const int top = legend_box.y + legend_box.height + st.px(22);
  const int bottom = tick_len + st.px(6) + tick_tb.height + st.px(12) + label_tb.height + st.pad;
  const int gap = st.px(22);
  const int panel_h = std::max(20, (size.height - top - bottom - 2 * gap) / 3);
  int ylab_w = 0;
  for (auto& p : panels) {
    const double px_per_m = panel_h / (p.hi - p.lo);
    p.step = nice_step(st.px(48) / px_per_m);
    for (double val : ticks(p.lo, p.hi, p.step)) {
      ylab_w = std::max(ylab_w, text_box(tick_label(val, p.step), st.tick_font, st.text_px).width);
    }
  }
  const int left = st.pad + label_tb.height + st.px(14) + ylab_w + st.px(8) + tick_len;
  const int right = 2 * st.pad;
  const int width = std::max(40, size.width - left - right);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    panels[i].rect = cv::Rect(left, top + static_cast<int>(i) * (panel_h + gap), width, panel_h);
  }
  auto x_of = [&](double t_s) { return left - 0.5 + (t_s - ts_lo) / (ts_hi - ts_lo) * width; };
  const double t_step = nice_step(st.px(110) / (width / (span / unit)));
  const std::vector<double> tt = ticks((ts_lo - origin) / unit, (ts_hi - origin) / unit, t_step);

  for (auto& p : panels) {
    const cv::Rect& r = p.rect;
    // Grid and zero line.
    for (double tv : tt) {
      const int x = static_cast<int>(std::lround(x_of(tv * unit + origin)));
      cv::line(img, {x, r.y}, {x, r.y + r.height - 1}, bgr(kGrid), 1, cv::LINE_8);
    }
    const std::vector<double> vt = ticks(p.lo, p.hi, p.step);
    for (double val : vt) {
      const int y = static_cast<int>(std::lround(p.y(val)));
      cv::line(img, {r.x, y}, {r.x + r.width - 1, y}, bgr(val == 0.0 ? Rgb{170, 170, 170} : kGrid),
               1, cv::LINE_8);
    }
    // Envelopes, then the errors on top.
    for (const auto& l : lines) {
      for (int sign : {1, -1}) {
        if (p.q == 0 && sign < 0) continue;
        std::vector<cv::Point2d> pts;
        pts.reserve(l.e->size());
        for (const auto& e : *l.e) {
          const double en = envelope(e, p.q);
          pts.emplace_back(x_of(seconds(e.stamp_ns)), std::isfinite(en) ? p.y(sign * en) : kNaN);
          if (!std::isfinite(en)) pts.back().x = kNaN;
        }
        draw_dashed(img, r, column_extreme(pts, sign > 0), bgr(l.s->colour),
                    std::max(1, st.line_px - 1), st.px(10), st.px(7));
      }
    }
    for (const auto& l : lines) {
      std::vector<cv::Point2d> pts;
      pts.reserve(l.e->size());
      for (const auto& e : *l.e) pts.emplace_back(x_of(seconds(e.stamp_ns)), p.y(value(e, p.q)));
      draw_polyline(img, r, decimate_columns(pts), bgr(l.s->colour), st.line_px);
    }
    if (p.q == 0) {
      for (const auto& b : v.bounds) {
        std::vector<cv::Point2d> pts;
        pts.reserve(b.pts.size());
        for (const auto& bp : b.pts) pts.emplace_back(x_of(seconds(bp.stamp_ns)), p.y(bp.sigma_m));
        draw_dashed(img, r, pts, bgr(bound_colour(b)), st.line_px, st.px(4), st.px(4));
      }
    }
    // Frame, value ticks, label, off-scale notes.
    cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
    for (double val : vt) {
      const int y = static_cast<int>(std::lround(p.y(val)));
      cv::line(img, {r.x - tick_len, y}, {r.x - 1, y}, bgr(kAxis), 1, cv::LINE_8);
      put_text(img, tick_label(val, p.step), {r.x - tick_len - st.px(8), y - tick_tb.height / 2},
               st.tick_font, bgr(kBlack), st.text_px, Align::right);
    }
    for (double tv : tt) {
      const int x = static_cast<int>(std::lround(x_of(tv * unit + origin)));
      cv::line(img, {x, r.y + r.height}, {x, r.y + r.height + tick_len / 2}, bgr(kAxis), 1,
               cv::LINE_8);
    }
    put_text_vertical(
        img, axis_label(p.q),
        {r.x - tick_len - st.px(8) - ylab_w - st.px(14) - label_tb.height / 2, r.y + r.height / 2},
        st.label_font, bgr(kBlack), st.text_px);
    int ny = r.y + st.px(8);
    PanelInfo info;
    info.quantity = quantity(p.q);
    info.rect = to_pixel_rect(r);
    info.value_min_m = p.lo;
    info.value_max_m = p.hi;
    for (const auto& [s, peak] : p.clipped) {
      const std::string note = s->label + " off scale (max " + format_metres(peak) + ")";
      const cv::Rect tr = put_text_halo(img, note, {r.x + r.width - st.px(10), ny}, st.small_font,
                                        bgr(s->colour), st.text_px, Align::right);
      ny += tr.height + st.px(6);
      info.clipped.push_back(s->label);
    }
    out.info.panels.push_back(info);
  }
  // Shared time axis under the last panel.
  const cv::Rect& last = panels.back().rect;
  for (double tv : tt) {
    const int x = static_cast<int>(std::lround(x_of(tv * unit + origin)));
    const int y = last.y + last.height;
    cv::line(img, {x, y}, {x, y + tick_len}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(tv, t_step), {x, y + tick_len + st.px(6)}, st.tick_font, bgr(kBlack),
             st.text_px, Align::centre);
  }
  put_text(img, time_label,
           {last.x + last.width / 2, last.y + last.height + tick_len + st.px(18) + tick_tb.height},
           st.label_font, bgr(kBlack), st.text_px, Align::centre);

  out.info.kind = ImageKind::errors;
  out.info.vehicle = v.name;
  out.info.relative_path = std::filesystem::path(v.folder) / "errors.png";
  out.info.width_px = size.width;
  out.info.height_px = size.height;
  out.info.time_min_s = ts_lo;
  out.info.time_max_s = ts_hi;
  return out;
}

}  // namespace sbnav::render::detail
