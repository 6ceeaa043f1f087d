// `bag recover` for MCAP bags: rebuilds a valid, indexed bag from one cut short by a crash
// (kill -9, power loss) or with a corrupt tail.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace sbnav::recorder::mcap {

struct RecoverReport {
  uint64_t input_size_bytes = 0;
  uint64_t output_size_bytes = 0;
  bool input_intact = false;  // nothing was damaged: the output is a lossless copy
  uint64_t messages_kept = 0;
  uint64_t chunks_kept = 0;
  uint64_t chunks_dropped = 0;  // complete but corrupt (CRC, decompression, bad records)
  uint64_t channels_kept = 0;
  uint64_t schemas_kept = 0;
  uint64_t metadata_kept = 0;
  uint64_t attachments_kept = 0;
  // Input bytes not carried over: corrupt chunks plus everything from the point where the
  // records stop making sense (a regenerated summary does not count as dropped).
  uint64_t bytes_dropped = 0;
  std::optional<uint64_t> damage_offset;  // where the first damage starts
  std::string damage;                     // what it is
  std::vector<std::string> notes;         // every chunk or record dropped, and why
};

// Linear scan of `in`, which may be truncated anywhere or have a corrupt tail: keeps every
// complete, CRC-valid chunk and every complete record before the damage and writes a valid,
// fully indexed bag to `out` (a different path). Throws BagError when `in` is not MCAP at
// all or `out` cannot be written.
RecoverReport recover(const std::string& in, const std::string& out);
// The same from and to memory (tests, fuzzing); records and chunks larger than
// `max_chunk_bytes` count as damage.
RecoverReport recover_memory(const uint8_t* data, std::size_t size, std::vector<uint8_t>& out,
                             uint64_t max_chunk_bytes = uint64_t{4} << 30);

std::string format_recover_report(const RecoverReport& report);
nlohmann::json to_json(const RecoverReport& report);

}  // namespace sbnav::recorder::mcap
