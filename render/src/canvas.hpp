#pragma once
// Drawing primitives shared by the map and the error plots: sizes that scale with the image,
// text (Hershey fonts, ASCII; an em dash is drawn as a line), clipped anti-aliased polylines
// in double precision, dashes, markers, decimation for drawing and nice tick steps.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "sbnav/render/render.hpp"

namespace sbnav::render::detail {

cv::Scalar bgr(Rgb c);
PixelRect to_pixel_rect(const cv::Rect& r);

inline const Rgb kBlack{0, 0, 0};
inline const Rgb kGrid{228, 228, 228};
inline const Rgb kAxis{90, 90, 90};
inline const Rgb kMuted{110, 110, 110};
inline const Rgb kWhite{255, 255, 255};

/// Sizes for one image: everything is specified at 1600x1200 and scaled.
struct Style {
  explicit Style(cv::Size size);
  double scale = 1.0;
  int line_px = 2;  // tracks
  int thin_px = 1;  // beacons, ellipses, circles, grid
  double tick_font = 0.6;
  double label_font = 0.7;
  double title_font = 0.9;
  double small_font = 0.5;
  int text_px = 1;   // stroke of normal text
  int title_px = 2;  // stroke of the title
  int pad = 12;      // generic spacing
  int px(double at_1600) const;
};

inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// ASCII only (Hershey fonts), with U+2014 kept as a marker the text functions draw as a dash.
std::string printable(const std::string& s);

/// Size of a text line (ascent + descent in height) and its baseline offset from the top.
struct TextBox {
  int width = 0;
  int height = 0;
  int ascent = 0;
};
TextBox text_box(const std::string& text, double font, int stroke);

enum class Align { left, centre, right };
/// Draws `text` with the top of its box at `top_y`; returns the box.
cv::Rect put_text(cv::Mat& img, const std::string& text, cv::Point anchor, double font,
                  const cv::Scalar& colour, int stroke, Align align = Align::left);
/// Same, with a white halo so that it reads on top of tracks.
cv::Rect put_text_halo(cv::Mat& img, const std::string& text, cv::Point anchor, double font,
                       const cv::Scalar& colour, int stroke, Align align = Align::left);
/// Text turned 90 degrees counter-clockwise (reads bottom to top), centred on `centre`.
void put_text_vertical(cv::Mat& img, const std::string& text, cv::Point centre, double font,
                       const cv::Scalar& colour, int stroke);

/// `r` cut to the image (empty when it lies outside).
cv::Rect on_image(const cv::Mat& img, const cv::Rect& r);

/// Polyline in pixel coordinates (doubles), clipped to `clip` exactly (drawn through a view of
/// the clip rectangle), anti-aliased, sub-pixel. Non-finite points break the line.
void draw_polyline(cv::Mat& img, const cv::Rect& clip, const std::vector<cv::Point2d>& pts,
                   const cv::Scalar& colour, int thickness, bool closed = false);
/// Dashed variant: `on_px` drawn, `off_px` skipped, measured along the line.
void draw_dashed(cv::Mat& img, const cv::Rect& clip, const std::vector<cv::Point2d>& pts,
                 const cv::Scalar& colour, int thickness, double on_px, double off_px);

enum class Marker {
  circle_open,
  circle_filled,
  square_filled,
  diamond_filled,
  diamond_open,
  cross
};
void draw_marker(cv::Mat& img, const cv::Rect& clip, cv::Point2d at, Marker m, double radius_px,
                 const cv::Scalar& colour, int thickness);

/// Ellipse {p : (p - c)^T C^-1 (p - c) = k2} of a north/east covariance, as pixel points,
/// `px_per_m` pixels per metre, north up. Empty when the covariance is not usable.
std::vector<cv::Point2d> ellipse_points(cv::Point2d centre_px, double cov_xx_m2, double cov_xy_m2,
                                        double cov_yy_m2, double k2, double px_per_m,
                                        int segments = 64);

/// Drops points closer than `min_px` to the last kept one (the first and last always stay).
std::vector<cv::Point2d> decimate_distance(const std::vector<cv::Point2d>& pts, double min_px);
/// Time series: per pixel column keeps the first, lowest, highest and last point, in order.
std::vector<cv::Point2d> decimate_columns(const std::vector<cv::Point2d>& pts);

/// Smallest 1/2/5 x 10^k not below `raw`.
double nice_step(double raw);
/// The largest 1/2/5 x 10^k not above `raw`.
double nice_floor(double raw);
/// Ticks k * step inside [lo, hi].
std::vector<double> ticks(double lo, double hi, double step);
/// A tick value with as many decimals as the step needs, no "-0".
std::string tick_label(double v, double step);
/// "146.2 m", "1.3 m", "0.42 m", "2.1 km" (km from 10 km).
std::string format_metres(double v_m);

/// Legend: rows of a glyph and a label.
enum class Glyph { line, dashed, thin_line, marker_open, marker_filled, marker_diamond, ellipse };
struct LegendItem {
  std::string label;
  Rgb colour;
  Glyph glyph = Glyph::line;
  int thickness = 2;
};
cv::Size legend_size(const std::vector<LegendItem>& items, const Style& st, bool horizontal);
void draw_legend(cv::Mat& img, const cv::Rect& box, const std::vector<LegendItem>& items,
                 const Style& st, bool horizontal);
std::vector<LegendEntry> legend_entries(const std::vector<LegendItem>& items);

/// Image bytes (BGR, row after row) of a CV_8UC3 matrix.
std::vector<std::uint8_t> to_bytes(const cv::Mat& img);

}  // namespace sbnav::render::detail
