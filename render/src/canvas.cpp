#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace sbnav::render::detail {
namespace {

constexpr char kDash = '\x01';  // stands for an em dash inside printable text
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

cv::Scalar bgr(Rgb c) { return {double(c.b), double(c.g), double(c.r)}; }

PixelRect to_pixel_rect(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

Style::Style(cv::Size size) {
  scale = std::min(size.width / 1600.0, size.height / 1200.0);
  const double fs = std::clamp(scale, 0.6, 4.0);
  line_px = std::max(1, static_cast<int>(std::lround(2.0 * scale)));
  thin_px = std::max(1, static_cast<int>(std::lround(scale)));
  tick_font = 0.6 * fs;
  label_font = 0.7 * fs;
  title_font = 0.9 * fs;
  small_font = 0.52 * fs;
  text_px = fs >= 1.6 ? 2 : 1;
  title_px = fs >= 0.85 ? 2 : 1;
  pad = px(12);
}

int Style::px(double at_1600) const {
  return std::max(1, static_cast<int>(std::lround(at_1600 * std::max(scale, 0.5))));
}

std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out += (c >= 0x20 && c != 0x7f) ? static_cast<char>(c) : ' ';
      ++i;
      continue;
    }
    std::size_t len = (c >= 0xf0) ? 4 : (c >= 0xe0) ? 3 : (c >= 0xc0) ? 2 : 1;
    len = std::min(len, s.size() - i);
    const std::string cp = s.substr(i, len);
    if (cp == "\xe2\x80\x94" || cp == "\xe2\x80\x93") {
      out += kDash;  // em or en dash
    } else if (cp == "\xe2\x88\x92") {
      out += '-';  // minus sign
    } else {
      out += '?';
    }
    i += len;
  }
  return out;
}

namespace {
// Pieces of a printable line split at dashes; a dash is an empty piece flagged true.
struct Piece {
  std::string text;
  bool dash = false;
};
std::vector<Piece> pieces(const std::string& s) {
  std::vector<Piece> out;
  std::string cur;
  for (char c : s) {
    if (c == kDash) {
      if (!cur.empty()) out.push_back({cur, false});
      cur.clear();
      out.push_back({"", true});
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back({cur, false});
  return out;
}
int dash_width(double font, int stroke) {
  int base = 0;
  return cv::getTextSize("M", kFont, font, stroke, &base).width;
}
}  // namespace

TextBox text_box(const std::string& text, double font, int stroke) {
  int base = 0;
  const cv::Size ref = cv::getTextSize("Hg", kFont, font, stroke, &base);
  TextBox box;
  box.ascent = ref.height;
  box.height = ref.height + base;
  for (const Piece& p : pieces(printable(text))) {
    if (p.dash) {
      box.width += dash_width(font, stroke);
    } else {
      int b = 0;
      box.width += cv::getTextSize(p.text, kFont, font, stroke, &b).width;
    }
  }
  return box;
}

cv::Rect put_text(cv::Mat& img, const std::string& text, cv::Point anchor, double font,
                  const cv::Scalar& colour, int stroke, Align align) {
  const TextBox box = text_box(text, font, stroke);
  int x = anchor.x;
  if (align == Align::centre) x -= box.width / 2;
  if (align == Align::right) x -= box.width;
  const int baseline = anchor.y + box.ascent;
  int cx = x;
  for (const Piece& p : pieces(printable(text))) {
    if (p.dash) {
      const int w = dash_width(font, stroke);
      const int y = baseline - static_cast<int>(std::lround(box.ascent * 0.38));
      cv::line(img, {cx + w / 8, y}, {cx + w - w / 8, y}, colour, std::max(1, stroke), cv::LINE_AA);
      cx += w;
    } else {
      cv::putText(img, p.text, {cx, baseline}, kFont, font, colour, stroke, cv::LINE_AA);
      int b = 0;
      cx += cv::getTextSize(p.text, kFont, font, stroke, &b).width;
    }
  }
  return {x, anchor.y, box.width, box.height};
}

cv::Rect put_text_halo(cv::Mat& img, const std::string& text, cv::Point anchor, double font,
                       const cv::Scalar& colour, int stroke, Align align) {
  put_text(img, text, anchor, font, bgr(kWhite), stroke + 4, align);
  return put_text(img, text, anchor, font, colour, stroke, align);
}

void put_text_vertical(cv::Mat& img, const std::string& text, cv::Point centre, double font,
                       const cv::Scalar& colour, int stroke) {
  const TextBox box = text_box(text, font, stroke);
  const int m = 2;
  cv::Mat tile(box.height + 2 * m, box.width + 2 * m, CV_8UC1, cv::Scalar(0));
  // Draw as coverage (255 = ink) so that the rotated tile can be blended as alpha.
  put_text(tile, text, {m, m}, font, cv::Scalar(255), stroke, Align::left);
  cv::Mat rot;
  cv::rotate(tile, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect dst(centre.x - rot.cols / 2, centre.y - rot.rows / 2, rot.cols, rot.rows);
  const cv::Rect fit = dst & cv::Rect(0, 0, img.cols, img.rows);
  for (int r = fit.y; r < fit.y + fit.height; ++r) {
    for (int c = fit.x; c < fit.x + fit.width; ++c) {
      const double a = rot.at<std::uint8_t>(r - dst.y, c - dst.x) / 255.0;
      if (a <= 0.0) continue;
      auto& px = img.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        px[k] = cv::saturate_cast<std::uint8_t>(px[k] * (1.0 - a) + colour[k] * a);
      }
    }
  }
}

cv::Rect on_image(const cv::Mat& img, const cv::Rect& r) {
  return r & cv::Rect(0, 0, img.cols, img.rows);
}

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

double nice_step(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double e = std::floor(std::log10(raw));
  const double base = std::pow(10.0, e);
  const double f = raw / base;
  for (double m : {1.0, 2.0, 5.0}) {
    if (f <= m * (1.0 + 1e-9)) return m * base;
  }
  return 10.0 * base;
}

double nice_floor(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double e = std::floor(std::log10(raw));
  const double base = std::pow(10.0, e);
  const double f = raw / base;
  for (double m : {5.0, 2.0, 1.0}) {
    if (f >= m * (1.0 - 1e-9)) return m * base;
  }
  return base;
}

std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> out;
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi) || hi < lo) return out;
  const double k0 = std::ceil(lo / step - 1e-9);
  const double k1 = std::floor(hi / step + 1e-9);
  if (k1 - k0 > 1000.0) return out;
  for (double k = k0; k <= k1; k += 1.0) out.push_back(k * step);
  return out;
}

std::string tick_label(double v, double step) {
  int decimals = 0;
  if (step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  decimals = std::clamp(decimals, 0, 9);
  if (std::fabs(v) < step * 1e-6) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

std::string format_metres(double v_m) {
  if (!std::isfinite(v_m)) return "n/a";
  char buf[64];
  const double a = std::fabs(v_m);
  if (a < 1.0) {
    std::snprintf(buf, sizeof buf, "%.2f m", v_m);
  } else if (a < 10000.0) {
    std::snprintf(buf, sizeof buf, "%.1f m", v_m);
  } else {
    std::snprintf(buf, sizeof buf, "%.2f km", v_m / 1000.0);
  }
  return buf;
}

namespace {
struct LegendMetrics {
  int glyph_w;
  int gap;
  int row_h;
  int pad;
  int item_gap;
};
LegendMetrics metrics(const Style& st) {
  const TextBox tb = text_box("Hg", st.label_font, st.text_px);
  return {st.px(44), st.px(10), std::max(tb.height, st.px(18)) + st.px(9), st.px(12), st.px(26)};
}
}  // namespace

cv::Size legend_size(const std::vector<LegendItem>& items, const Style& st, bool horizontal) {
  const LegendMetrics m = metrics(st);
  if (items.empty()) return {0, 0};
  if (horizontal) {
    int w = 2 * m.pad;
    for (std::size_t i = 0; i < items.size(); ++i) {
      w += m.glyph_w + m.gap + text_box(items[i].label, st.label_font, st.text_px).width;
      if (i + 1 < items.size()) w += m.item_gap;
    }
    return {w, 2 * m.pad + m.row_h - st.px(9)};
  }
  int label_w = 0;
  for (const auto& it : items) {
    label_w = std::max(label_w, text_box(it.label, st.label_font, st.text_px).width);
  }
  return {2 * m.pad + m.glyph_w + m.gap + label_w,
          2 * m.pad + static_cast<int>(items.size()) * m.row_h - st.px(9)};
}

void draw_legend(cv::Mat& img, const cv::Rect& box, const std::vector<LegendItem>& items,
                 const Style& st, bool horizontal) {
  if (items.empty()) return;
  const LegendMetrics m = metrics(st);
  cv::rectangle(img, box, bgr(kWhite), cv::FILLED);
  cv::rectangle(img, box, bgr(kAxis), 1, cv::LINE_8);
  const TextBox tb = text_box("Hg", st.label_font, st.text_px);
  int x = box.x + m.pad;
  int y = box.y + m.pad;
  for (const auto& it : items) {
    const int mid = y + tb.height / 2;
    const cv::Point2d a(x + st.px(3), mid);
    const cv::Point2d b(x + m.glyph_w - st.px(3), mid);
    const cv::Scalar col = bgr(it.colour);
    const cv::Rect all(0, 0, img.cols, img.rows);
    const double mr = st.px(6);
    switch (it.glyph) {
      case Glyph::line:
      case Glyph::thin_line:
        // Solid, not anti-aliased: exact colour pixels in the swatch.
        cv::line(img, {int(a.x), mid}, {int(b.x), mid}, col, std::max(1, it.thickness), cv::LINE_8);
        break;
      case Glyph::dashed:
        draw_dashed(img, all, {a, b}, col, std::max(1, it.thickness), st.px(9), st.px(6));
        break;
      case Glyph::marker_open:
        draw_marker(img, all, (a + b) / 2, Marker::circle_open, mr, col, st.line_px);
        break;
      case Glyph::marker_filled:
        draw_marker(img, all, (a + b) / 2, Marker::circle_filled, mr, col, 1);
        break;
      case Glyph::marker_diamond:
        draw_marker(img, all, (a + b) / 2, Marker::diamond_open, mr * 0.9, col, st.line_px);
        break;
      case Glyph::ellipse: {
        const double rx = (b.x - a.x) / 2.0;
        const double ry = tb.height * 0.45;
        std::vector<cv::Point2d> e;
        for (int i = 0; i < 48; ++i) {
          const double t = 2.0 * CV_PI * i / 48;
          e.emplace_back((a.x + b.x) / 2 + rx * std::cos(t), mid + ry * std::sin(t));
        }
        draw_polyline(img, all, e, col, std::max(1, it.thickness), true);
        break;
      }
    }
    const cv::Rect r =
        put_text(img, it.label, {x + m.glyph_w + m.gap, y}, st.label_font, bgr(kBlack), st.text_px);
    if (horizontal) {
      x = r.x + r.width + m.item_gap;
    } else {
      y += m.row_h;
    }
  }
}

std::vector<LegendEntry> legend_entries(const std::vector<LegendItem>& items) {
  std::vector<LegendEntry> out;
  for (const auto& it : items) out.push_back({it.label, it.colour});
  return out;
}

std::vector<std::uint8_t> to_bytes(const cv::Mat& img) {
  const cv::Mat c = img.isContinuous() ? img : img.clone();
  return std::vector<std::uint8_t>(c.data, c.data + c.total() * c.elemSize());
}

}  // namespace sbnav::render::detail
