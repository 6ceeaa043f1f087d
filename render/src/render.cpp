#include "sbnav/render/render.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "canvas.hpp"
#include "plots.hpp"
#include "scene.hpp"

namespace sbnav::render {
namespace {

namespace fs = std::filesystem;

void check(const Options& opt, const Scene& scene) {
  if (opt.width_px < 320 || opt.width_px > 8000 || opt.height_px < 240 || opt.height_px > 8000) {
    throw RenderError("image size " + std::to_string(opt.width_px) + "x" +
                      std::to_string(opt.height_px) +
                      " out of range (width 320..8000, height 240..8000 pixels)");
  }
  if (!std::isfinite(opt.ellipse_interval_s)) {
    throw RenderError("ellipse interval must be a finite number of seconds (<= 0: none)");
  }
  if (opt.range_circles < 0) {
    throw RenderError("range_circles must be >= 0 (0: none), not " +
                      std::to_string(opt.range_circles));
  }
  if (!opt.vehicle.empty()) {
    std::string names;
    for (const auto& v : scene.vehicles) {
      if (v.vehicle == opt.vehicle) return;
      names += (names.empty() ? "" : ", ") + v.vehicle;
    }
    throw RenderError("no vehicle '" + opt.vehicle + "' in the scene (it has: " +
                      (names.empty() ? std::string("none") : names) + ")");
  }
}

bool drawable(const detail::CleanVehicle& v) {
  return v.truth || !v.estimates.empty() || !v.gnss.empty();
}

Drawing draw_checked(const Scene& scene, const Options& opt);

Image to_image(detail::Plot&& p) { return Image{std::move(p.info), detail::to_bytes(p.img)}; }

void write_file(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RenderError("cannot write " + path.string() + ": " + std::strerror(errno));
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw RenderError("cannot write " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

Drawing draw_scene(const Scene& scene, const Options& opt) {
  check(opt, scene);
  try {
    return draw_checked(scene, opt);
  } catch (const cv::Exception& e) {
    // Not expected for any input; reported as a render error rather than an OpenCV one.
    throw RenderError(std::string("drawing failed: ") + e.what());
  }
}

namespace {
Drawing draw_checked(const Scene& scene, const Options& opt) {
  Drawing d;
  d.warnings = scene.warnings;
  const detail::CleanScene clean = detail::clean_scene(scene, opt, d.warnings);
  if (clean.vehicles.empty()) d.warnings.push_back("the scene has no vehicles; nothing drawn");
  std::size_t drawn = 0;
  for (const auto& v : clean.vehicles) {
    d.stats.insert(d.stats.end(), v.stats.begin(), v.stats.end());
    if (!drawable(v)) {
      d.warnings.push_back(v.name + ": no truth, estimate or GNSS fix to draw; no images");
      continue;
    }
    ++drawn;
    d.images.push_back(to_image(detail::draw_trajectory(clean, v, opt)));
    bool errors = false;
    for (const auto& e : v.errors) errors = errors || !e.empty();
    if (errors) {
      d.images.push_back(to_image(detail::draw_errors(clean, v, opt)));
    } else if (v.truth) {
      d.warnings.push_back(v.name + ": no estimate overlaps the truth in time; no errors.png");
    }
    if (auto states = detail::draw_states(clean, v, opt, d.warnings, d.notes)) d.images.push_back(to_image(std::move(*states)));
  }
  if (clean.vehicles.size() > 1 && drawn > 0) {
    d.images.push_back(to_image(detail::draw_overview(clean, opt)));
  }
  return d;
}
}  // namespace

Drawing lay_out_scene(const Scene& scene, const Options& opt) {
  check(opt, scene);
  Drawing d;
  d.warnings = scene.warnings;
  const detail::CleanScene clean = detail::clean_scene(scene, opt, d.warnings);
  if (clean.vehicles.empty()) d.warnings.push_back("the scene has no vehicles; nothing drawn");
  std::size_t drawn = 0;
  for (const auto& v : clean.vehicles) {
    d.stats.insert(d.stats.end(), v.stats.begin(), v.stats.end());
    if (!drawable(v)) continue;
    ++drawn;
    d.images.push_back(to_image(detail::draw_trajectory(clean, v, opt, false)));
  }
  if (clean.vehicles.size() > 1 && drawn > 0) {
    d.images.push_back(to_image(detail::draw_overview(clean, opt, false)));
  }
  return d;
}

RenderResult render_scene(const Scene& scene, const Options& opt, const fs::path& out_dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(out_dir, ec);
  if (!fs::exists(st)) {
    throw RenderError("output folder " + out_dir.string() + " does not exist");
  }
  if (!fs::is_directory(st)) {
    throw RenderError("output folder " + out_dir.string() + " is not a folder");
  }
  Drawing d = draw_scene(scene, opt);
  RenderResult r;
  r.stats = std::move(d.stats);
  r.warnings = std::move(d.warnings);
  r.notes = std::move(d.notes);
  const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 3};
  for (Image& im : d.images) {
    const fs::path path = out_dir / im.info.relative_path;
    if (path.has_parent_path() && path.parent_path() != out_dir) {
      fs::create_directories(path.parent_path(), ec);
      if (ec) {
        throw RenderError("cannot create folder " + path.parent_path().string() + ": " +
                          ec.message());
      }
    }
    const cv::Mat mat(im.info.height_px, im.info.width_px, CV_8UC3, im.bgr.data());
    std::vector<std::uint8_t> bytes;
    if (!cv::imencode(".png", mat, bytes, png)) {
      throw RenderError("cannot encode " + path.string() + " as PNG");
    }
    write_file(path, bytes);
    r.files.push_back(path);
    r.images.push_back(std::move(im.info));
  }
  return r;
}

}  // namespace sbnav::render
