// sbnav sweep plot: images of a sweep.json (the drawing is the renderer's, sbnav/render/study.hpp).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/render/study.hpp"

namespace sbnav::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A bad sweep.json or a plot it cannot give: exit 2.
struct PlotInputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double number(const json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

struct Study {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
  std::size_t seeds = 0;
  const json* points = nullptr;
  const json* per_seed = nullptr;

  std::size_t index(const std::vector<std::size_t>& coord) const {
    std::size_t i = 0;
    for (std::size_t k = 0; k < keys.size(); ++k) i = i * values[k].size() + coord[k];
    return i;
  }
  std::size_t axis(const std::string& key) const {
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k] == key) return k;
    std::string all;
    for (const auto& k : keys) all += (all.empty() ? "" : ", ") + k;
    throw PlotInputError("no grid key '" + key + "' in this study (its keys: " + (all.empty() ? "none" : all) + ")");
  }
};

Study read_study(const json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("per_seed") || !j.contains("runs"))
    throw PlotInputError(path + ": not a sweep.json (no \"runs\" and \"per_seed\")");
  if (!j.contains("points") || !j.contains("grid") || !j["points"].is_array() || !j["grid"].is_array())
    throw PlotInputError(path + ": a sweep.json without \"points\" and \"grid\" (written before grids); run the sweep again");
  Study s;
  std::size_t n = 1;
  try {
    for (const auto& a : j["grid"]) {
      s.keys.push_back(a.at("key").get<std::string>());
      s.values.push_back(a.at("values").get<std::vector<std::string>>());
      n *= s.values.back().size();
    }
    s.seeds = j.at("runs").get<std::size_t>();
  } catch (const json::exception& e) {
    throw PlotInputError(path + ": not a sweep.json (" + e.what() + ")");
  }
  if (n == 0) throw PlotInputError(path + ": a grid key without values");
  if (j["points"].size() != n || !j["per_seed"].is_array() || j["per_seed"].size() != n * s.seeds)
    throw PlotInputError(path + ": its points or per-run summaries do not fit its grid and seeds");
  for (const auto& p : j["points"])
    if (!p.is_object() || !p.contains("stats") || !p["stats"].is_object())
      throw PlotInputError(path + ": a grid point without statistics");
  s.points = &j["points"];
  s.per_seed = &j["per_seed"];
  return s;
}

std::string point_label(const Study& s, const std::vector<std::size_t>& coord, std::size_t skip_a,
                        std::size_t skip_b = std::numeric_limits<std::size_t>::max()) {
  std::string t;
  for (std::size_t k = 0; k < s.keys.size(); ++k)
    if (k != skip_a && k != skip_b) t += (t.empty() ? "" : ", ") + s.keys[k] + "=" + s.values[k][coord[k]];
  return t;
}

std::string file_part(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  return s;
}

std::string metric_label(const std::string& m) { return m == "rms_m" ? "RMS error [m]" : "final error [m]"; }

}  // namespace

int cmd_sweep_plot(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("sweep", po::value<std::string>()->required(), "sweep.json of sbnav sweep or sbnav sweep merge")(
      "out", po::value<std::string>()->required(), "output folder")(
      "metric", po::value<std::string>()->default_value("final_m"), "rms_m or final_m (median plots and heat map)")(
      "vehicle", po::value<std::string>(), "only this vehicle (default: every one, a folder each)")(
      "heatmap", po::value<std::string>()->implicit_value(""),
      "also a heat map over two grid keys: KEY_X,KEY_Y (default: the first two)")(
      "estimator", po::value<std::string>(), "the heat map's estimator (default: the first that is not dr)")(
      "at", po::value<std::vector<std::string>>()->composing(),
      "KEY=VALUE: the value of a key that is not on a plot's axes (default: its first)")(
      "width", po::value<int>()->default_value(1600), "image width, pixels")(
      "height", po::value<int>()->default_value(1200), "image height, pixels");
  po::positional_options_description pos;
  pos.add("sweep", 1);
  auto p = parse_options(
      argc, argv, "sbnav sweep plot DIR/sweep.json --out DIR [--metric final_m] [--heatmap [KX,KY] --estimator E]",
      desc, pos,
      "Writes per vehicle: median_<metric>_vs_<key>.png for each grid key (the median of every estimator\n"
      "with its 95 % CI against the key's values, the other keys at --at or their first value),\n"
      "cdf_final_m.png (one per grid point in a grid: cdf_final_m_<point>.png) and with --heatmap\n"
      "heatmap_<metric>_<estimator>.png. Exit status: 0 ok, 1 failure, 2 bad usage or input.");
  if (p.exit_status) return *p.exit_status;
  const std::string path = p.vm["sweep"].as<std::string>();
  const fs::path out = p.vm["out"].as<std::string>();
  const std::string metric = p.vm["metric"].as<std::string>();
  render::Options opt;
  opt.width_px = p.vm["width"].as<int>();
  opt.height_px = p.vm["height"].as<int>();
  std::vector<fs::path> written;
  try {
    if (metric != "rms_m" && metric != "final_m") throw PlotInputError("--metric must be rms_m or final_m, not '" + metric + "'");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw PlotInputError(path + ": cannot open");
    std::stringstream ss;
    ss << f.rdbuf();
    json j;
    try {
      j = json::parse(ss.str());
    } catch (const json::parse_error& e) {
      throw PlotInputError(path + ": not a sweep.json (not JSON: " + e.what() + ")");
    }
    const Study s = read_study(j, path);
    const std::string mission = j.value("mission", std::string("?"));
    // The fixed coordinates of the keys not on an axis.
    std::vector<std::size_t> fixed(s.keys.size(), 0);
    if (p.vm.count("at")) {
      for (const auto& a : p.vm["at"].as<std::vector<std::string>>()) {
        const auto eq = a.find('=');
        if (eq == std::string::npos) throw PlotInputError("--at '" + a + "': expected KEY=VALUE");
        const std::size_t k = s.axis(a.substr(0, eq));
        const auto& vals = s.values[k];
        const auto it = std::find(vals.begin(), vals.end(), a.substr(eq + 1));
        if (it == vals.end()) throw PlotInputError("--at '" + a + "': not one of the key's values in this study");
        fixed[k] = static_cast<std::size_t>(it - vals.begin());
      }
    }
    const json& stats0 = (*s.points)[0]["stats"];
    std::vector<std::string> vehicles;
    for (const auto& [v, e] : stats0.items()) vehicles.push_back(v);
    if (p.vm.count("vehicle")) {
      const std::string v = p.vm["vehicle"].as<std::string>();
      if (!stats0.contains(v)) throw PlotInputError("no vehicle '" + v + "' in " + path);
      vehicles = {v};
    }
    if (vehicles.empty()) throw PlotInputError(path + ": no vehicle has statistics");
    // Heat map axes, checked before anything is drawn.
    std::size_t hx = 0, hy = 1;
    const bool heat = p.vm.count("heatmap") > 0;
    if (heat) {
      if (s.keys.size() < 2)
        throw PlotInputError("a heat map needs a study of two grid keys; " + path + " has " +
                             std::to_string(s.keys.size()) + (s.keys.empty() ? "" : " (" + s.keys[0] + ")"));
      const std::string spec = p.vm["heatmap"].as<std::string>();
      if (!spec.empty()) {
        const auto comma = spec.find(',');
        if (comma == std::string::npos) throw PlotInputError("--heatmap '" + spec + "': expected KEY_X,KEY_Y");
        hx = s.axis(spec.substr(0, comma));
        hy = s.axis(spec.substr(comma + 1));
        if (hx == hy) throw PlotInputError("--heatmap '" + spec + "': two different keys");
      }
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw PlotInputError("cannot create " + out.string() + ": " + ec.message());
    for (const auto& vehicle : vehicles) {
      const fs::path dir = out / file_part(vehicle);
      fs::create_directories(dir);
      std::vector<std::string> ests;
      for (const auto& [e, x] : stats0[vehicle].items()) ests.push_back(e);
      auto stat = [&](std::size_t point, const std::string& est, const std::string& field) -> double {
        // A missing entry is a point without a result (NaN); a wrong type is a bad sweep.json.
        const json* at = &(*s.points)[point]["stats"];
        for (const std::string& k : {vehicle, est, metric, field == "median" ? std::string("median") : "median_ci"}) {
          if (!at->is_object() || !at->contains(k)) return std::nan("");
          at = &at->at(k);
        }
        if (field == "median") return number(*at);
        return at->is_object() && at->contains(field) ? number(at->at(field)) : std::nan("");
      };
      const std::string ci_note = "95 % CI of the median: " + j.value("median_ci_method", std::string("?")) + ", " +
                                  std::to_string(s.seeds) + " seeds per point";
      for (std::size_t k = 0; k < s.keys.size(); ++k) {
        render::MedianPlot mp;
        mp.title = mission + " " + vehicle + " \xe2\x80\x94 median " + metric_label(metric).substr(0, metric_label(metric).find(" [")) +
                   " against " + s.keys[k];
        const std::string others = point_label(s, fixed, k);
        mp.subtitle = (others.empty() ? "" : "at " + others + "; ") + ci_note;
        mp.x_key = s.keys[k];
        mp.x_values = s.values[k];
        mp.y_label = "median " + metric_label(metric);
        for (const auto& e : ests) {
          render::StudyLine l;
          l.estimator = e;
          for (std::size_t v = 0; v < s.values[k].size(); ++v) {
            auto c = fixed;
            c[k] = v;
            const std::size_t pt = s.index(c);
            l.median_m.push_back(stat(pt, e, "median"));
            l.ci_lo_m.push_back(stat(pt, e, "lo"));
            l.ci_hi_m.push_back(stat(pt, e, "hi"));
          }
          mp.lines.push_back(l);
        }
        const fs::path file = dir / ("median_" + metric + "_vs_" + file_part(s.keys[k]) + ".png");
        render::write_median_plot(mp, opt, file);
        written.push_back(file);
      }
      if (heat) {
        std::string est;
        if (p.vm.count("estimator")) {
          est = p.vm["estimator"].as<std::string>();
          if (std::find(ests.begin(), ests.end(), est) == ests.end())
            throw PlotInputError("no estimator '" + est + "' for " + vehicle + " in " + path);
        } else {
          est = ests.front();
          for (const auto& e : ests)
            if (e != "dr") {
              est = e;
              break;
            }
        }
        render::HeatMap h;
        h.title = mission + " " + vehicle + " \xe2\x80\x94 " + render::series_label(est) + " median " +
                  metric_label(metric).substr(0, metric_label(metric).find(" ["));
        const std::string others = point_label(s, fixed, hx, hy);
        h.subtitle = (others.empty() ? "" : "at " + others + "; ") + std::to_string(s.seeds) + " seeds per cell";
        h.x_key = s.keys[hx];
        h.y_key = s.keys[hy];
        h.x_values = s.values[hx];
        h.y_values = s.values[hy];
        h.value_label = "median " + metric_label(metric);
        for (std::size_t iy = 0; iy < h.y_values.size(); ++iy)
          for (std::size_t ix = 0; ix < h.x_values.size(); ++ix) {
            auto c = fixed;
            c[hx] = ix;
            c[hy] = iy;
            h.cells_m.push_back(stat(s.index(c), est, "median"));
          }
        const fs::path file = dir / ("heatmap_" + metric + "_" + file_part(est) + ".png");
        render::write_heat_map(h, opt, file);
        written.push_back(file);
      }
      const std::size_t points = s.points->size();
      for (std::size_t pt = 0; pt < points; ++pt) {
        render::CdfPlot c;
        c.title = mission + " " + vehicle + " \xe2\x80\x94 distribution of the final error";
        std::vector<std::size_t> coord(s.keys.size());
        for (std::size_t k = s.keys.size(), rest = pt; k-- > 0; rest /= s.values[k].size())
          coord[k] = rest % s.values[k].size();
        const std::string at = point_label(s, coord, s.keys.size());
        c.subtitle = (at.empty() ? "" : "at " + at + "; ") + std::to_string(s.seeds) + " seeds";
        c.x_label = "final error [m]";
        for (const auto& e : ests) {
          render::CdfCurve cur;
          cur.estimator = e;
          for (std::size_t i = pt * s.seeds; i < (pt + 1) * s.seeds; ++i) {
            const json& run = (*s.per_seed)[i];
            const json* node = &run;
            for (const std::string& k : {std::string("vehicles"), vehicle, e, std::string("final_m")})
              node = node && node->is_object() && node->contains(k) ? &node->at(k) : nullptr;
            if (node) cur.values_m.push_back(number(*node));
          }
          c.curves.push_back(cur);
        }
        const fs::path file =
            dir / (points == 1 ? std::string("cdf_final_m.png") : "cdf_final_m_" + std::to_string(pt) + ".png");
        render::write_cdf_plot(c, opt, file);
        written.push_back(file);
      }
    }
  } catch (const PlotInputError& e) {
    std::cerr << "sbnav sweep plot: " << e.what() << "\n";
    return 2;
  } catch (const render::RenderError& e) {
    std::cerr << "sbnav sweep plot: " << e.what() << "\n";
    return 2;
  } catch (const json::exception& e) {
    std::cerr << "sbnav sweep plot: " << path << ": not a sweep.json (" << e.what() << ")\n";
    return 2;
  }
  for (const auto& w : written) std::printf("wrote %s\n", w.string().c_str());
  return 0;
}

}  // namespace sbnav::cli
