#pragma once
// A bag's tracks as a render::Scene: the CLI is the one place that knows both sbnav's message
// types and the renderer.
//
// Topics are `rt/sbnav/[<world>/]<vehicle>/<stream>`. A vehicle with nav, dvl or range topics
// is an AUV, one with only gnss / truth a beacon. Missions simulated per estimator (the paper's
// way) have one world per filter, each with its own copy of the vehicles: the renderer gets one
// AUV with the truth and DR of the first world and each filter from the world named after it
// (else the first world that has it); beacons keep their world in the name ("pf/asv1").

#include <string>

#include "sbnav/recorder/storage/storage.hpp"
#include "sbnav/render/render.hpp"

namespace sbnav::cli {

/// Reads every track of `reader` (decoding nav, truth, gnss and range topics only). Topics
/// that are missing or empty become warnings in the scene.
render::Scene scene_from_bag(recorder::storage::Reader& reader, const std::string& fallback_name);

/// Adds `more` (another host's bag of the same mission) to `into`: per vehicle, the truth,
/// estimates, GNSS fixes and ranges that `into` lacks; beacons it does not have. What both
/// have stays `into`'s (the first bag wins) and is named in a warning.
void merge_scene(render::Scene& into, render::Scene more);

/// Vehicles stamp with UTC, simulations with mission time. A scene whose earliest stamp is an
/// absolute time (after 1971) is shifted so that it starts at 0, and a warning names the UTC
/// of that 0; a mission-time scene is left alone. Returns the shift (ns).
std::int64_t rebase_absolute_times(render::Scene& scene);

}  // namespace sbnav::cli
