#pragma once
/// @file
/// Ranges corrected for the sound speed along their path. A modem converts travel time to range
/// with one fixed speed; the water has a profile c(z). With the profile known (a CTD cast, or the
/// mission's file), the range an estimator sees is
///
///     D_corr = D_measured * c_eff(z_auv, z_beacon) / c_assumed
///
/// with c_eff the harmonic mean of c along the straight path (SoundSpeedProfile::effective_mps),
/// and its sigma scaled by the same factor. The bank applies it per estimator, before
/// Estimator::update, so that every estimator type gets it without knowing about it.
///
/// Profiles arriving during a mission (the SoundSpeedProfile topic) replace the configured one
/// from their stamp on: the profile a range is corrected with depends on the range's stamp
/// only, never on when the profile arrived, so a replay reproduces the run bit for bit as long
/// as every profile came before the ranges it covers were applied (a later one is counted late).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/range_model.hpp"
#include "sbnav/estimator/sound_speed.hpp"

namespace sbnav::yaml {
class Section;
}

namespace sbnav::estimator {

/// An estimator's sound speed settings (keys of its `range_model`).
struct SoundSpeedConfig {
  /// The speed the ranges were computed with: the modem's setting.
  double assumed_mps = 1500.0;
  /// The profile from the start; null for `sound_speed_profile: ctd` (no correction until the
  /// first profile from the topic).
  std::shared_ptr<const SoundSpeedProfile> profile;
};

/// Reads `range_model`'s `sound_speed_assumed_mps` and `sound_speed_profile` (a CSV file
/// relative to the document, a list of {depth_m, c_mps}, or `ctd`). Absent profile: nullopt
/// (and an assumed speed without a profile is an error: it would change nothing). Errors throw
/// yaml::SchemaError with file:line.
std::optional<SoundSpeedConfig> read_sound_speed(yaml::Section& range_model);

/// `key` of `s` as a profile: a CSV file name (relative to the document `s` is from) or a list
/// of {depth_m, c_mps}. The mission's acoustic.sound_speed_profile is read with it too.
SoundSpeedProfile read_profile(yaml::Section& s, const std::string& key);

/// The profiles that came from the topic, by the stamp they apply from.
class ProfileTimeline {
 public:
  /// Takes the profile of points (depth_m[i], c_mps[i]) from `stamp_ns` on (a profile of the
  /// same stamp is replaced). Returns why it is refused (empty, lengths differ, depths not
  /// increasing, non-finite or absurd values), or "" when taken.
  std::string add(std::int64_t stamp_ns, const std::vector<double>& depth_m,
                  const std::vector<double>& c_mps);
  /// The last profile stamped at or before `t_ns`; null when none.
  const SoundSpeedProfile* at(std::int64_t t_ns) const;
  bool empty() const { return by_stamp_.empty(); }

 private:
  std::map<std::int64_t, std::shared_ptr<const SoundSpeedProfile>> by_stamp_;
};

/// Corrects `obs` (range and sigma, the sigma already from the estimator's range model) with
/// the profile in force: `topic` when not null, else the configured one; unchanged when there
/// is neither. `z_auv_m` is the AUV depth at the range's stamp.
void correct_for_sound_speed(const SoundSpeedConfig& c, const SoundSpeedProfile* topic,
                             double z_auv_m, RangeObs& obs);

}  // namespace sbnav::estimator
