/// @file
/// Legends: their size and drawing, and the entries reported in the image info.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"

namespace sbnav::render::detail {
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

}  // namespace sbnav::render::detail
