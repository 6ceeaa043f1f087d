#pragma once
/// @file
/// The modem driver's parameters, for both roles, read once at configure.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "sbnav/drivers/beacon_packet/packet.hpp"
#include "sbnav/drivers/io/device_link.hpp"
#include "sbnav/drivers/evologics/decoder.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"
#include "sbnav/drivers/evologics/ranging.hpp"
#include "sbnav/common/local_frame.hpp"
#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::drivers::evologics {

/// NavEstimate.estimator is string<32>.
constexpr std::size_t kEstimatorNameMax = 32;

inline std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

struct ModemConfig {
  std::string role, vehicle, ns, beacon_vehicle, stats_file;
  std::string relay_estimator, relay_vehicle;
  double relay_max_age_s = 60.0;
  bool vehicle_role = true, data_mode = true;
  int own_address = 1, peer_address = 2, beacon_id = 1;
  double period_s = 10.0, sound_speed_mps = 1500.0, reply_timeout_s = 5.0;
  double transducer_depth_m = 0.0, max_extrapolation_s = 2.0;
  double max_packet_age_s = 10.0;  ///< default: period_s
  double health_period_s = 1.0;
  Geodetic datum;  ///< height 0: the modems work on the horizontal pair
  io::LinkConfig link;
  evologics::CommandFraming framing;
  evologics::DecoderConfig decoder;
  evologics::RangingConfig ranging;
  std::optional<beacon_packet::Key> key;
};

/// Declares and reads every parameter (both roles: one help text); throws runtime::dds::ParamError.
ModemConfig read_modem_config(runtime::dds::Params& p);

}  // namespace sbnav::drivers::evologics
