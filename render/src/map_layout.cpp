/// @file
/// The map's layout: one scale on both axes, the side column or not, the ticks, the title block.

#include <algorithm>
#include <cmath>

#include "map_parts.hpp"

namespace sbnav::render::detail {
namespace {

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

}  // namespace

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

int title_block(cv::Mat* img, int width, const std::string& title, const std::string& subtitle,
                const Style& st, double* title_font) {
  const int w = width;
  double tf = st.title_font;
  while (tf > 0.35 && text_box(title, tf, st.title_px).width > w - 2 * st.pad) tf *= 0.94;
  double sf = st.small_font;
  while (sf > 0.3 && text_box(subtitle, sf, st.text_px).width > w - 2 * st.pad) sf *= 0.94;
  if (title_font) *title_font = tf;
  const TextBox tb = text_box(title, tf, st.title_px);
  int y = st.pad + st.px(4);
  if (img) put_text(*img, title, {w / 2, y}, tf, bgr(kBlack), st.title_px, Align::centre);
  y += tb.height;
  if (!subtitle.empty()) {
    y += st.px(8);
    if (img) put_text(*img, subtitle, {w / 2, y}, sf, bgr(kMuted), st.text_px, Align::centre);
    y += text_box(subtitle, sf, st.text_px).height;
  }
  return y + st.px(18);
}

}  // namespace sbnav::render::detail
