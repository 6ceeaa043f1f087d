#pragma once
// The three kinds of image.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scene.hpp"

namespace sbnav::render::detail {

struct Plot {
  cv::Mat img;
  ImageInfo info;
};

/// trajectory.png of one vehicle (Figs. 2, 7, 8). `pixels` false: its ImageInfo (title, map
/// transform, legend entries) from the layout alone, no image.
Plot draw_trajectory(const CleanScene& scene, const CleanVehicle& v, const Options& opt,
                     bool pixels = true);
/// overview.png: every vehicle on one map.
Plot draw_overview(const CleanScene& scene, const Options& opt, bool pixels = true);
/// errors.png of one vehicle with truth (Figs. 3, 4).
Plot draw_errors(const CleanScene& scene, const CleanVehicle& v, const Options& opt);

/// states.png of one vehicle whose estimators carry extra states: one panel per state, each
/// estimator's value with its +/-3 sigma (dashed) and the truth; nullopt (and a note) when
/// it has no finite extra state. Non-finite points are skipped with a warning.
std::optional<Plot> draw_states(const CleanScene& scene, const CleanVehicle& v, const Options& opt,
                                std::vector<std::string>& warnings, std::vector<std::string>& notes);

/// "6.0 h", "25 min", "40 s".
std::string format_duration(double s);

}  // namespace sbnav::render::detail
