#include "bag_scene.hpp"

#include "bag_messages.hpp"

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "sbnav/runtime/dds/cdr.hpp"
#include "sbnav/runtime/dds/topics.hpp"
#include "sbnav/sim/mission_loader.hpp"

namespace sbnav::cli {
namespace {

enum class Stream { kNav, kTruth, kGnss, kRange, kOther };

/// Decodes a bag message with the generated type of its stream.
class Decoder {
 public:
  template <class T, class PST>
  bool decode(const recorder::storage::MessageView& m, T& out) {
    return cdr_.decode<T, PST>(m.data, m.size, out);
  }

 private:
  runtime::dds::CdrDecoder cdr_;
};

/// The series of `state` in `v`, added at the end when new.
render::StateSeries& state_series(std::vector<render::StateSeries>& v, const std::string& state,
                                  const std::string& source) {
  for (auto& s : v)
    if (s.state == state) return s;
  v.push_back({state, source, {}});
  return v.back();
}

/// The truths of the extra states a GroundTruth carries (NaN: not known, left out).
void add_state_truths(std::vector<render::StateSeries>& out, const msg::GroundTruth& g) {
  const std::pair<const char*, double> values[] = {
      {"speed_bias_mps", g.speed_bias_mps()}, {"speed_scale", g.speed_scale()},
      {"heading_bias_rad", g.heading_bias_rad()}, {"current_n_mps", g.current_n_mps()},
      {"current_e_mps", g.current_e_mps()}, {"range_scale", g.range_scale()}};
  for (const auto& [name, v] : values)
    if (!std::isnan(v)) state_series(out, name, "truth").pts.push_back({g.stamp_ns(), v, 0.0});
}

struct Route {
  Stream stream = Stream::kOther;
  runtime::dds::TopicName parts;
};

struct WorldVehicle {
  std::optional<render::Series> truth;
  std::map<std::string, render::Series> estimates;
  std::vector<render::TrackPoint> gnss;
  std::vector<render::RangeCycle> ranges;
  std::vector<std::pair<std::int64_t, double>> depth;  // from the truth, for horizontal ranges
  std::vector<std::pair<std::int64_t, double>> beacon_range_dz;
  std::map<std::string, std::vector<render::StateSeries>> states;  // by estimator
  std::vector<render::StateSeries> state_truths;
  bool auv = false;
};

/// The posterior bounds `sbnav run` stores in the bag (bound.json, sbnav/sim/bound_report.hpp).
void add_bounds(render::Scene& scene, const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    for (auto& v : scene.vehicles) {
      if (!j.contains("vehicles") || !j["vehicles"].contains(v.vehicle)) continue;
      for (const auto& [est, b] : j["vehicles"][v.vehicle].items()) {
        const auto& t = b.at("series").at("t_s");
        const auto& s = b.at("series").at("sqrt_trace_m");
        render::BoundCurve c{est, {}};
        for (std::size_t i = 0; i < t.size() && i < s.size(); ++i)
          c.pts.push_back({static_cast<std::int64_t>(std::llround(t[i].get<double>() * 1e9)), s[i].get<double>()});
        v.bounds.push_back(std::move(c));
      }
    }
  } catch (const std::exception& e) {
    scene.warnings.push_back(std::string("the posterior bound stored in the bag does not parse: ") + e.what());
  }
}

}  // namespace

render::Scene scene_from_bag(recorder::storage::Reader& reader, const std::string& fallback_name) {
  render::Scene scene;
  scene.mission_name = fallback_name;
  const auto md = reader.metadata();
  std::vector<std::string> estimator_order;  // the mission's estimators, when the bag has it
  if (md.count("sbnav") && md.at("sbnav").count("mission_yaml")) {
    const std::string& text = md.at("sbnav").at("mission_yaml");
    try {
      const YAML::Node n = YAML::Load(text);
      if (n["mission"] && n["mission"].IsScalar()) scene.mission_name = n["mission"].as<std::string>();
    } catch (const std::exception&) {
      scene.warnings.push_back("the mission stored in the bag does not parse");
    }
    try {
      for (const auto& e : sim::parse_mission(text, "the bag's mission").estimators)
        estimator_order.push_back(e.name);
    } catch (const std::exception&) {
      // Another version's mission: the estimators are drawn in name order.
    }
  }
  std::map<recorder::storage::ChannelId, Route> routes;
  std::map<std::pair<std::string, std::string>, WorldVehicle> wv;  // (world, vehicle)
  std::set<std::string> worlds;
  for (const auto& c : reader.channels()) {
    const auto parts = runtime::dds::parse_topic_name(c.channel.topic);
    if (!parts) continue;
    Route r;
    r.parts = *parts;
    const std::string& type = c.channel.schema.name;
    if (parts->stream == "nav" && type == "sbnav::msg::NavEstimate") r.stream = Stream::kNav;
    else if (parts->stream == "truth" && type == "sbnav::msg::GroundTruth") r.stream = Stream::kTruth;
    else if (parts->stream == "gnss" && type == "sbnav::msg::GnssFix") r.stream = Stream::kGnss;
    else if (parts->stream == "range" && type == "sbnav::msg::AcousticRange") r.stream = Stream::kRange;
    auto& v = wv[{parts->ns, parts->vehicle}];
    worlds.insert(parts->ns);
    if (parts->stream == "nav" || parts->stream == "dvl" || parts->stream == "range") v.auv = true;
    if (c.message_count == 0 && r.stream != Stream::kOther)
      scene.warnings.push_back("topic " + c.channel.topic + " is empty");
    if (r.stream != Stream::kOther) routes[c.id] = r;
  }
  Decoder dec;
  BagMessages msgs(reader.channels());
  reader.read([&](const recorder::storage::MessageView& m) {
    auto it = routes.find(m.channel);
    if (it == routes.end()) return true;
    const Route& r = it->second;
    auto& v = wv[{r.parts.ns, r.parts.vehicle}];
    switch (r.stream) {
      case Stream::kNav: {
        msg::NavEstimate e;
        if (!msgs.nav(m, e) || !e.initialised()) break;
        auto& s = v.estimates[e.estimator().to_string()];
        s.name = e.estimator().to_string();
        s.pts.push_back({e.stamp_ns(), e.x_m(), e.y_m(), e.cov_xx_m2(), e.cov_xy_m2(), e.cov_yy_m2(),
                         e.cov_xx_m2() > 0.0 || e.cov_yy_m2() > 0.0});
        for (const auto& x : e.extra())
          state_series(v.states[s.name], x.name().to_string(), s.name).pts.push_back({e.stamp_ns(), x.value(), x.sigma()});
        break;
      }
      case Stream::kTruth: {
        msg::GroundTruth g;
        if (!msgs.truth(m, g)) break;
        add_state_truths(v.state_truths, g);
        if (!v.truth) v.truth = render::Series{"truth", {}};
        v.truth->pts.push_back({g.stamp_ns(), g.x_m(), g.y_m(), 0, 0, 0, false});
        v.depth.emplace_back(g.stamp_ns(), g.depth_m());
        break;
      }
      case Stream::kGnss: {
        msg::GnssFix f;
        if (!dec.decode<msg::GnssFix, msg::GnssFixPubSubType>(m, f) || f.fix_type() < 2) break;
        const double var = f.sigma_h_m() * f.sigma_h_m();
        v.gnss.push_back({f.stamp_ns(), f.x_m(), f.y_m(), var, 0.0, var, f.sigma_h_m() > 0.0});
        break;
      }
      case Stream::kRange: {
        msg::AcousticRange a;
        if (!dec.decode<msg::AcousticRange, msg::AcousticRangePubSubType>(m, a) || a.status() != 0) break;
        render::RangeCycle c;
        c.stamp_ns = a.stamp_ns();
        c.beacon_id = a.beacon_id();
        c.beacon_x_m = a.beacon_x_m();
        c.beacon_y_m = a.beacon_y_m();
        c.horizontal_range_m = a.range_m();  // slant for now; made horizontal below
        v.ranges.push_back(c);
        v.beacon_range_dz.emplace_back(a.stamp_ns(), a.beacon_z_m());
        break;
      }
      case Stream::kOther:
        break;
    }
    return true;
  });

  if (msgs.over_bound() > 0)
    scene.warnings.push_back(std::to_string(msgs.over_bound()) + " nav messages with more than " +
                             std::to_string(kMaxExtraStates) + " extra states (NavEstimate's bound) skipped");

  // Slant to horizontal range with the AUV's depth (from its truth, when there is one).
  for (auto& [key, v] : wv) {
    std::sort(v.depth.begin(), v.depth.end());
    for (std::size_t i = 0; i < v.ranges.size(); ++i) {
      if (v.depth.empty()) break;
      auto it = std::lower_bound(v.depth.begin(), v.depth.end(), std::make_pair(v.ranges[i].stamp_ns, -1e300));
      const double z = it == v.depth.end() ? v.depth.back().second : it->second;
      const double dz = z - v.beacon_range_dz[i].second;
      const double r = v.ranges[i].horizontal_range_m;
      v.ranges[i].horizontal_range_m = r > std::fabs(dz) ? std::sqrt(r * r - dz * dz) : 0.0;
    }
  }

  // One AUV per vehicle name across worlds; beacons per world.
  std::map<std::string, render::VehicleData> auvs;
  std::vector<std::string> order;
  for (const auto& world : worlds) {
    for (auto& [key, v] : wv) {
      if (key.first != world) continue;
      const std::string& name = key.second;
      if (!v.auv) {
        if (!v.truth && v.gnss.empty()) continue;
        render::BeaconTrack b;
        b.name = (worlds.size() > 1 && !world.empty() ? world + "/" : "") + name;
        b.track.name = "beacon";
        if (v.truth) b.track.pts = v.truth->pts;
        else b.track.pts = v.gnss;
        scene.beacons.push_back(std::move(b));
        continue;
      }
      if (!auvs.count(name)) {
        order.push_back(name);
        auvs[name].vehicle = name;
      }
      auto& out = auvs[name];
      if (!out.truth && v.truth) {
        out.truth = v.truth;
        out.state_truths = v.state_truths;
      }
      if (out.gnss_fixes.empty()) out.gnss_fixes = v.gnss;
      if (out.ranges.empty()) out.ranges = v.ranges;
      for (auto& [est, s] : v.estimates) {
        auto existing = std::find_if(out.estimates.begin(), out.estimates.end(),
                                     [&](const render::Series& x) { return x.name == est; });
        auto own_states = [&] {  // the estimator's states come from where its estimates do
          out.states.erase(std::remove_if(out.states.begin(), out.states.end(),
                                          [&](const render::StateSeries& x) { return x.source == est; }),
                           out.states.end());
          for (const auto& x : v.states[est]) out.states.push_back(x);
        };
        if (existing == out.estimates.end()) {
          out.estimates.push_back(s);
          own_states();
        } else if (world == est) {
          *existing = s;  // the filter's own world
          own_states();
          if (v.ranges.size()) out.ranges = v.ranges;
        }
      }
    }
  }
  for (const auto& name : order) {
    auto& a = auvs[name];
    if (!a.truth) scene.warnings.push_back(name + ": no ground truth in the bag");
    if (a.estimates.empty()) scene.warnings.push_back(name + ": no estimates in the bag");
    // In the mission's order, then by name.
    const auto rank = [&](const std::string& n) {
      return std::make_pair(std::find(estimator_order.begin(), estimator_order.end(), n) - estimator_order.begin(), n);
    };
    std::stable_sort(a.estimates.begin(), a.estimates.end(),
                     [&](const render::Series& x, const render::Series& y) { return rank(x.name) < rank(y.name); });
    scene.vehicles.push_back(std::move(a));
  }
  if (scene.vehicles.empty()) scene.warnings.push_back("no AUV topics (nav, dvl, range) in the bag");
  if (md.count("sbnav_bound") && md.at("sbnav_bound").count("bound_json"))
    add_bounds(scene, md.at("sbnav_bound").at("bound_json"));
  return scene;
}

void merge_scene(render::Scene& into, render::Scene more) {
  if (into.mission_name.empty()) into.mission_name = more.mission_name;
  for (auto& v : more.vehicles) {
    auto it = std::find_if(into.vehicles.begin(), into.vehicles.end(),
                           [&](const render::VehicleData& x) { return x.vehicle == v.vehicle; });
    if (it == into.vehicles.end()) {
      into.vehicles.push_back(std::move(v));
      continue;
    }
    if (!it->truth) {
      it->truth = std::move(v.truth);
      it->state_truths = v.state_truths;
    } else if (v.truth) {
      into.warnings.push_back(v.vehicle + ": ground truth in two bags, the first one's is used");
    }
    for (auto& e : v.estimates) {
      const bool have = std::any_of(it->estimates.begin(), it->estimates.end(),
                                    [&](const render::Series& x) { return x.name == e.name; });
      if (!have) {
        for (const auto& x : v.states)
          if (x.source == e.name) it->states.push_back(x);
        it->estimates.push_back(std::move(e));
      } else {
        into.warnings.push_back(v.vehicle + ": estimate " + e.name + " in two bags, the first one's is used");
      }
    }
    if (it->gnss_fixes.empty()) it->gnss_fixes = std::move(v.gnss_fixes);
    if (it->ranges.empty()) it->ranges = std::move(v.ranges);
  }
  for (auto& b : more.beacons) {
    auto it = std::find_if(into.beacons.begin(), into.beacons.end(),
                           [&](const render::BeaconTrack& x) { return x.name == b.name; });
    if (it == into.beacons.end()) into.beacons.push_back(std::move(b));
  }
  // Each bag alone may miss what another has: what is missing is judged on the merged scene.
  auto about_missing = [](const std::string& w) {
    return w.find(": no ground truth in the bag") != std::string::npos ||
           w.find(": no estimates in the bag") != std::string::npos || w.rfind("no AUV topics", 0) == 0;
  };
  auto keep = [&](std::vector<std::string>& ws) {
    ws.erase(std::remove_if(ws.begin(), ws.end(), about_missing), ws.end());
  };
  keep(into.warnings);
  keep(more.warnings);
  into.warnings.insert(into.warnings.end(), more.warnings.begin(), more.warnings.end());
  // A bag with only an AUV's truth (the simulator's host) shows it as a beacon: it is the
  // truth of the AUV another bag has estimates of.
  for (auto& v : into.vehicles) {
    auto b = std::find_if(into.beacons.begin(), into.beacons.end(),
                          [&](const render::BeaconTrack& x) { return x.name == v.vehicle; });
    if (b == into.beacons.end()) continue;
    if (!v.truth) {
      v.truth = std::move(b->track);
      v.truth->name = "truth";
    }
    into.beacons.erase(b);
  }
  for (const auto& v : into.vehicles) {
    if (!v.truth) into.warnings.push_back(v.vehicle + ": no ground truth in the bags");
    if (v.estimates.empty()) into.warnings.push_back(v.vehicle + ": no estimates in the bags");
  }
}

std::int64_t rebase_absolute_times(render::Scene& scene) {
  std::int64_t t0 = INT64_MAX;
  auto see = [&](const std::vector<render::TrackPoint>& pts) {
    for (const auto& p : pts) t0 = std::min(t0, p.stamp_ns);
  };
  for (const auto& v : scene.vehicles) {
    if (v.truth) see(v.truth->pts);
    for (const auto& e : v.estimates) see(e.pts);
    see(v.gnss_fixes);
    for (const auto& r : v.ranges) t0 = std::min(t0, r.stamp_ns);
  }
  for (const auto& b : scene.beacons) see(b.track.pts);
  constexpr std::int64_t kYear1971Ns = 365LL * 86400 * 1'000'000'000;
  if (t0 == INT64_MAX || t0 < kYear1971Ns) return 0;
  auto shift = [&](std::vector<render::TrackPoint>& pts) {
    for (auto& p : pts) p.stamp_ns -= t0;
  };
  for (auto& v : scene.vehicles) {
    if (v.truth) shift(v.truth->pts);
    for (auto& e : v.estimates) shift(e.pts);
    shift(v.gnss_fixes);
    for (auto& r : v.ranges) r.stamp_ns -= t0;
    for (auto* states : {&v.states, &v.state_truths})
      for (auto& s : *states)
        for (auto& p : s.pts) p.stamp_ns -= t0;
  }
  for (auto& b : scene.beacons) shift(b.track.pts);
  const std::time_t secs = static_cast<std::time_t>(t0 / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  scene.warnings.push_back(std::string("UTC stamps: time 0 is ") + buf);
  return t0;
}

}  // namespace sbnav::cli
