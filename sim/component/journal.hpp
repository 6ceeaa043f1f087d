#pragma once
/// @file
/// The simulator's journal: every answer a world got from its estimators over DDS (an
/// estimate, or an instant skipped because an estimator process was replaced), one line each,
/// appended with one write(2) as it is received, so that a simulator killed with SIGKILL loses
/// nothing it had acted on.
///
/// A restarted simulator replays the mission silently up to the journal's end, feeding the
/// world the journaled answers instead of waiting for them (the simulation is deterministic:
/// same mission, same seed, same draws), and publishes again from there. The estimators drop
/// the samples they already had (FusionEstimator counts them as repeated) and re-send their
/// last instant to the new reader, so the mission ends with the numbers of an unbroken run.
///
/// Format (text, one record per line; doubles as C99 hexadecimal floats, exact):
///   sbnav-sim-journal 1 <mission> <seed> <world>
///   E <auv> <estimator> <t_ns> <x_m> <y_m> <pxx_m2> <pxy_m2> <pyy_m2> <n_eff> <initialised>
///   S <auv> <estimator> <t_ns> <restart>      (skipped; restart 1: a new estimator process)
/// A last line without its newline (killed mid-write) is dropped and cut off the file.

#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>

#include "sbnav/estimator/bank.hpp"

namespace sbnav::sim {

class JournalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JournalRecord {
  std::size_t auv = 0;
  std::string estimator;
  std::int64_t t_ns = 0;  ///< mission time
  std::optional<estimator::Estimate> estimate;  ///< empty: skipped
  bool restart = false;  ///< skipped because a new estimator process matched
};

class Journal {
 public:
  /// Identity of the run: a journal of another mission, seed or world is refused.
  Journal(std::string path, std::string mission, std::uint64_t seed, std::string world);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Starts a new journal (an existing file is replaced).
  void create();
  /// Reads an existing journal (JournalError on a foreign or corrupt one) and opens it for
  /// appending; returns the records to replay, in order. A missing file gives none.
  std::deque<JournalRecord> resume();
  /// Appends one record (one write(2); JournalError if it fails).
  void append(const JournalRecord& r);

  const std::string& path() const { return path_; }

 private:
  std::string header() const;
  void open_append();
  std::string path_, mission_, world_;
  std::uint64_t seed_;
  int fd_ = -1;
};

}  // namespace sbnav::sim
