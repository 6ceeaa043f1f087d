#pragma once
/// @file
/// Paper-style images of a mission (Figs. 2-4, 7-8 of Dubrovin & Scherbatyuk 2016): the
/// trajectories in metres and the position errors against time. Plain input structs, no bags,
/// no middleware; OpenCV only inside the library.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::render {

/// One position in the local NED plane: x north, y east, stamp in mission time.
struct TrackPoint {
  std::int64_t stamp_ns = 0;
  double x_m = 0.0;  ///< north
  double y_m = 0.0;  ///< east
  double cov_xx_m2 = 0.0;
  double cov_xy_m2 = 0.0;
  double cov_yy_m2 = 0.0;
  bool has_cov = false;
};

/// A track. Names with a fixed colour and label: "truth", "dr", "ekf", "pf", "gnss".
struct Series {
  std::string name;
  std::vector<TrackPoint> pts;
};

/// One ranging cycle as the estimator saw it: beacon position and horizontal range.
struct RangeCycle {
  std::int64_t stamp_ns = 0;
  int beacon_id = 0;
  double beacon_x_m = 0.0;
  double beacon_y_m = 0.0;
  double horizontal_range_m = 0.0;
  bool accepted = true;
};

/// A state beyond the position (a bias, a current, a scale) at one stamp.
struct StatePoint {
  std::int64_t stamp_ns = 0;
  double value = 0.0;
  double sigma = 0.0;  ///< 1-sigma; 0 for the truth
};

/// One state over time, as one estimator carries it, or its truth (`source` "truth").
struct StateSeries {
  std::string state;   ///< with its unit: "speed_bias_mps", "heading_bias_rad", "range_scale"
  std::string source;  ///< the estimator's name, or "truth"
  std::vector<StatePoint> pts;
};

/// The posterior Cramer-Rao bound of one filter's model along its world's truth: the
/// 1-sigma-equivalent horizontal bound, sqrt of the trace of the position block, over time.
struct BoundPoint {
  std::int64_t stamp_ns = 0;
  double sigma_m = 0.0;
};
struct BoundCurve {
  std::string estimator;  ///< the series it belongs to
  std::vector<BoundPoint> pts;
};

struct VehicleData {
  std::string vehicle;
  std::optional<Series> truth;
  std::vector<Series> estimates;       ///< dr, ekf, pf, any others
  std::vector<TrackPoint> gnss_fixes;  ///< real missions: fixes at dive and surfacing
  std::vector<RangeCycle> ranges;
  /// The estimators' extra states (none: no states.png) and their truths, where known.
  std::vector<StateSeries> states;
  std::vector<StateSeries> state_truths;
  /// Drawn in errors.png as a dashed curve in the filter's colour; none in older bags.
  std::vector<BoundCurve> bounds;
};

struct BeaconTrack {
  std::string name;
  Series track;
};

struct Scene {
  std::string mission_name;
  std::vector<VehicleData> vehicles;
  std::vector<BeaconTrack> beacons;
  std::vector<std::string> warnings;  ///< from whoever built the scene; passed through
};

struct Options {
  int width_px = 1600;   ///< 320..8000
  int height_px = 1200;  ///< 240..8000
  /// 95 % error ellipses of every estimate with a covariance, one each interval from the
  /// series' first point; <= 0 draws none (the end-detail inset still shows the last one).
  double ellipse_interval_s = 600.0;
  /// Range circles (beacon position, horizontal range): 0 none, N: N cycles spread evenly
  /// over the vehicle's cycles (the first one, then every k-th, k = ceil(cycles / N)).
  int range_circles = 0;
  /// Only this vehicle (empty: all). A name not in the scene is an error.
  std::string vehicle;
  /// The square "end detail" next to the map: the last part of every track around the true
  /// end point (or the last GNSS fix), with the end ellipses, when the layout has room.
  bool end_inset = true;
};

/// Bad options or an output folder that cannot be written. Data problems are warnings.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
};

struct PixelRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  /// Whether the pixel position (x right, y down, pixel centres at integers) lies inside.
  bool contains(double px, double py) const {
    return px >= x - 0.5 && px <= x + width - 0.5 && py >= y - 0.5 && py <= y + height - 0.5;
  }
};

struct Pixel {
  double x = 0.0;  ///< right
  double y = 0.0;  ///< down
};

/// Metres to pixels of a map image: east to the right, north up, one scale on both axes.
struct MapTransform {
  double east_min_m = 0.0;   ///< east at the plot's left edge
  double north_max_m = 0.0;  ///< north at the plot's top edge
  double px_per_m = 1.0;
  PixelRect plot;
  Pixel to_pixel(double x_m, double y_m) const {
    return {plot.x - 0.5 + (y_m - east_min_m) * px_per_m,
            plot.y - 0.5 + (north_max_m - x_m) * px_per_m};
  }
  double east_max_m() const { return east_min_m + plot.width / px_per_m; }
  double north_min_m() const { return north_max_m - plot.height / px_per_m; }
};

/// One panel of errors.png: value range, and which series ran off it.
struct PanelInfo {
  std::string quantity;  ///< "horizontal", "north", "east"
  PixelRect rect;
  double value_min_m = 0.0;
  double value_max_m = 0.0;
  std::vector<std::string> clipped;  ///< series (labels) whose values leave the range
};

struct LegendEntry {
  std::string label;
  Rgb colour;
};

enum class ImageKind { trajectory, errors, overview, states };

struct ImageInfo {
  ImageKind kind = ImageKind::trajectory;
  std::string vehicle;                  ///< empty for the overview
  std::filesystem::path relative_path;  ///< e.g. "auv1/trajectory.png"
  int width_px = 0;
  int height_px = 0;
  std::string title;
  PixelRect legend;
  std::vector<LegendEntry> legend_entries;
  std::optional<MapTransform> map;  ///< trajectory and overview
  std::optional<PixelRect> inset;   ///< trajectory, when the end detail was drawn
  std::vector<PanelInfo> panels;    ///< errors: horizontal, north, east (top to bottom);
                                    ///< states: one per state (quantity: its name), in the
                                    ///< order the estimators carry them (value_*_m: in the
                                    ///< state's own unit, degrees for *_rad)
  double time_min_s = 0.0;          ///< errors: the shared time axis, s of mission time
  double time_max_s = 0.0;
};

/// Error statistics of one estimate, always on every valid point (never the decimated ones).
/// Without truth (or outside its time range) the error fields are NaN.
struct SeriesStats {
  std::string vehicle;
  std::string series;
  std::size_t points = 0;        ///< as given
  std::size_t valid_points = 0;  ///< finite position and stamp
  std::size_t compared = 0;      ///< inside the truth's time range
  double rms_m = 0.0;            ///< horizontal
  double max_m = 0.0;
  double end_m = 0.0;     ///< at the last compared point
  double end_dx_m = 0.0;  ///< estimate - truth, north
  double end_dy_m = 0.0;  ///< estimate - truth, east
  std::int64_t end_stamp_ns = 0;
  /// Fraction of compared points with a covariance whose error lies inside the 95 % ellipse.
  double inside_95_fraction = 0.0;
  /// Without truth: distance of the estimate from the last GNSS fix (interpolated at its stamp,
  /// or the last estimate if the fix is at most 30 s after it); NaN if not available.
  double gnss_end_offset_m = 0.0;
};

/// An image in memory: BGR bytes, row after row.
struct Image {
  ImageInfo info;
  std::vector<std::uint8_t> bgr;
};

struct Drawing {
  std::vector<Image> images;
  std::vector<SeriesStats> stats;
  std::vector<std::string> warnings;  ///< the scene's own first
  std::vector<std::string> notes;     ///< information, not a problem ("no states.png: ...")
};

struct RenderResult {
  std::vector<std::filesystem::path> files;  ///< written, absolute or as out_dir was given
  std::vector<ImageInfo> images;
  std::vector<SeriesStats> stats;
  std::vector<std::string> warnings;
  std::vector<std::string> notes;
};

/// Draws every image of the scene in memory. Throws RenderError on invalid options or an
/// unknown `Options::vehicle`; bad data (NaN, empty series, unsorted stamps, broken
/// covariances) is skipped with a warning.
Drawing draw_scene(const Scene& scene, const Options& opt);

/// What draw_scene computes before any pixel: the scene's statistics, warnings and notes, and
/// the ImageInfo of every map (trajectory.png of each drawable vehicle, overview.png), from the
/// same layout code, with empty `bgr`. No errors.png or states.png: their layouts are drawn as
/// they go. Throws as draw_scene does. The cheap fuzz oracle (render/fuzz): two orders of
/// magnitude faster than drawing.
Drawing lay_out_scene(const Scene& scene, const Options& opt);

/// draw_scene, then PNG files: `<vehicle>/trajectory.png` and `<vehicle>/errors.png` for every
/// vehicle (always in a folder of its own, even when there is one), `<vehicle>/states.png`
/// for a vehicle whose estimators carry extra states (each state against time with +/-3 sigma
/// and its truth; none, with a note, for a vehicle without), and `overview.png` when
/// the scene has more than one vehicle. `out_dir` must exist; it throws RenderError when it
/// does not, or when a file or folder cannot be written.
RenderResult render_scene(const Scene& scene, const Options& opt,
                          const std::filesystem::path& out_dir);

/// Chi-square quantile, 2 dof, 95 %: the scale of the 2x2 covariance of a 95 % ellipse.
inline constexpr double kChi2Dof2P95 = 5.991464547107979;

/// Estimate minus truth at one estimate point.
struct ErrorSample {
  std::int64_t stamp_ns = 0;
  double dx_m = 0.0;  ///< north
  double dy_m = 0.0;  ///< east
  double horizontal_m = 0.0;
  bool has_cov = false;
  double sigma_x_m = 0.0;      ///< sqrt(cov_xx)
  double sigma_y_m = 0.0;      ///< sqrt(cov_yy)
  double sigma_major_m = 0.0;  ///< sqrt(largest eigenvalue): the horizontal envelope's sigma
  double nis = 0.0;            ///< e^T P^-1 e; NaN without a usable covariance
};

/// Errors of `estimate` against `truth` interpolated linearly at each estimate stamp. Points
/// outside the truth's time range (no extrapolation) and non-finite points are left out; the
/// output follows the estimate's order. Truth need not be sorted.
std::vector<ErrorSample> errors_against_truth(const Series& truth, const Series& estimate);

/// Display label of a series name: "dr" -> "DR", "ekf" -> "EKF", "pf" -> "PF", "gnss" ->
/// "GNSS fixes", others unchanged.
std::string series_label(const std::string& name);

/// Okabe-Ito colour of a series name (truth black, DR vermillion, EKF blue, PF bluish green,
/// GNSS sky blue); other names get `fallback_index`-th of the remaining colours.
Rgb series_colour(const std::string& name, std::size_t fallback_index = 0);

}  // namespace sbnav::render
