#pragma once
/// @file
/// Shards of a study (`sbnav sweep --shard K/N`, `sbnav sweep merge`): shard K of N runs the
/// runs r (run_ref order: grid point, then seed) with r mod N = K-1 (round robin, so that every
/// shard gets a share of each grid point) and writes them with the study's identity to
/// `shard-K-of-N.json`. Merging checks that the shards are one study, complete and without
/// repeats, and gives back every run in run order: the sweep.json of one unsharded run.

#include <nlohmann/json.hpp>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sbnav/sim/sweep.hpp"

namespace sbnav::sim {

/// A bad --shard argument, or shards that do not make one study (the message names them).
class ShardError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ShardSpec {
  std::size_t k = 1;  ///< 1-based
  std::size_t n = 1;
};

/// Parses "K/N" (1 <= K <= N). Throws ShardError.
ShardSpec parse_shard_arg(const std::string& arg);

/// The runs of shard `s` among `total_runs`, ascending.
std::vector<std::size_t> shard_runs(std::size_t total_runs, ShardSpec s);

/// "shard-K-of-N.json".
std::string shard_file_name(ShardSpec s);

/// SHA-256 of `text`, lower-case hex.
std::string sha256_hex(const std::string& text);

nlohmann::json study_id_json(const StudyId& id);
/// Throws ShardError naming `what` when `j` is not a study identity.
StudyId study_id_from_json(const nlohmann::json& j, const std::string& what);

/// A shard file's content: the identity, K and N, and each run with its summary.
nlohmann::json shard_json(const StudyId& id, ShardSpec s, const std::vector<std::size_t>& runs,
                          const std::vector<nlohmann::json>& summaries, double wall_s);

struct MergedStudy {
  StudyId id;
  std::vector<nlohmann::json> summaries;  ///< every run, in run order
  double wall_s = 0.0;                    ///< the sum of the shards' wall_s
};

/// Merges shard files given as (name, content). Throws ShardError naming the files that are
/// not shard files, that belong to another study (and in what they differ), shards given
/// twice, and the shards that are missing.
MergedStudy merge_shards(const std::vector<std::pair<std::string, nlohmann::json>>& shards);

}  // namespace sbnav::sim
