/// @file
/// Reading the modem driver's parameters: link, addresses, timing, keys, datum and relay.

#include "modem_config.hpp"

#include <stdexcept>

namespace sbnav::drivers::evologics {

ModemConfig read_modem_config(runtime::dds::Params& p) {
  ModemConfig c;
  c.role = p.string("role", "vehicle",
                   "vehicle (AUV: pings every period_s, publishes AcousticRange) or beacon "
                   "(ASV: answers pings with its position from GnssFix)");
  if (c.role != "vehicle" && c.role != "beacon")
    throw runtime::dds::ParamError(p.source() + ": role must be vehicle or beacon, not '" + c.role + "'");
  c.vehicle_role = c.role == "vehicle";
  c.link.host = p.string("host", "127.0.0.1", "modem TCP host (ignored with device)");
  c.link.port = static_cast<int>(p.integer("port", 9200, 1, 65535, "modem TCP port"));
  c.link.device = p.string("device", "", "serial device instead of TCP (e.g. /dev/ttyUSB0)");
  c.link.baud = static_cast<unsigned>(
      p.integer("baud", 19200, 1200, 4'000'000, "serial baud rate (with device)"));
  c.link.backoff_initial_s =
      p.number("backoff_initial_s", 0.5, "s", 0.01, 600.0, "first reconnect delay");
  c.link.backoff_max_s =
      p.number("backoff_max_s", 10.0, "s", 0.01, 3600.0, "longest reconnect delay (doubling)");
  c.link.connect_timeout_s =
      p.number("connect_timeout_s", 5.0, "s", 0.01, 600.0, "TCP connect timeout");
  c.link.dead_peer_timeout_s =
      p.number("dead_peer_timeout_s", 10.0, "s", 0.0, 86400.0,
               "TCP: drop and reconnect a connection whose bytes stay unacknowledged (or "
               "whose keepalive probes go unanswered) this long; 0: off, else at least 1");
  if (c.link.dead_peer_timeout_s > 0.0 && c.link.dead_peer_timeout_s < 1.0)
    throw runtime::dds::ParamError(p.source() + ": dead_peer_timeout_s must be 0 (off) or at least 1 s");
  if (c.link.backoff_max_s < c.link.backoff_initial_s)
    throw runtime::dds::ParamError(p.source() + ": backoff_max_s < backoff_initial_s");
  c.vehicle = p.string("vehicle", "", "own vehicle name (topic prefix)", true);
  c.ns = p.string("ns", "", "topic namespace");
  c.own_address = static_cast<int>(p.integer("own_address", 1, 1, 254, "own acoustic address"));
  c.peer_address = static_cast<int>(
      p.integer("peer_address", 2, 1, 254, "acoustic address of the other modem"));
  if (c.own_address == c.peer_address)
    throw runtime::dds::ParamError(p.source() + ": own_address equals peer_address");
  c.beacon_id = static_cast<int>(
      p.integer("beacon_id", 1, 0, 1'000'000, "AcousticRange.beacon_id of the ranges"));
  c.period_s = p.number("period_s", 10.0, "s", 0.05, 3600.0,
                        "ranging cycle (vehicle role: a ping every period_s; beacon role: the "
                        "AUV's, which bounds the age of a ping it answers)");
  c.sound_speed_mps = p.number("sound_speed_mps", 1500.0, "m/s", 1300.0, 1700.0,
                              "sound speed that turns travel time into range");
  const std::string unit =
      p.string("time_unit", "us", "unit of the modem's AT?T answer: us or ms");
  if (unit != "us" && unit != "ms")
    throw runtime::dds::ParamError(p.source() + ": time_unit must be us or ms, not '" + unit + "'");
  c.reply_timeout_s = p.number("reply_timeout_s", 5.0, "s", 0.01, 3600.0,
                              "from the ping to the beacon's reply; at most period_s");
  if (c.vehicle_role && c.reply_timeout_s > c.period_s)
    throw runtime::dds::ParamError(p.source() + ": reply_timeout_s must not exceed period_s");
  const double query_timeout_s =
      p.number("query_timeout_s", 2.0, "s", 0.01, 600.0, "from AT?T to its answer");
  const double max_range_m =
      p.number("max_range_m", 10000.0, "m", 1.0, 100000.0, "longer ranges are implausible");
  const std::string psk = p.string(
      "psk_hex", "", "pre-shared key of the beacon packets, hex, at least 16 bytes", true);
  try {
    c.key.emplace(beacon_packet::Key::from_hex(psk));
  } catch (const std::invalid_argument& e) {
    throw runtime::dds::ParamError(p.source() + ": psk_hex: " + e.what());
  }
  c.beacon_vehicle =
      p.string("beacon_vehicle", "", "beacon role: the vehicle whose GnssFix gives the position",
               !c.vehicle_role);
  c.datum.lat_deg = p.number("datum_lat_deg", 0.0, "deg", -89.0, 89.0,
                            "latitude of the local NED origin (both roles: the same)");
  c.datum.lon_deg =
      p.number("datum_lon_deg", 0.0, "deg", -180.0, 180.0, "longitude of the local NED origin");
  c.transducer_depth_m = p.number("transducer_depth_m", 0.0, "m", -100.0, 12000.0,
                                 "beacon role: depth of the beacon's transducer");
  c.max_extrapolation_s = p.number("max_extrapolation_s", 2.0, "s", 0.0, 60.0,
                                  "beacon role: how far beyond the last fix to extrapolate");
  // One ranging period: a ping or a reply older than that belongs to a cycle that is over (the
  // vehicle has pinged again), so answering it would put an old position into a new range.
  c.max_packet_age_s =
      p.number("max_packet_age_s", c.period_s, "s", 0.0, 86400.0,
               "refuse packets older (or further ahead) than this by the sender's clock "
               "(pkt.stale, pkt.future); default period_s; 0: no check");
  c.relay_estimator = p.string("relay_estimator", "",
                              "vehicle role: the estimator (NavEstimate.estimator on "
                              "rt/sbnav/[ns/]<vehicle>/nav, e.g. ekf) whose latest estimate "
                              "each ping carries; empty: pings carry none");
  c.relay_max_age_s =
      p.number("relay_max_age_s", 60.0, "s", 0.0, 86400.0,
               "vehicle role: an estimate stamped more than this before (or after) the ping "
               "is not sent; 0: no check");
  c.relay_vehicle = p.string("relay_vehicle", "",
                            "beacon role: the AUV whose relayed estimates are published on "
                            "rt/sbnav/[ns/]<relay_vehicle>/nav_relay; empty: only counted");
  if (!c.vehicle_role && !c.relay_estimator.empty())
    throw runtime::dds::ParamError(p.source() +
                         ": relay_estimator is a vehicle-role parameter (the beacon relays with "
                         "relay_vehicle)");
  if (c.vehicle_role && !c.relay_vehicle.empty())
    throw runtime::dds::ParamError(p.source() +
                         ": relay_vehicle is a beacon-role parameter (the vehicle sends with "
                         "relay_estimator)");
  if (c.relay_estimator.size() > kEstimatorNameMax)
    throw runtime::dds::ParamError(p.source() + ": relay_estimator longer than " +
                         std::to_string(kEstimatorNameMax) +
                         " characters (NavEstimate.estimator is string<32>)");
  c.data_mode = p.boolean("data_mode", true, "the modem is in data mode (+++ framing)");
  c.stats_file = p.string("stats_file", "", "where to write counters at deactivation (JSON)");
  c.health_period_s =
      p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period");

  c.framing.data_mode = c.data_mode;
  c.framing.eol =
      c.link.device.empty() ? evologics::LineEnding::kLf : evologics::LineEnding::kCr;
  c.decoder.data_mode = c.data_mode;
  c.decoder.propagation_time_unit =
      unit == "ms" ? evologics::TimeUnit::kMilliseconds : evologics::TimeUnit::kMicroseconds;
  c.ranging.beacon_address = c.peer_address;
  c.ranging.sound_speed_mps = c.sound_speed_mps;
  c.ranging.cycle_timeout_ns = to_ns(c.reply_timeout_s);
  c.ranging.query_timeout_ns = to_ns(query_timeout_s);
  c.ranging.max_range_m = max_range_m;
  c.ranging.framing = c.framing;
  return c;
}

}  // namespace sbnav::drivers::evologics
