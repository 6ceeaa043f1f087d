#include "sbnav/bridge/derived.hpp"

#include <cmath>
#include <stdexcept>

namespace sbnav::bridge {
namespace {

using json = nlohmann::json;

/// A decoded double: a JSON number, or the strings the CDR decoder writes for NaN and infinities.
double num(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end()) throw std::invalid_argument(std::string("no field ") + key);
  if (it->is_number()) return it->get<double>();
  if (it->is_string()) {
    const std::string& s = it->get_ref<const std::string&>();
    if (s == "NaN") return std::nan("");
    if (s == "Infinity") return INFINITY;
    if (s == "-Infinity") return -INFINITY;
  }
  throw std::invalid_argument(std::string("field ") + key + " is not a number");
}

std::int64_t int64(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_number_integer()) throw std::invalid_argument(std::string("no integer field ") + key);
  return it->get<std::int64_t>();
}

std::string str(const json& m, const char* key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_string()) throw std::invalid_argument(std::string("no string field ") + key);
  return it->get<std::string>();
}

json stamp(std::int64_t ns) {
  if (ns < 0) ns = 0;  // Foxglove's time is unsigned
  return {{"sec", ns / 1'000'000'000}, {"nsec", ns % 1'000'000'000}};
}

json point(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }

/// The scene's axes from local NED: x east, y north, z up.
json enu(double north_m, double east_m, double down_m) { return point(east_m, north_m, -down_m); }

json identity_pose() {
  return {{"position", point(0, 0, 0)}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}

json color(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

/// A fixed colour per estimator name, the same in every run.
json estimator_color(const std::string& name) {
  static const double palette[][3] = {{0.12, 0.47, 0.71}, {1.0, 0.5, 0.05}, {0.17, 0.63, 0.17},
                                      {0.58, 0.4, 0.74},  {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}};
  if (name == "ekf") return color(palette[0][0], palette[0][1], palette[0][2]);
  if (name == "pf") return color(palette[1][0], palette[1][1], palette[1][2]);
  if (name == "dr") return color(0.5, 0.5, 0.5);
  std::size_t h = 0;
  for (char c : name) h = h * 31 + static_cast<unsigned char>(c);
  const auto& p = palette[2 + h % 4];
  return color(p[0], p[1], p[2]);
}

json location_fix(std::int64_t stamp_ns, const std::string& frame_id, const Geodetic& g, const json& cov_enu,
                  int cov_type) {
  return {{"timestamp", stamp(stamp_ns)}, {"frame_id", frame_id}, {"latitude", g.lat_deg},
          {"longitude", g.lon_deg},       {"altitude", g.height_m}, {"position_covariance", cov_enu},
          {"position_covariance_type", cov_type}};
}

json zero_cov() { return json::array({0, 0, 0, 0, 0, 0, 0, 0, 0}); }

// Chi-square quantile, 2 degrees of freedom, 0.95: -2 ln(0.05).
constexpr double kChi2_95_2dof = 5.991464547107979;
constexpr int kEllipsePoints = 48;

const char* kTimeSchema = R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";

}  // namespace

std::optional<std::string> derived_schema(const std::string& schema_name) {
  const std::string t = kTimeSchema;
  const std::string vec3 = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
  const std::string rgba = R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";
  const std::string pose = R"({"type":"object","properties":{"position":)" + vec3 +
                           R"(,"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}})";
  if (schema_name == "foxglove.LocationFix")
    return R"({"title":"foxglove.LocationFix","description":"A navigation satellite fix for any Global Navigation Satellite System","type":"object","properties":{"timestamp":)" +
           t + R"(,"frame_id":{"type":"string"},"latitude":{"type":"number"},"longitude":{"type":"number"},"altitude":{"type":"number"},"position_covariance":{"type":"array","items":{"type":"number"},"minItems":9,"maxItems":9},"position_covariance_type":{"type":"integer","description":"0 UNKNOWN, 1 APPROXIMATED, 2 DIAGONAL_KNOWN, 3 KNOWN"}}})";
  if (schema_name == "foxglove.Log")
    return R"({"title":"foxglove.Log","description":"A log message","type":"object","properties":{"timestamp":)" + t +
           R"(,"level":{"type":"integer","description":"0 UNKNOWN, 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL"},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer","minimum":0}}})";
  if (schema_name == "foxglove.SceneUpdate") {
    const std::string line = R"({"type":"object","properties":{"type":{"type":"integer","description":"0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"},"pose":)" +
                             pose + R"(,"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":)" +
                             vec3 + R"(},"color":)" + rgba + R"(,"colors":{"type":"array","items":)" + rgba +
                             R"(},"indices":{"type":"array","items":{"type":"integer"}}}})";
    const std::string sphere = R"({"type":"object","properties":{"pose":)" + pose + R"(,"size":)" + vec3 +
                               R"(,"color":)" + rgba + "}}";
    const std::string entity = R"({"type":"object","properties":{"timestamp":)" + t +
                               R"(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)" + t +
                               R"(,"frame_locked":{"type":"boolean"},"metadata":{"type":"array","items":{"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}}},"lines":{"type":"array","items":)" +
                               line + R"(},"spheres":{"type":"array","items":)" + sphere + R"(}}})";
    return R"({"title":"foxglove.SceneUpdate","description":"An update to the entities displayed in a 3D scene","type":"object","properties":{"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":)" +
           t + R"(,"type":{"type":"integer"},"id":{"type":"string"}}}},"entities":{"type":"array","items":)" + entity + "}}}";
  }
  return std::nullopt;
}

std::string fix_topic(const std::string& vehicle_path, const std::string& source) {
  return "foxglove/" + vehicle_path + "/" + source + "/fix";
}

std::optional<std::pair<std::string, std::string>> split_sbnav_topic(const std::string& topic) {
  static const std::string kPrefix = "rt/sbnav/";
  if (topic.rfind(kPrefix, 0) != 0) return std::nullopt;
  const std::string rest = topic.substr(kPrefix.size());
  const auto slash = rest.rfind('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) return std::nullopt;
  return std::make_pair(rest.substr(0, slash), rest.substr(slash + 1));
}

bool feeds_derived(const std::string& t) {
  return t == "sbnav::msg::NavEstimate" || t == "sbnav::msg::GnssFix" || t == "sbnav::msg::GroundTruth" ||
         t == "sbnav::msg::AcousticRange" || t == "sbnav::msg::Health";
}

std::vector<DerivedMessage> Deriver::on_message(const std::string& topic, const std::string& type_name,
                                                const json& message) {
  try {
    if (type_name == "sbnav::msg::Health") return health(message);
    const auto parts = split_sbnav_topic(topic);
    if (!parts) return {};
    const std::string& vehicle = parts->first;
    if (type_name == "sbnav::msg::NavEstimate") return nav(vehicle, message);
    if (type_name == "sbnav::msg::GnssFix") return gnss(vehicle, message);
    if (type_name == "sbnav::msg::GroundTruth") return truth(vehicle, message);
    if (type_name == "sbnav::msg::AcousticRange") range(vehicle, message);
  } catch (const std::exception&) {
    ++rejected_;  // ill-typed fields, or a position the datum cannot convert
  }
  return {};
}

std::vector<DerivedMessage> Deriver::nav(const std::string& vehicle, const json& m) {
  const std::string est = str(m, "estimator");
  const std::int64_t t = int64(m, "stamp_ns");
  const double x = num(m, "x_m"), y = num(m, "y_m"), depth = num(m, "depth_m");
  const double cxx = num(m, "cov_xx_m2"), cxy = num(m, "cov_xy_m2"), cyy = num(m, "cov_yy_m2");
  if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("position not finite");
  Geodetic g = frame_.to_geodetic_2d({x, y});
  g.height_m = frame_.datum().height_m - (std::isfinite(depth) ? depth : 0.0);
  // ENU, row-major: east is the local y, north the local x.
  const json cov = json::array({cyy, cxy, 0.0, cxy, cxx, 0.0, 0.0, 0.0, 0.0});
  std::vector<DerivedMessage> out;
  out.push_back({fix_topic(vehicle, est), "foxglove.LocationFix",
                 location_fix(t, vehicle, g, cov, std::isfinite(cxx) && std::isfinite(cyy) ? 3 : 0)});

  const double z = std::isfinite(depth) ? depth : 0.0;
  json entity = {{"timestamp", stamp(t)}, {"frame_id", kSceneFrame}, {"id", vehicle + "/" + est},
                 {"lifetime", stamp(0)},  {"frame_locked", false},
                 {"metadata", json::array({{{"key", "estimator"}, {"value", est}}, {{"key", "vehicle"}, {"value", vehicle}}})}};
  json lines = json::array();
  // eq. (8)'s covariance as its 95 % ellipse: x = mean + sqrt(chi2) L [cos a, sin a], L L^T = P.
  if (std::isfinite(cxx) && std::isfinite(cxy) && std::isfinite(cyy) && cxx > 0.0 && cxx * cyy - cxy * cxy > 0.0) {
    const double l11 = std::sqrt(cxx), l21 = cxy / l11, l22 = std::sqrt(cyy - l21 * l21);
    const double k = std::sqrt(kChi2_95_2dof);
    json pts = json::array();
    for (int i = 0; i < kEllipsePoints; ++i) {
      const double a = 2.0 * M_PI * i / kEllipsePoints, c = std::cos(a), s = std::sin(a);
      pts.push_back(enu(x + k * l11 * c, y + k * (l21 * c + l22 * s), z));
    }
    lines.push_back({{"type", 1}, {"pose", identity_pose()}, {"thickness", 2.0}, {"scale_invariant", true},
                     {"points", pts}, {"color", estimator_color(est)}, {"colors", json::array()},
                     {"indices", json::array()}});
  }
  const auto rv = ranges_.find(vehicle);
  const auto last = m.find("last_range_stamp_ns");
  if (rv != ranges_.end() && last != m.end() && last->is_number_integer()) {
    const auto r = rv->second.find(last->get<std::int64_t>());
    if (r != rv->second.end()) {
      const bool accepted = m.value("last_range_accepted", false);
      lines.push_back({{"type", 2}, {"pose", identity_pose()}, {"thickness", accepted ? 1.0 : 2.0},
                       {"scale_invariant", true},
                       {"points", json::array({enu(r->second.beacon_x_m, r->second.beacon_y_m, r->second.beacon_z_m),
                                               enu(x, y, z)})},
                       {"color", accepted ? color(0.2, 0.8, 0.2, 0.8) : color(0.9, 0.1, 0.1, 1.0)},
                       {"colors", json::array()}, {"indices", json::array()}});
      entity["metadata"].push_back({{"key", "last_range"},
                                    {"value", accepted ? std::string("accepted")
                                                       : "rejected: " + m.value("last_range_reason", std::string())}});
    }
  }
  entity["lines"] = lines;
  entity["spheres"] = json::array({{{"pose", {{"position", enu(x, y, z)}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}},
                                    {"size", point(1.0, 1.0, 1.0)},
                                    {"color", estimator_color(est)}}});
  out.push_back({kSceneTopic, "foxglove.SceneUpdate", {{"deletions", json::array()}, {"entities", json::array({entity})}}});
  return out;
}

std::vector<DerivedMessage> Deriver::gnss(const std::string& vehicle, const json& m) {
  const std::int64_t t = int64(m, "stamp_ns");
  double lat = num(m, "lat_deg"), lon = num(m, "lon_deg");
  Geodetic g;
  if (std::isfinite(lat) && std::isfinite(lon)) {
    g = {lat, lon, num(m, "alt_m")};
  } else {  // a bag of a mission without a datum: the fix's local position through ours
    const double x = num(m, "x_m"), y = num(m, "y_m");
    if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("fix without a position");
    g = frame_.to_geodetic_2d({x, y});
  }
  const double s = num(m, "sigma_h_m");
  const bool known = std::isfinite(s) && s >= 0.0;
  const json cov = known ? json::array({s * s, 0.0, 0.0, 0.0, s * s, 0.0, 0.0, 0.0, 0.0}) : zero_cov();
  return {{fix_topic(vehicle, "gnss"), "foxglove.LocationFix", location_fix(t, vehicle, g, cov, known ? 2 : 0)}};
}

std::vector<DerivedMessage> Deriver::truth(const std::string& vehicle, const json& m) {
  const std::int64_t t = int64(m, "stamp_ns");
  const double x = num(m, "x_m"), y = num(m, "y_m"), depth = num(m, "depth_m");
  if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("position not finite");
  Geodetic g = frame_.to_geodetic_2d({x, y});
  g.height_m = frame_.datum().height_m - (std::isfinite(depth) ? depth : 0.0);
  return {{fix_topic(vehicle, "truth"), "foxglove.LocationFix", location_fix(t, vehicle, g, zero_cov(), 0)}};
}

void Deriver::range(const std::string& vehicle, const json& m) {
  if (int64(m, "status") != 0) return;  // only delivered ranges are drawn (0: a range, see the IDL)
  RangeSeen r{num(m, "beacon_x_m"), num(m, "beacon_y_m"), num(m, "beacon_z_m"), num(m, "range_m")};
  auto& seen = ranges_[vehicle];
  seen[int64(m, "stamp_ns")] = r;
  while (seen.size() > 16) seen.erase(seen.begin());
}

std::vector<DerivedMessage> Deriver::health(const json& m) {
  static const char* kNames[] = {"boot", "normal", "degraded", "error"};
  const std::string name = str(m, "component_name");
  const int state = static_cast<int>(int64(m, "state"));
  const auto it = health_state_.find(name);
  if (it != health_state_.end() && it->second == state) return {};
  const auto state_name = [&](int s) { return s >= 0 && s < 4 ? std::string(kNames[s]) : "state " + std::to_string(s); };
  std::string text = it == health_state_.end() ? name + ": " + state_name(state)
                                               : name + ": " + state_name(it->second) + " -> " + state_name(state);
  const std::string err = m.value("last_error", std::string());
  if (!err.empty()) text += " (" + err + ")";
  health_state_[name] = state;
  const int level = state == 3 ? 4 : state == 2 ? 3 : 2;  // error, warning, info
  return {{kLogTopic, "foxglove.Log",
           {{"timestamp", stamp(int64(m, "stamp_ns"))}, {"level", level}, {"message", text}, {"name", name},
            {"file", ""}, {"line", 0}}}};
}

}  // namespace sbnav::bridge
