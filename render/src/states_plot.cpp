// states.png: the states an estimator carries beyond the position (biases, current, scales),
// one panel per state on a shared time axis: each estimator's value (solid) with its
// +/-3 sigma (dashed, same colour) and the truth (black) where the bag has it. The paper's
// filters carry none: a vehicle without any extra state gets no states.png, and a note says so.
//
// Scale: a state's prior sigma is many times its converged one, so the value range of a panel
// is that of the 1st to 99th percentile of every value, band edge and truth of it; what leaves
// it is drawn clipped at the panel edge. Radians are shown in degrees.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "plots.hpp"

namespace sbnav::render::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 57.29577951308232;

/// A state's display: its name without the unit suffix, the unit and the factor to it.
struct Unit {
  std::string label;
  double factor = 1.0;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Unit unit_of(const std::string& state) {
  if (ends_with(state, "_rad")) return {state.substr(0, state.size() - 4) + " [deg]", kRadToDeg};
  if (ends_with(state, "_mps")) return {state.substr(0, state.size() - 4) + " [m/s]", 1.0};
  if (ends_with(state, "_m")) return {state.substr(0, state.size() - 2) + " [m]", 1.0};
  return {state, 1.0};
}

struct Line {
  std::string source;
  std::string label;
  Rgb colour;
  std::vector<StatePoint> pts;  // finite value and stamp, sorted; sigma finite and >= 0 or NaN
  bool truth = false;
};

struct Panel {
  std::string state;
  Unit unit;
  std::vector<Line> lines;  // estimators, then the truth
  double lo = 0.0, hi = 1.0, step = 1.0;
  cv::Rect rect;
  double y(double v) const { return rect.y - 0.5 + (hi - v) / (hi - lo) * rect.height; }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Finite points sorted by stamp; counts what it drops.
std::vector<StatePoint> clean(const std::vector<StatePoint>& in, std::size_t& dropped) {
  std::vector<StatePoint> out;
  for (const auto& p : in) {
    if (!std::isfinite(p.value) || std::fabs(p.value) > 1e12) {
      ++dropped;
      continue;
    }
    StatePoint q = p;
    if (!std::isfinite(q.sigma) || q.sigma < 0.0) q.sigma = kNaN;
    out.push_back(q);
  }
  std::stable_sort(out.begin(), out.end(), [](const StatePoint& a, const StatePoint& b) { return a.stamp_ns < b.stamp_ns; });
  return out;
}

void scale_panel(Panel& p) {
  std::vector<double> v;
  for (const auto& l : p.lines) {
    for (const auto& pt : l.pts) {
      v.push_back(pt.value * p.unit.factor);
      if (std::isfinite(pt.sigma)) {
        v.push_back((pt.value + 3.0 * pt.sigma) * p.unit.factor);
        v.push_back((pt.value - 3.0 * pt.sigma) * p.unit.factor);
      }
    }
  }
  double lo = quantile(v, 0.01), hi = quantile(v, 0.99);
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = hi = 0.0;
  const double pad = hi > lo ? 0.08 * (hi - lo) : std::max(1e-6, 0.05 * std::fabs(hi));
  p.lo = lo - pad;
  p.hi = hi + pad;
}

}  // namespace

std::optional<Plot> draw_states(const CleanScene& scene, const CleanVehicle& v, const Options& opt,
                                std::vector<std::string>& warnings, std::vector<std::string>& notes) {
  // Panels in the order the states first appear; estimators in the vehicle's drawing order.
  std::vector<Panel> panels;
  auto panel_of = [&](const std::string& state) -> Panel& {
    for (auto& p : panels)
      if (p.state == state) return p;
    panels.push_back({state, unit_of(state), {}, 0.0, 1.0, 1.0, {}});
    return panels.back();
  };
  std::size_t dropped = 0, fallback = 0;
  for (const auto& s : v.states) {
    std::vector<StatePoint> pts = clean(s.pts, dropped);
    if (pts.empty() || s.state.empty()) continue;
    std::string label = series_label(s.source);
    Rgb colour = series_colour(s.source, fallback++);
    for (const auto& e : v.estimates)
      if (e.name == s.source) {
        label = e.label;
        colour = e.colour;
      }
    panel_of(s.state).lines.push_back({s.source, label, colour, std::move(pts), false});
  }
  if (panels.empty()) {
    notes.push_back(v.name + ": no estimator carries extra states" +
                    std::string(v.states.empty() ? "" : " with a finite value") + "; no states.png");
    if (dropped > 0) warnings.push_back(v.name + ": " + std::to_string(dropped) + " non-finite extra state values skipped");
    return std::nullopt;
  }
  for (const auto& t : v.state_truths) {
    for (auto& p : panels) {
      if (p.state != t.state) continue;
      std::vector<StatePoint> pts = clean(t.pts, dropped);
      for (auto& pt : pts) pt.sigma = kNaN;
      if (!pts.empty()) p.lines.push_back({"truth", "truth", kBlack, std::move(pts), true});
    }
  }
  if (dropped > 0) warnings.push_back(v.name + ": " + std::to_string(dropped) + " non-finite extra state values skipped");

  Plot out;
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  out.img = cv::Mat(size, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat& img = out.img;

  std::int64_t t_lo = std::numeric_limits<std::int64_t>::max(), t_hi = std::numeric_limits<std::int64_t>::min();
  for (const auto& p : panels)
    for (const auto& l : p.lines) {
      if (l.truth) continue;  // the axis is the estimates'
      t_lo = std::min(t_lo, l.pts.front().stamp_ns);
      t_hi = std::max(t_hi, l.pts.back().stamp_ns);
    }
  double ts_lo = seconds(t_lo), ts_hi = seconds(t_hi);
  if (!(ts_hi > ts_lo)) {
    ts_lo -= 30.0;
    ts_hi += 30.0;
  }
  const bool mission_clock = t_lo >= 0 && ts_hi <= 30.0 * 86400.0;
  if (mission_clock && ts_lo < 0.05 * (ts_hi - ts_lo)) ts_lo = 0.0;
  const double origin = mission_clock ? 0.0 : ts_lo;
  const double span = ts_hi - ts_lo;
  const double unit = span <= 600.0 ? 1.0 : span <= 3.0 * 3600.0 ? 60.0 : 3600.0;
  const char* unit_name = unit == 1.0 ? "s" : unit == 60.0 ? "min" : "h";
  const std::string time_label =
      std::string(mission_clock ? "mission time [" : "time since first sample [") + unit_name + "]";

  out.info.title = scene.mission + " " + v.name + " \xe2\x80\x94 extra states, estimate +/-3 sigma and truth";
  double tf = st.title_font;
  while (tf > 0.35 && text_box(out.info.title, tf, st.title_px).width > size.width - 2 * st.pad) tf *= 0.94;
  const int title_y = st.pad + st.px(4);
  put_text(img, out.info.title, {size.width / 2, title_y}, tf, bgr(kBlack), st.title_px, Align::centre);
  const int title_bottom = title_y + text_box(out.info.title, tf, st.title_px).height;

  std::vector<LegendItem> items;
  std::map<std::string, bool> listed;
  bool any_truth = false;
  for (const auto& p : panels)
    for (const auto& l : p.lines) {
      if (l.truth) {
        any_truth = true;
      } else if (!listed[l.source]) {
        listed[l.source] = true;
        items.push_back({l.label, l.colour, Glyph::line, st.line_px});
      }
    }
  if (any_truth) items.push_back({"truth", kBlack, Glyph::line, st.line_px});
  items.push_back({"+/-3 sigma of own covariance", kMuted, Glyph::dashed, st.line_px});
  const cv::Size lsz = legend_size(items, st, true);
  const cv::Rect legend_box(std::max(0, (size.width - lsz.width) / 2), title_bottom + st.px(14),
                            std::min(lsz.width, size.width), lsz.height);
  draw_legend(img, legend_box, items, st, true);
  out.info.legend = to_pixel_rect(legend_box);
  out.info.legend_entries = legend_entries(items);

  for (auto& p : panels) scale_panel(p);
  const TextBox tick_tb = text_box("0", st.tick_font, st.text_px);
  const TextBox label_tb = text_box("state", st.label_font, st.text_px);
  const int tick_len = st.px(7);
  const int top = legend_box.y + legend_box.height + st.px(22);
  const int bottom = tick_len + st.px(6) + tick_tb.height + st.px(12) + label_tb.height + st.pad;
  const int gap = st.px(22);
  const int n = static_cast<int>(panels.size());
  const int panel_h = std::max(20, (size.height - top - bottom - (n - 1) * gap) / n);
  int ylab_w = 0;
  for (auto& p : panels) {
    // About one labelled tick per 55 px (at 1600 x 1200), at least two per panel.
    p.step = nice_step((p.hi - p.lo) / std::max(2, panel_h / st.px(55)));
    for (double val : ticks(p.lo, p.hi, p.step))
      ylab_w = std::max(ylab_w, text_box(tick_label(val, p.step), st.tick_font, st.text_px).width);
  }
  const int left = st.pad + label_tb.height + st.px(14) + ylab_w + st.px(8) + tick_len;
  const int width = std::max(40, size.width - left - 2 * st.pad);
  for (int i = 0; i < n; ++i) panels[static_cast<std::size_t>(i)].rect = cv::Rect(left, top + i * (panel_h + gap), width, panel_h);
  auto x_of = [&](double t_s) { return left - 0.5 + (t_s - ts_lo) / (ts_hi - ts_lo) * width; };
  const double t_step = nice_step(st.px(110) / (width / (span / unit)));
  const std::vector<double> tt = ticks((ts_lo - origin) / unit, (ts_hi - origin) / unit, t_step);

  for (auto& p : panels) {
    const cv::Rect& r = p.rect;
    for (double tv : tt) {
      const int x = static_cast<int>(std::lround(x_of(tv * unit + origin)));
      cv::line(img, {x, r.y}, {x, r.y + r.height - 1}, bgr(kGrid), 1, cv::LINE_8);
    }
    const std::vector<double> vt = ticks(p.lo, p.hi, p.step);
    for (double val : vt) {
      const int y = static_cast<int>(std::lround(p.y(val)));
      cv::line(img, {r.x, y}, {r.x + r.width - 1, y}, bgr(kGrid), 1, cv::LINE_8);
    }
    PanelInfo info;
    info.quantity = p.state;
    info.rect = to_pixel_rect(r);
    info.value_min_m = p.lo;
    info.value_max_m = p.hi;
    // Bands, then the values, the truth last (on top).
    for (const auto& l : p.lines) {
      if (l.truth) continue;
      for (int sign : {1, -1}) {
        std::vector<cv::Point2d> pts;
        for (const auto& pt : l.pts) {
          if (!std::isfinite(pt.sigma)) {
            pts.emplace_back(kNaN, kNaN);
            continue;
          }
          pts.emplace_back(x_of(seconds(pt.stamp_ns)), p.y((pt.value + sign * 3.0 * pt.sigma) * p.unit.factor));
        }
        draw_dashed(img, r, decimate_columns(pts), bgr(l.colour), std::max(1, st.line_px - 1), st.px(10), st.px(7));
      }
    }
    bool clipped_any = false;
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& l : p.lines) {
        if (l.truth != (pass == 1)) continue;
        std::vector<cv::Point2d> pts;
        bool clipped = false;
        for (const auto& pt : l.pts) {
          const double val = pt.value * p.unit.factor;
          clipped = clipped || val < p.lo || val > p.hi;
          pts.emplace_back(x_of(seconds(pt.stamp_ns)), p.y(val));
        }
        draw_polyline(img, r, decimate_columns(pts), bgr(l.colour), st.line_px);
        if (clipped) {
          info.clipped.push_back(l.label);
          clipped_any = true;
        }
      }
    }
    cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
    for (double val : vt) {
      const int y = static_cast<int>(std::lround(p.y(val)));
      cv::line(img, {r.x - tick_len, y}, {r.x - 1, y}, bgr(kAxis), 1, cv::LINE_8);
      put_text(img, tick_label(val, p.step), {r.x - tick_len - st.px(8), y - tick_tb.height / 2}, st.tick_font,
               bgr(kBlack), st.text_px, Align::right);
    }
    put_text_halo(img, p.unit.label + (clipped_any ? "  (partly off scale)" : ""), {r.x + st.px(10), r.y + st.px(8)},
                  st.small_font, bgr(kBlack), st.text_px);
    out.info.panels.push_back(info);
  }
  const cv::Rect& last = panels.back().rect;
  for (double tv : tt) {
    const int x = static_cast<int>(std::lround(x_of(tv * unit + origin)));
    const int y = last.y + last.height;
    cv::line(img, {x, y}, {x, y + tick_len}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(tv, t_step), {x, y + tick_len + st.px(6)}, st.tick_font, bgr(kBlack), st.text_px,
             Align::centre);
  }
  put_text(img, time_label, {last.x + last.width / 2, last.y + last.height + tick_len + st.px(18) + tick_tb.height},
           st.label_font, bgr(kBlack), st.text_px, Align::centre);

  out.info.kind = ImageKind::states;
  out.info.vehicle = v.name;
  out.info.relative_path = std::filesystem::path(v.folder) / "states.png";
  out.info.width_px = size.width;
  out.info.height_px = size.height;
  out.info.time_min_s = ts_lo;
  out.info.time_max_s = ts_hi;
  return out;
}

}  // namespace sbnav::render::detail
