/// @file
/// The map's legend: its entries, and the corner of the plot it covers least.

#include "map_parts.hpp"

namespace sbnav::render::detail {
namespace {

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

}  // namespace

std::vector<LegendItem> map_legend_items(const Map& m, const Options& opt, const Style& st,
                                         bool* ellipses) {
  bool any_truth = false;
  bool any_gnss = false;
  bool any_cov = false;
  for (const CleanVehicle* v : m.vehicles) {
    any_truth = any_truth || v->truth;
    any_gnss = any_gnss || !v->gnss.empty();
    any_cov = any_cov || has_any_cov(*v);
  }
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
  *ellipses = any_cov && opt.ellipse_interval_s > 0.0;
  if (*ellipses) items.push_back({"95% error ellipse", kMuted, Glyph::ellipse, st.thin_px});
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
  return items;
}

cv::Rect legend_corner(const std::vector<std::vector<cv::Point2d>>& drawn, const cv::Rect& plot,
                       cv::Size legend, const Style& st) {
  const int g = st.px(10);
  const cv::Rect tr(plot.x + plot.width - legend.width - g, plot.y + g, legend.width,
                    legend.height);
  const cv::Rect br(tr.x, plot.y + plot.height - legend.height - g, legend.width, legend.height);
  return points_in(drawn, br) < points_in(drawn, tr) ? br : tr;
}

}  // namespace sbnav::render::detail
