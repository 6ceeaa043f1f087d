/// @file
/// The images of a study: median with its confidence interval against a grid key, a heat map
/// over two keys, the CDF of final errors. Same canvas, fonts, colours and scale rule as
/// errors.png: a series more than 8 times larger than the smallest one (DR beside the
/// filters) is left out of the value range, drawn clipped and named in an "off scale" note.

#include "sbnav/render/study.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"

namespace sbnav::render {
namespace {

using namespace detail;
namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kExcludeFactor = 8.0;

void check_size(const Options& opt) {
  if (opt.width_px < 320 || opt.width_px > 8000 || opt.height_px < 240 || opt.height_px > 8000)
    throw RenderError("image size " + std::to_string(opt.width_px) + "x" + std::to_string(opt.height_px) +
                      " out of range (width 320..8000, height 240..8000 pixels)");
}

void save(const cv::Mat& img, const fs::path& file) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", img, bytes, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw RenderError("cannot encode " + file.string() + " as PNG");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw RenderError("cannot write " + file.string() + ": " + std::strerror(errno));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw RenderError("cannot write " + file.string() + ": " + std::strerror(errno));
}

/// Title (shrunk to fit) and subtitle, centred; returns the y under them.
int draw_heading(cv::Mat& img, const Style& st, const std::string& title, const std::string& subtitle) {
  double tf = st.title_font;
  while (tf > 0.35 && text_box(title, tf, st.title_px).width > img.cols - 2 * st.pad) tf *= 0.94;
  int y = st.pad + st.px(4);
  put_text(img, title, {img.cols / 2, y}, tf, bgr(kBlack), st.title_px, Align::centre);
  y += text_box(title, tf, st.title_px).height;
  if (!subtitle.empty()) {
    double sf = st.small_font;
    while (sf > 0.3 && text_box(subtitle, sf, st.text_px).width > img.cols - 2 * st.pad) sf *= 0.94;
    y += st.px(10);
    put_text(img, subtitle, {img.cols / 2, y}, sf, bgr(kMuted), st.text_px, Align::centre);
    y += text_box(subtitle, sf, st.text_px).height;
  }
  return y;
}

/// A value axis from 0 with nice ticks for `px` pixels.
struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
  double at(double v, int from_px, int len_px) const { return from_px - 0.5 + (v - lo) / (hi - lo) * len_px; }
};

Axis value_axis(double largest, int len_px, const Style& st) {
  Axis a;
  a.hi = largest > 0.0 && std::isfinite(largest) ? 1.1 * largest : 1.0;
  a.step = nice_step(st.px(60) / (len_px / a.hi));
  a.hi = std::ceil(a.hi / a.step - 1e-9) * a.step;
  return a;
}

/// The frame of a plot area with horizontal grid lines, value ticks and a vertical label.
void draw_value_axis(cv::Mat& img, const cv::Rect& r, const Axis& a, const std::string& label, const Style& st) {
  const int tick_len = st.px(7);
  const TextBox tb = text_box("0", st.tick_font, st.text_px);
  int lab_w = 0;
  for (double v : ticks(a.lo, a.hi, a.step)) {
    const int y = static_cast<int>(std::lround(a.at(a.hi - v + a.lo, r.y, r.height)));
    cv::line(img, {r.x, y}, {r.x + r.width - 1, y}, bgr(kGrid), 1, cv::LINE_8);
    cv::line(img, {r.x - tick_len, y}, {r.x - 1, y}, bgr(kAxis), 1, cv::LINE_8);
    const cv::Rect b = put_text(img, tick_label(v, a.step), {r.x - tick_len - st.px(8), y - tb.height / 2},
                                st.tick_font, bgr(kBlack), st.text_px, Align::right);
    lab_w = std::max(lab_w, b.width);
  }
  const TextBox lb = text_box(label, st.label_font, st.text_px);
  put_text_vertical(img, label, {r.x - tick_len - st.px(8) - lab_w - st.px(14) - lb.height / 2, r.y + r.height / 2},
                    st.label_font, bgr(kBlack), st.text_px);
}

int value_labels_width(const Axis& a, const Style& st) {
  int w = 0;
  for (double v : ticks(a.lo, a.hi, a.step)) w = std::max(w, text_box(tick_label(v, a.step), st.tick_font, st.text_px).width);
  return w;
}

/// Where each grid value sits: by its number when every value is one, else evenly.
std::vector<double> x_positions(const std::vector<std::string>& values) {
  std::vector<double> x;
  for (const auto& v : values) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !std::isfinite(d)) {
      x.clear();
      break;
    }
    x.push_back(d);
  }
  if (x.size() == values.size()) {
    std::vector<double> s = x;
    std::sort(s.begin(), s.end());
    if (std::adjacent_find(s.begin(), s.end()) == s.end()) return x;
  }
  x.resize(values.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  return x;
}

/// The largest finite value of each series, which of them set the range, and the range.
struct Scale {
  double range = 0.0;
  std::vector<bool> off;
  std::vector<double> peak;
};
Scale scale_of(const std::vector<std::vector<double>>& series) {
  Scale s;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& v : series) {
    double m = 0.0;
    for (double x : v)
      if (std::isfinite(x)) m = std::max(m, x);
    s.peak.push_back(m);
    best = std::min(best, m);
  }
  const double limit = kExcludeFactor * std::max(best, 1e-3);
  for (double p : s.peak) {
    s.off.push_back(p > limit);
    if (p <= limit) s.range = std::max(s.range, p);
  }
  return s;
}

std::string cell_text(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, std::fabs(v) < 10.0 ? "%.2f" : std::fabs(v) < 100.0 ? "%.1f" : "%.0f", v);
  return b;
}

/// Viridis, from OpenCV's colour map, at t in [0, 1].
cv::Vec3b viridis(double t) {
  static const cv::Mat lut = [] {
    cv::Mat g(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) g.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::Mat c;
    cv::applyColorMap(g, c, cv::COLORMAP_VIRIDIS);
    return c;
  }();
  const int i = std::clamp(static_cast<int>(std::lround(t * 255.0)), 0, 255);
  return lut.at<cv::Vec3b>(0, i);
}

void off_scale_notes(cv::Mat& img, const cv::Rect& r, const std::vector<std::string>& notes,
                     const std::vector<Rgb>& colours, const Style& st) {
  int y = r.y + st.px(8);
  for (std::size_t i = 0; i < notes.size(); ++i) {
    const cv::Rect t = put_text_halo(img, notes[i], {r.x + r.width - st.px(10), y}, st.small_font, bgr(colours[i]),
                                     st.text_px, Align::right);
    y += t.height + st.px(6);
  }
}

/// The x axis of grid values: a tick and the value as written under each.
void draw_grid_x_axis(cv::Mat& img, const cv::Rect& r, const std::vector<double>& px,
                      const std::vector<std::string>& values, const std::string& label, const Style& st) {
  const int tick_len = st.px(7);
  const TextBox tb = text_box("0", st.tick_font, st.text_px);
  for (std::size_t i = 0; i < px.size(); ++i) {
    const int x = static_cast<int>(std::lround(px[i]));
    cv::line(img, {x, r.y}, {x, r.y + r.height - 1}, bgr(kGrid), 1, cv::LINE_8);
    cv::line(img, {x, r.y + r.height}, {x, r.y + r.height + tick_len}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, values[i], {x, r.y + r.height + tick_len + st.px(6)}, st.tick_font, bgr(kBlack), st.text_px,
             Align::centre);
  }
  put_text(img, label, {r.x + r.width / 2, r.y + r.height + tick_len + st.px(18) + tb.height}, st.label_font,
           bgr(kBlack), st.text_px, Align::centre);
}

}  // namespace

void write_median_plot(const MedianPlot& p, const Options& opt, const fs::path& file) {
  check_size(opt);
  const std::size_t n = p.x_values.size();
  if (n == 0 || p.lines.empty()) throw RenderError("median plot: no grid values or no estimators to draw");
  for (const auto& l : p.lines)
    if (l.median_m.size() != n || l.ci_lo_m.size() != n || l.ci_hi_m.size() != n)
      throw RenderError("median plot: " + l.estimator + " has not one value per grid value");
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  int y = draw_heading(img, st, p.title, p.subtitle);
  std::vector<LegendItem> items;
  for (std::size_t i = 0; i < p.lines.size(); ++i)
    items.push_back({series_label(p.lines[i].estimator), series_colour(p.lines[i].estimator, i), Glyph::line, st.line_px});
  items.push_back({"95 % CI of the median (order statistics)", kMuted, Glyph::thin_line, st.thin_px});
  const cv::Size lsz = legend_size(items, st, true);
  const cv::Rect legend_box(std::max(0, (size.width - lsz.width) / 2), y + st.px(14), std::min(lsz.width, size.width),
                            lsz.height);
  draw_legend(img, legend_box, items, st, true);

  // Which lines set the range is decided on their medians; their intervals widen it up to 3
  // times the largest median shown, beyond that a bar is clipped (and noted).
  std::vector<std::vector<double>> medians;
  for (const auto& l : p.lines) medians.push_back(l.median_m);
  Scale sc = scale_of(medians);
  const double median_range = sc.range;
  std::vector<double> ci_peak(p.lines.size(), 0.0);
  for (std::size_t k = 0; k < p.lines.size(); ++k) {
    for (double v : p.lines[k].ci_hi_m)
      if (std::isfinite(v)) ci_peak[k] = std::max(ci_peak[k], v);
    if (!sc.off[k]) sc.range = std::max(sc.range, std::min(ci_peak[k], 3.0 * median_range));
  }
  const TextBox tb = text_box("0", st.tick_font, st.text_px);
  const TextBox lb = text_box("Hg", st.label_font, st.text_px);
  const int top = legend_box.y + legend_box.height + st.px(22);
  const int bottom = st.px(7) + st.px(6) + tb.height + st.px(12) + lb.height + st.pad;
  const int height = std::max(40, size.height - top - bottom);
  const Axis ya = value_axis(sc.range, height, st);
  const int left = st.pad + lb.height + st.px(14) + value_labels_width(ya, st) + st.px(8) + st.px(7);
  const cv::Rect r(left, top, std::max(40, size.width - left - 3 * st.pad), height);
  draw_value_axis(img, r, ya, p.y_label, st);

  const std::vector<double> xv = x_positions(p.x_values);
  const auto [xmin_it, xmax_it] = std::minmax_element(xv.begin(), xv.end());
  double x0 = *xmin_it, x1 = *xmax_it;
  const double pad = x1 > x0 ? 0.06 * (x1 - x0) : 0.5;
  x0 -= pad;
  x1 += pad;
  std::vector<double> px;
  for (double x : xv) px.push_back(r.x - 0.5 + (x - x0) / (x1 - x0) * r.width);
  draw_grid_x_axis(img, r, px, p.x_values, p.x_key, st);
  auto y_of = [&](double v) { return r.y - 0.5 + (ya.hi - v) / (ya.hi - ya.lo) * r.height; };
  // Intervals as bars with caps, each estimator shifted a little so that they do not hide each other.
  const double dodge = st.px(8);
  std::vector<std::string> notes;
  std::vector<Rgb> note_colours;
  for (std::size_t k = 0; k < p.lines.size(); ++k) {
    const auto& l = p.lines[k];
    const cv::Scalar col = bgr(series_colour(l.estimator, k));
    const double shift = (static_cast<double>(k) - 0.5 * static_cast<double>(p.lines.size() - 1)) * dodge;
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = px[i] + shift;
      if (std::isfinite(l.ci_lo_m[i]) && std::isfinite(l.ci_hi_m[i])) {
        draw_polyline(img, r, {{x, y_of(l.ci_lo_m[i])}, {x, y_of(l.ci_hi_m[i])}}, col, st.thin_px);
        for (double v : {l.ci_lo_m[i], l.ci_hi_m[i]})
          draw_polyline(img, r, {{x - st.px(5), y_of(v)}, {x + st.px(5), y_of(v)}}, col, st.thin_px);
      }
      pts.emplace_back(std::isfinite(l.median_m[i]) ? x : kNaN, std::isfinite(l.median_m[i]) ? y_of(l.median_m[i]) : kNaN);
    }
    draw_polyline(img, r, pts, col, st.line_px);
    for (const auto& q : pts)
      if (std::isfinite(q.x)) draw_marker(img, r, q, Marker::circle_filled, st.px(6), col, st.thin_px);
    if (sc.off[k]) {
      notes.push_back(series_label(l.estimator) + " off scale (largest median " + format_metres(sc.peak[k]) + ")");
      note_colours.push_back(series_colour(l.estimator, k));
    } else if (ci_peak[k] > ya.hi) {
      notes.push_back(series_label(l.estimator) + " interval clipped (up to " + format_metres(ci_peak[k]) + ")");
      note_colours.push_back(series_colour(l.estimator, k));
    }
  }
  cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
  off_scale_notes(img, r, notes, note_colours, st);
  save(img, file);
}

void write_heat_map(const HeatMap& h, const Options& opt, const fs::path& file) {
  check_size(opt);
  const std::size_t nx = h.x_values.size(), ny = h.y_values.size();
  if (nx == 0 || ny == 0) throw RenderError("heat map: a key without values");
  if (h.cells_m.size() != nx * ny) throw RenderError("heat map: not one cell per pair of values");
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int head = draw_heading(img, st, h.title, h.subtitle);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : h.cells_m)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  const TextBox tb = text_box("0", st.tick_font, st.text_px);
  const TextBox lb = text_box("Hg", st.label_font, st.text_px);
  int ylab_w = 0;
  for (const auto& v : h.y_values) ylab_w = std::max(ylab_w, text_box(v, st.tick_font, st.text_px).width);
  const int bar_w = st.px(28);
  const int bar_labels = std::max(text_box(cell_text(lo), st.tick_font, st.text_px).width,
                                  text_box(cell_text(hi), st.tick_font, st.text_px).width);
  const int left = st.pad + lb.height + st.px(14) + ylab_w + st.px(15);
  const int right = st.pad + lb.height + st.px(14) + bar_labels + st.px(10) + bar_w + st.px(30);
  const int top = head + st.px(30);
  const int bottom = st.px(7) + st.px(6) + tb.height + st.px(12) + lb.height + st.pad;
  const cv::Rect r(left, top, std::max(40, size.width - left - right), std::max(40, size.height - top - bottom));
  const double cw = static_cast<double>(r.width) / static_cast<double>(nx);
  const double ch = static_cast<double>(r.height) / static_cast<double>(ny);
  double font = st.label_font;
  while (font > 0.3 && (text_box("00.00", font, st.text_px).width > 0.8 * cw || text_box("0", font, st.text_px).height > 0.5 * ch))
    font *= 0.9;
  for (std::size_t iy = 0; iy < ny; ++iy) {
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double v = h.cells_m[iy * nx + ix];
      // The first y value at the bottom, as on a value axis.
      const cv::Rect cell(static_cast<int>(std::lround(r.x + static_cast<double>(ix) * cw)),
                          static_cast<int>(std::lround(r.y + static_cast<double>(ny - 1 - iy) * ch)),
                          static_cast<int>(std::lround(cw)), static_cast<int>(std::lround(ch)));
      cv::Vec3b c(200, 200, 200);
      if (std::isfinite(v)) c = viridis(hi > lo ? (v - lo) / (hi - lo) : 0.5);
      cv::rectangle(img, on_image(img, cell), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
      cv::rectangle(img, on_image(img, cell), bgr(kWhite), 1, cv::LINE_8);
      const double luminance = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
      const std::string t = cell_text(v);
      put_text(img, t, {cell.x + cell.width / 2, cell.y + cell.height / 2 - text_box(t, font, st.text_px).height / 2},
               font, luminance < 128 ? bgr(kWhite) : bgr(kBlack), st.text_px, Align::centre);
    }
  }
  cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
  for (std::size_t ix = 0; ix < nx; ++ix) {
    const int x = static_cast<int>(std::lround(r.x + (static_cast<double>(ix) + 0.5) * cw));
    put_text(img, h.x_values[ix], {x, r.y + r.height + st.px(13)}, st.tick_font, bgr(kBlack), st.text_px, Align::centre);
  }
  put_text(img, h.x_key, {r.x + r.width / 2, r.y + r.height + st.px(31) + tb.height}, st.label_font, bgr(kBlack),
           st.text_px, Align::centre);
  for (std::size_t iy = 0; iy < ny; ++iy) {
    const int yc = static_cast<int>(std::lround(r.y + (static_cast<double>(ny - 1 - iy) + 0.5) * ch));
    put_text(img, h.y_values[iy], {r.x - st.px(10), yc - tb.height / 2}, st.tick_font, bgr(kBlack), st.text_px,
             Align::right);
  }
  put_text_vertical(img, h.y_key, {r.x - st.px(10) - ylab_w - st.px(14) - lb.height / 2, r.y + r.height / 2},
                    st.label_font, bgr(kBlack), st.text_px);
  // Colour bar: low at the bottom.
  const cv::Rect bar(r.x + r.width + st.px(30), r.y, bar_w, r.height);
  for (int i = 0; i < bar.height; ++i) {
    const cv::Vec3b c = viridis(1.0 - static_cast<double>(i) / std::max(1, bar.height - 1));
    cv::line(img, {bar.x, bar.y + i}, {bar.x + bar.width - 1, bar.y + i}, cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_8);
  }
  cv::rectangle(img, bar, bgr(kAxis), 1, cv::LINE_8);
  if (std::isfinite(lo)) {
    put_text(img, cell_text(hi), {bar.x + bar.width + st.px(8), bar.y}, st.tick_font, bgr(kBlack), st.text_px);
    put_text(img, cell_text(lo), {bar.x + bar.width + st.px(8), bar.y + bar.height - tb.height}, st.tick_font,
             bgr(kBlack), st.text_px);
  }
  put_text_vertical(img, h.value_label,
                    {bar.x + bar.width + st.px(8) + bar_labels + st.px(14) + lb.height / 2, bar.y + bar.height / 2},
                    st.label_font, bgr(kBlack), st.text_px);
  save(img, file);
}

void write_cdf_plot(const CdfPlot& c, const Options& opt, const fs::path& file) {
  check_size(opt);
  std::vector<std::vector<double>> sorted;
  for (const auto& k : c.curves) {
    std::vector<double> v;
    for (double x : k.values_m)
      if (std::isfinite(x)) v.push_back(x);
    std::sort(v.begin(), v.end());
    sorted.push_back(v);
  }
  bool any = false;
  for (const auto& v : sorted) any = any || !v.empty();
  if (!any) throw RenderError("CDF plot: no finite values to draw");
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int y = draw_heading(img, st, c.title, c.subtitle);
  std::vector<LegendItem> items;
  for (std::size_t i = 0; i < c.curves.size(); ++i)
    items.push_back({series_label(c.curves[i].estimator) + " (" + std::to_string(sorted[i].size()) + " runs)",
                     series_colour(c.curves[i].estimator, i), Glyph::line, st.line_px});
  const cv::Size lsz = legend_size(items, st, true);
  const cv::Rect legend_box(std::max(0, (size.width - lsz.width) / 2), y + st.px(14), std::min(lsz.width, size.width),
                            lsz.height);
  draw_legend(img, legend_box, items, st, true);
  const Scale sc = scale_of(sorted);
  const TextBox tb = text_box("0", st.tick_font, st.text_px);
  const TextBox lb = text_box("Hg", st.label_font, st.text_px);
  const int top = legend_box.y + legend_box.height + st.px(22);
  const int bottom = st.px(7) + st.px(6) + tb.height + st.px(12) + lb.height + st.pad;
  Axis ya;
  ya.hi = 1.0;
  ya.step = 0.2;
  const int left = st.pad + lb.height + st.px(14) + value_labels_width(ya, st) + st.px(8) + st.px(7);
  const cv::Rect r(left, top, std::max(40, size.width - left - 3 * st.pad), std::max(40, size.height - top - bottom));
  draw_value_axis(img, r, ya, "fraction of runs", st);
  const Axis xa = value_axis(sc.range, r.width, st);
  const std::vector<double> xt = ticks(xa.lo, xa.hi, xa.step);
  std::vector<double> px;
  std::vector<std::string> labels;
  for (double v : xt) {
    px.push_back(xa.at(v, r.x, r.width));
    labels.push_back(tick_label(v, xa.step));
  }
  draw_grid_x_axis(img, r, px, labels, c.x_label, st);
  auto y_of = [&](double f) { return r.y - 0.5 + (1.0 - f) * r.height; };
  std::vector<std::string> notes;
  std::vector<Rgb> note_colours;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const auto& v = sorted[k];
    if (v.empty()) continue;
    const Rgb col = series_colour(c.curves[k].estimator, k);
    if (sc.off[k]) {
      // Entirely right of the range: it would be a line along the bottom edge; a note instead.
      notes.push_back(series_label(c.curves[k].estimator) + " off scale (" + format_metres(v.front()) + " to " +
                      format_metres(v.back()) + ")");
      note_colours.push_back(col);
      continue;
    }
    const double n = static_cast<double>(v.size());
    std::vector<cv::Point2d> pts{{xa.at(0.0, r.x, r.width), y_of(0.0)}};
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double x = xa.at(v[i], r.x, r.width);
      pts.emplace_back(x, y_of(static_cast<double>(i) / n));
      pts.emplace_back(x, y_of(static_cast<double>(i + 1) / n));
    }
    pts.emplace_back(r.x + r.width + 10.0, y_of(1.0));
    draw_polyline(img, r, pts, bgr(col), st.line_px);
  }
  cv::rectangle(img, r, bgr(kAxis), 1, cv::LINE_8);
  off_scale_notes(img, {r.x, r.y + r.height / 2, r.width, r.height / 2}, notes, note_colours, st);
  save(img, file);
}

}  // namespace sbnav::render
