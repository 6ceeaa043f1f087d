/// @file
/// Canvas basics: colours, sizes that scale with the image, text, and PNG bytes.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"

namespace sbnav::render::detail {
namespace {

constexpr char kDash = '\x01';  // stands for an em dash inside printable text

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

std::vector<std::uint8_t> to_bytes(const cv::Mat& img) {
  const cv::Mat c = img.isContinuous() ? img : img.clone();
  return std::vector<std::uint8_t>(c.data, c.data + c.total() * c.elemSize());
}

}  // namespace sbnav::render::detail
