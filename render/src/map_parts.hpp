#pragma once
/// @file
/// The map plot's parts (internal): bounds, layout, marks, legend and the end-detail inset.

#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "canvas.hpp"
#include "plots.hpp"

namespace sbnav::render::detail {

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

// ---- marks (map_marks.cpp) ----
cv::Point2d project(const MapTransform& t, double n, double e);
std::vector<cv::Point2d> projected(const MapTransform& t, const std::vector<TrackPoint>& pts);
void draw_track(cv::Mat& img, const cv::Rect& clip, const MapTransform& t,
                const std::vector<TrackPoint>& pts, const cv::Scalar& colour, int thickness);
bool draw_ellipse_at(cv::Mat& img, const cv::Rect& clip, const MapTransform& t, const TrackPoint& p,
                     const cv::Scalar& colour, int thickness, double min_across_px);
// Ellipses are the filters': DR's own covariance grows without bound and would bury the map.
bool is_filter(const CleanSeries& s);
// Periodic 95 % ellipses: at the first point with a covariance at or after each multiple of
// the interval from the series' start. Returns how many were large enough to draw.
int draw_ellipses(cv::Mat& img, const cv::Rect& clip, const MapTransform& t, const CleanSeries& s,
                  double interval_s, int thickness, double min_across_px);
std::vector<std::size_t> circle_cycles(const CleanVehicle& v, int wanted);
void draw_range_circles(cv::Mat& img, const cv::Rect& clip, const MapTransform& t,
                        const CleanVehicle& v, int wanted, const Style& st);
bool has_any_cov(const CleanVehicle& v);
void draw_scale_bar(cv::Mat& img, const cv::Rect& plot, double px_per_m, const Style& st);
void draw_north_arrow(cv::Mat& img, const cv::Rect& plot, const Style& st);

// ---- layout (map_layout.cpp) ----
struct Layout {
  MapTransform t;
  cv::Rect plot;
  double step_m = 1.0;
  bool side = false;  // legend (and inset) in a column right of the plot
  cv::Rect column;    // that column
};

Layout make_layout(cv::Rect avail, Bounds b, cv::Size legend, int column_min_w, const Style& st);

struct Margins {
  int left, right, top, bottom;
};

/// The title and subtitle, centred on an image `width` pixels wide; returns the y below them.
/// `img` null: measures only (the layout without pixels).
int title_block(cv::Mat* img, int width, const std::string& title, const std::string& subtitle,
                const Style& st, double* title_font = nullptr);

// ---- legend (map_legend.cpp) ----
/// The legend entries of map `m`; `ellipses` tells whether the map draws 95 % ellipses.
std::vector<LegendItem> map_legend_items(const Map& m, const Options& opt, const Style& st,
                                         bool* ellipses);
/// The legend box in the plot's top-right or bottom-right corner, whichever covers fewer of
/// the projected track points `drawn`.
cv::Rect legend_corner(const std::vector<std::vector<cv::Point2d>>& drawn, const cv::Rect& plot,
                       cv::Size legend, const Style& st);

// ---- inset (map_inset.cpp) ----
// The end detail: the last part of every track around the true end (or the last GNSS fix).
// Returns false when there is nothing to centre on.
bool draw_end_inset(cv::Mat& img, const cv::Rect& r, const CleanVehicle& v,
                    const MapTransform& main_t, const Style& st);

}  // namespace sbnav::render::detail
