#include "bag_messages.hpp"

#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <cmath>

namespace sbnav::cli {
namespace {

template <class Set>
void number(const nlohmann::json& j, const char* key, Set set) {
  if (const auto it = j.find(key); it != j.end()) set(recorder::schema::as_double(*it));
}

}  // namespace

BagMessages::BagMessages(const std::vector<recorder::storage::ChannelStats>& channels) {
  for (const auto& c : channels) schemas_[c.id] = c.channel.schema;
}

const recorder::schema::MessageDecoder* BagMessages::embedded(recorder::storage::ChannelId id) {
  auto it = decoders_.find(id);
  if (it == decoders_.end()) {
    std::unique_ptr<recorder::schema::MessageDecoder> d;
    const auto s = schemas_.find(id);
    if (s != schemas_.end() && s->second.encoding == "omgidl") {
      try {
        d = std::make_unique<recorder::schema::MessageDecoder>(s->second.data, s->second.name);
      } catch (const std::exception&) {
        // A schema that does not parse: the messages stay undecodable.
      }
    }
    it = decoders_.emplace(id, std::move(d)).first;
  }
  return it->second.get();
}

bool BagMessages::nav(const recorder::storage::MessageView& m, msg::NavEstimate& out) {
  if (cdr_.decode<msg::NavEstimate, msg::NavEstimatePubSubType>(m.data, m.size, out)) {
    if (out.extra().size() <= kMaxExtraStates) return true;
    ++over_bound_;
    return false;
  }
  const auto* d = embedded(m.channel);
  if (!d) return false;
  try {
    out = msg::NavEstimate();
    nav_from_json(d->decode(m.data, m.size), out);
  } catch (const std::exception&) {
    return false;
  }
  ++old_schema_;
  return true;
}

bool BagMessages::truth(const recorder::storage::MessageView& m, msg::GroundTruth& out) {
  if (cdr_.decode<msg::GroundTruth, msg::GroundTruthPubSubType>(m.data, m.size, out)) return true;
  const auto* d = embedded(m.channel);
  if (!d) return false;
  try {
    out = msg::GroundTruth();
    truth_from_json(d->decode(m.data, m.size), out);
  } catch (const std::exception&) {
    return false;
  }
  ++old_schema_;
  return true;
}

void nav_from_json(const nlohmann::json& j, msg::NavEstimate& m) {
  m.stamp_ns(j.at("stamp_ns").get<std::int64_t>());
  m.estimator(j.at("estimator").get<std::string>());
  number(j, "x_m", [&](double v) { m.x_m(v); });
  number(j, "y_m", [&](double v) { m.y_m(v); });
  number(j, "lat_deg", [&](double v) { m.lat_deg(v); });
  number(j, "lon_deg", [&](double v) { m.lon_deg(v); });
  number(j, "depth_m", [&](double v) { m.depth_m(v); });
  number(j, "cov_xx_m2", [&](double v) { m.cov_xx_m2(v); });
  number(j, "cov_xy_m2", [&](double v) { m.cov_xy_m2(v); });
  number(j, "cov_yy_m2", [&](double v) { m.cov_yy_m2(v); });
  number(j, "n_eff", [&](double v) { m.n_eff(v); });
  if (j.contains("initialised")) m.initialised(j.at("initialised").get<bool>());
  if (j.contains("ranges_accepted")) m.ranges_accepted(j.at("ranges_accepted").get<std::uint32_t>());
  if (j.contains("ranges_rejected")) m.ranges_rejected(j.at("ranges_rejected").get<std::uint32_t>());
  if (j.contains("last_range_stamp_ns")) m.last_range_stamp_ns(j.at("last_range_stamp_ns").get<std::int64_t>());
  if (j.contains("last_range_accepted")) m.last_range_accepted(j.at("last_range_accepted").get<bool>());
  if (j.contains("last_range_reason")) m.last_range_reason(j.at("last_range_reason").get<std::string>());
  m.last_range_innovation_m(std::nan(""));
  m.last_range_nis(std::nan(""));
  number(j, "last_range_innovation_m", [&](double v) { m.last_range_innovation_m(v); });
  number(j, "last_range_nis", [&](double v) { m.last_range_nis(v); });
  if (j.contains("extra")) {
    std::vector<msg::ExtraState> xs;
    for (const auto& x : j.at("extra")) {
      msg::ExtraState s;
      s.name(x.at("name").get<std::string>());
      s.value(recorder::schema::as_double(x.at("value")));
      s.sigma(recorder::schema::as_double(x.at("sigma")));
      xs.push_back(s);
    }
    m.extra(xs);
  }
}

void truth_from_json(const nlohmann::json& j, msg::GroundTruth& g) {
  const double none = std::nan("");
  g.stamp_ns(j.at("stamp_ns").get<std::int64_t>());
  g.speed_bias_mps(none);
  g.speed_scale(none);
  g.heading_bias_rad(none);
  g.current_n_mps(none);
  g.current_e_mps(none);
  g.range_scale(none);
  number(j, "x_m", [&](double v) { g.x_m(v); });
  number(j, "y_m", [&](double v) { g.y_m(v); });
  number(j, "depth_m", [&](double v) { g.depth_m(v); });
  number(j, "heading_rad", [&](double v) { g.heading_rad(v); });
  number(j, "speed_mps", [&](double v) { g.speed_mps(v); });
  number(j, "speed_bias_mps", [&](double v) { g.speed_bias_mps(v); });
  number(j, "speed_scale", [&](double v) { g.speed_scale(v); });
  number(j, "heading_bias_rad", [&](double v) { g.heading_bias_rad(v); });
  number(j, "current_n_mps", [&](double v) { g.current_n_mps(v); });
  number(j, "current_e_mps", [&](double v) { g.current_e_mps(v); });
  number(j, "range_scale", [&](double v) { g.range_scale(v); });
}

}  // namespace sbnav::cli
