/// @file
/// Maps in metres (trajectory.png, overview.png): the drawing order, titles and subtitles.
///
/// East to the right, north up, one scale on both axes. The plot keeps the data's aspect
/// ratio; the legend and the end-detail inset go into a column to its right when that costs the
/// map little, the legend into an empty corner of the map otherwise.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "map_parts.hpp"

namespace sbnav::render::detail {
namespace {

// `pixels` false: the layout only (title block, margins, scale, plot and column), no image;
// what the cheap fuzz oracle runs (render/fuzz/fuzz_render.cpp).
Plot draw_map(const CleanScene& scene, const Map& m, const Options& opt, ImageKind kind,
              bool pixels) {
  Plot out;
  const cv::Size size(opt.width_px, opt.height_px);
  const Style st(size);
  if (pixels) out.img = cv::Mat(size, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat& img = out.img;
  (void)scene;

  Bounds b;
  for (const CleanVehicle* v : m.vehicles) {
    if (v->truth) b.add(v->truth->pts);
    for (const auto& s : v->estimates) b.add(s.pts);
    b.add(v->gnss);
  }
  for (const auto& s : *m.beacons) b.add(s.pts);

  bool ellipses = false;
  std::vector<LegendItem> items = map_legend_items(m, opt, st, &ellipses);
  cv::Size legend = legend_size(items, st, false);

  // Title, margins, layout (twice: the left margin depends on the tick labels).
  out.info.title = m.title;
  const int top = title_block(pixels ? &img : nullptr, size.width, m.title, m.subtitle, st);
  const TextBox tick_tb = text_box("0", st.tick_font, st.text_px);
  const TextBox label_tb = text_box("east [m]", st.label_font, st.text_px);
  const int tick_len = st.px(7);
  Margins mg{0, 2 * st.pad, top,
             tick_len + st.px(6) + tick_tb.height + st.px(12) + label_tb.height + st.pad};
  const bool want_inset = opt.end_inset && !m.overview && !m.vehicles.empty() &&
                          !m.vehicles[0]->estimates.empty() &&
                          (m.vehicles[0]->truth || !m.vehicles[0]->gnss.empty());
  const int column_min = want_inset ? st.px(330) : 0;
  int ylab_w = text_box("-00000", st.tick_font, st.text_px).width;
  Layout L;
  for (int pass = 0; pass < 2; ++pass) {
    mg.left = st.pad + label_tb.height + st.px(14) + ylab_w + st.px(8) + tick_len;
    const cv::Rect avail(mg.left, mg.top, size.width - mg.left - mg.right,
                         size.height - mg.top - mg.bottom);
    L = make_layout(avail, b, legend, column_min, st);
    int w = 0;
    for (double n : ticks(L.t.north_min_m(), L.t.north_max_m, L.step_m)) {
      w = std::max(w, text_box(tick_label(n, L.step_m), st.tick_font, st.text_px).width);
    }
    if (w == ylab_w) break;
    ylab_w = w;
  }
  const cv::Rect plot = L.plot;
  const MapTransform& t = L.t;
  out.info.map = t;
  out.info.kind = kind;
  out.info.width_px = size.width;
  out.info.height_px = size.height;
  if (!pixels) {
    out.info.legend_entries = legend_entries(items);
    if (L.side) out.info.legend = to_pixel_rect(cv::Rect(L.column.x, L.column.y, legend.width, legend.height));
    return out;
  }

  // Grid.
  const std::vector<double> te = ticks(t.east_min_m, t.east_max_m(), L.step_m);
  const std::vector<double> tn = ticks(t.north_min_m(), t.north_max_m, L.step_m);
  for (double e : te) {
    const int x = static_cast<int>(std::lround(project(t, 0.0, e).x));
    cv::line(img, {x, plot.y}, {x, plot.y + plot.height - 1}, bgr(kGrid), 1, cv::LINE_8);
  }
  for (double n : tn) {
    const int y = static_cast<int>(std::lround(project(t, n, 0.0).y));
    cv::line(img, {plot.x, y}, {plot.x + plot.width - 1, y}, bgr(kGrid), 1, cv::LINE_8);
  }

  // Tracks: beacons under everything, truth under the estimates (a black casing where an
  // estimate lies on it), DR first, the filters last.
  std::vector<std::vector<cv::Point2d>> drawn;
  for (const auto& s : *m.beacons) {
    drawn.push_back(projected(t, s.pts));
    draw_polyline(img, plot, drawn.back(), bgr(s.colour), st.thin_px);
  }
  for (const CleanVehicle* v : m.vehicles)
    draw_range_circles(img, plot, t, *v, opt.range_circles, st);
  for (const CleanVehicle* v : m.vehicles) {
    if (v->truth) {
      drawn.push_back(projected(t, v->truth->pts));
      draw_polyline(img, plot, drawn.back(), bgr(kBlack), st.line_px + 2);
    }
  }
  for (const CleanVehicle* v : m.vehicles) {
    for (const auto& s : v->estimates) {
      drawn.push_back(projected(t, s.pts));
      draw_polyline(img, plot, drawn.back(), bgr(s.colour), st.line_px);
    }
  }
  int ellipses_drawn = 0;
  if (ellipses) {
    for (const CleanVehicle* v : m.vehicles) {
      for (const auto& s : v->estimates) {
        ellipses_drawn += draw_ellipses(img, plot, t, s, opt.ellipse_interval_s, st.thin_px,
                                        std::max(6.0, 3.0 * st.line_px));
      }
    }
  }
  std::vector<cv::Rect> name_boxes;
  for (const CleanVehicle* v : m.vehicles) {
    const TrackPoint* start = v->truth                ? &v->truth->pts.front()
                              : !v->estimates.empty() ? &v->estimates.front().pts.front()
                              : !v->gnss.empty()      ? &v->gnss.front()
                                                      : nullptr;
    if (start) {
      draw_marker(img, plot, project(t, start->x_m, start->y_m), Marker::circle_open, st.px(9),
                  bgr(kBlack), st.line_px);
    }
    auto end_marker = [&](const TrackPoint& p, Rgb c) {
      const cv::Point2d at = project(t, p.x_m, p.y_m);
      draw_marker(img, plot, at, Marker::circle_filled, st.px(7.5), bgr(kWhite), 1);
      draw_marker(img, plot, at, Marker::circle_filled, st.px(5.5), bgr(c), 1);
    };
    if (v->truth) end_marker(v->truth->pts.back(), kBlack);
    for (const auto& s : v->estimates) end_marker(s.pts.back(), s.colour);
    if (m.overview && start) {
      // The name next to the start, where it overlaps no name placed before.
      const cv::Point2d p = project(t, start->x_m, start->y_m);
      const TextBox tb = text_box(v->name, st.label_font, st.text_px);
      const int g = st.px(12);
      const int h = tb.height + st.px(4);
      const cv::Point cands[] = {{g, -h - g / 2},
                                 {g, g / 2},
                                 {-g - tb.width, -h - g / 2},
                                 {-g - tb.width, g / 2},
                                 {-tb.width / 2, -2 * h - g},
                                 {-tb.width / 2, h + g},
                                 {g, -2 * h - g},
                                 {g, h + g}};
      cv::Rect chosen;
      for (const cv::Point& c : cands) {
        const cv::Rect r(int(p.x) + c.x, int(p.y) + c.y, tb.width, tb.height);
        bool free = (r & plot) == r;
        for (const cv::Rect& o : name_boxes) free = free && (r & o).area() == 0;
        if (free) {
          chosen = r;
          break;
        }
      }
      if (chosen.area() == 0)
        chosen = cv::Rect(int(p.x) + g, int(p.y) + g / 2, tb.width, tb.height);
      put_text_halo(img, v->name, chosen.tl(), st.label_font, bgr(kBlack), st.text_px);
      name_boxes.push_back(chosen);
    }
  }

  // GNSS fixes last, as outlines: on a real mission they are the reference the end markers
  // are judged against.
  for (const CleanVehicle* v : m.vehicles) {
    for (const auto& g : v->gnss) {
      const cv::Point2d p = project(t, g.x_m, g.y_m);
      draw_marker(img, plot, p, Marker::diamond_open, st.px(9), bgr(series_colour("gnss")),
                  st.line_px);
      drawn.push_back({p});
    }
  }

  // Frame, ticks, labels.
  cv::rectangle(img, plot, bgr(kAxis), 1, cv::LINE_8);
  for (double e : te) {
    const int x = static_cast<int>(std::lround(project(t, 0.0, e).x));
    const int y = plot.y + plot.height;
    cv::line(img, {x, y}, {x, y + tick_len}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(e, L.step_m), {x, y + tick_len + st.px(6)}, st.tick_font, bgr(kBlack),
             st.text_px, Align::centre);
  }
  for (double n : tn) {
    const int y = static_cast<int>(std::lround(project(t, n, 0.0).y));
    cv::line(img, {plot.x - tick_len, y}, {plot.x - 1, y}, bgr(kAxis), 1, cv::LINE_8);
    put_text(img, tick_label(n, L.step_m), {plot.x - tick_len - st.px(8), y - tick_tb.height / 2},
             st.tick_font, bgr(kBlack), st.text_px, Align::right);
  }
  put_text(img, "east [m]",
           {plot.x + plot.width / 2, plot.y + plot.height + tick_len + st.px(18) + tick_tb.height},
           st.label_font, bgr(kBlack), st.text_px, Align::centre);
  put_text_vertical(img, "north [m]",
                    {plot.x - tick_len - st.px(8) - ylab_w - st.px(14) - label_tb.height / 2,
                     plot.y + plot.height / 2},
                    st.label_font, bgr(kBlack), st.text_px);
  draw_north_arrow(img, plot, st);
  draw_scale_bar(img, plot, t.px_per_m, st);

  // Legend (and inset). No ellipse entry when all of them were too small to see, unless the
  // end detail will show the last ones.
  if (ellipses && ellipses_drawn == 0 && !(want_inset && L.side)) {
    items.erase(std::remove_if(items.begin(), items.end(),
                               [](const LegendItem& it) { return it.glyph == Glyph::ellipse; }),
                items.end());
    legend = legend_size(items, st, false);
  }
  cv::Rect legend_box;
  if (L.side) {
    legend_box = cv::Rect(L.column.x, L.column.y, legend.width, legend.height);
    const int inset_top = legend_box.y + legend.height + st.px(24);
    const int s = std::min(L.column.width, L.column.y + L.column.height - inset_top);
    if (want_inset && s >= st.px(160)) {
      const cv::Rect r(L.column.x, inset_top, s, s);
      if (draw_end_inset(img, r, *m.vehicles[0], t, st)) out.info.inset = to_pixel_rect(r);
    }
  } else {
    legend_box = legend_corner(drawn, plot, legend, st);
  }
  legend_box &= cv::Rect(0, 0, size.width, size.height);
  draw_legend(img, legend_box, items, st, false);
  out.info.legend = to_pixel_rect(legend_box);
  out.info.legend_entries = legend_entries(items);
  out.info.kind = kind;
  out.info.width_px = size.width;
  out.info.height_px = size.height;
  return out;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? sep : "") + parts[i];
  return s;
}

std::string duration_of(const std::vector<const CleanVehicle*>& vs) {
  std::int64_t lo = std::numeric_limits<std::int64_t>::max();
  std::int64_t hi = std::numeric_limits<std::int64_t>::min();
  auto add = [&](const std::vector<TrackPoint>& p) {
    if (p.empty()) return;
    lo = std::min(lo, p.front().stamp_ns);
    hi = std::max(hi, p.back().stamp_ns);
  };
  for (const CleanVehicle* v : vs) {
    if (v->truth) add(v->truth->pts);
    for (const auto& s : v->estimates) add(s.pts);
  }
  if (lo > hi) return "";
  return format_duration(seconds(hi) - seconds(lo));
}

}  // namespace

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s)) return "n/a";
  if (s >= 3600.0) {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
  } else if (s >= 120.0) {
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  }
  return buf;
}

Plot draw_trajectory(const CleanScene& scene, const CleanVehicle& v, const Options& opt,
                     bool pixels) {
  Map m;
  m.vehicles = {&v};
  m.beacons = &scene.beacons;
  const std::string head = scene.mission + " " + v.name + " \xe2\x80\x94 ";
  std::vector<std::string> ends;
  std::vector<std::string> rms;
  std::vector<std::string> gnss;
  for (std::size_t i = 0, k = 0; i < v.stats.size(); ++i) {
    const SeriesStats& s = v.stats[i];
    if (s.valid_points == 0) continue;
    const std::string& label = v.estimates[k++].label;
    if (s.compared > 0) {
      ends.push_back(label + " " + format_metres(s.end_m));
      rms.push_back(label + " " + format_metres(s.rms_m));
    }
    if (std::isfinite(s.gnss_end_offset_m))
      gnss.push_back(label + " " + format_metres(s.gnss_end_offset_m));
  }
  if (v.truth) {
    m.title =
        head + (ends.empty() ? "no estimate overlaps the truth" : "end error " + join(ends, ", "));
  } else {
    m.title = head + "no ground truth";
    if (!gnss.empty()) m.title += "; end offset from last GNSS fix " + join(gnss, ", ");
  }
  std::vector<std::string> sub;
  const std::string d = duration_of(m.vehicles);
  if (!d.empty()) sub.push_back(d);
  if (!rms.empty()) sub.push_back("RMS error " + join(rms, ", "));
  bool cov = has_any_cov(v);
  if (cov && opt.ellipse_interval_s > 0.0) {
    sub.push_back("95% ellipses every " + format_duration(opt.ellipse_interval_s));
  }
  const std::size_t circles = circle_cycles(v, opt.range_circles).size();
  if (circles > 0) {
    sub.push_back(std::to_string(circles) + " of " + std::to_string(v.ranges.size()) +
                  " range circles");
  }
  m.subtitle = join(sub, ";   ");
  Plot p = draw_map(scene, m, opt, ImageKind::trajectory, pixels);
  p.info.vehicle = v.name;
  p.info.relative_path = std::filesystem::path(v.folder) / "trajectory.png";
  return p;
}

Plot draw_overview(const CleanScene& scene, const Options& opt, bool pixels) {
  Map m;
  m.overview = true;
  m.beacons = &scene.beacons;
  std::vector<std::string> names;
  for (const auto& v : scene.vehicles) {
    if (!v.truth && v.estimates.empty() && v.gnss.empty()) continue;
    m.vehicles.push_back(&v);
    names.push_back(v.name);
  }
  m.title = scene.mission + " \xe2\x80\x94 " + std::to_string(m.vehicles.size()) + " vehicles";
  std::vector<std::string> sub{join(names, ", ")};
  const std::string d = duration_of(m.vehicles);
  if (!d.empty()) sub.push_back(d);
  m.subtitle = join(sub, ";   ");
  Plot p = draw_map(scene, m, opt, ImageKind::overview, pixels);
  p.info.relative_path = "overview.png";
  return p;
}

}  // namespace sbnav::render::detail
