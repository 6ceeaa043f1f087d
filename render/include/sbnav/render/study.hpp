#pragma once
/// @file
/// Images of a study (`sbnav sweep plot`), in the style of the mission images: the median error
/// with its confidence interval against one grid key, a heat map of one estimator's median over
/// two grid keys, and the CDF of final errors per estimator. Plain input structs; the caller
/// reads sweep.json.

#include <filesystem>
#include <string>
#include <vector>

#include "sbnav/render/render.hpp"

namespace sbnav::render {

/// One estimator over the values of a grid key; NaN where a value has no result.
struct StudyLine {
  std::string estimator;  ///< colour and label as series_colour / series_label
  std::vector<double> median_m;
  std::vector<double> ci_lo_m;
  std::vector<double> ci_hi_m;
};

struct MedianPlot {
  std::string title;
  std::string subtitle;               ///< e.g. the other keys' values and the CI method
  std::string x_key;                  ///< the grid key: the x axis
  std::vector<std::string> x_values;  ///< as written; numbers are placed by value, others evenly
  std::string y_label;                ///< "final error [m]"
  std::vector<StudyLine> lines;
};

struct HeatMap {
  std::string title;
  std::string subtitle;
  std::string x_key;
  std::string y_key;
  std::vector<std::string> x_values;
  std::vector<std::string> y_values;
  std::vector<double> cells_m;  ///< y index * x_values.size() + x index; NaN: no result
  std::string value_label;      ///< "median final error [m]"
};

struct CdfCurve {
  std::string estimator;
  std::vector<double> values_m;  ///< one per run; non-finite values are left out
};

struct CdfPlot {
  std::string title;
  std::string subtitle;
  std::string x_label;  ///< "final error [m]"
  std::vector<CdfCurve> curves;
};

/// Each writes one PNG at `file` (its folder must exist). Throws RenderError on bad options
/// (Options::width_px / height_px), inconsistent input (sizes that do not match, nothing to
/// draw) or a file that cannot be written.
void write_median_plot(const MedianPlot& p, const Options& opt, const std::filesystem::path& file);
void write_heat_map(const HeatMap& h, const Options& opt, const std::filesystem::path& file);
void write_cdf_plot(const CdfPlot& c, const Options& opt, const std::filesystem::path& file);

}  // namespace sbnav::render
