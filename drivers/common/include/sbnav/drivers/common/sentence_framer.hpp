#pragma once
/// @file
/// Incremental framer for line-oriented ASCII protocols whose sentences begin with a start
/// character (NMEA '$', RDI PD6 ':') and end at CR or LF. Feed it bytes as they arrive, in any
/// split; it hands out each sentence, and each run of bytes outside a sentence, as a fragment
/// with what was wrong with it. It never interprets content: the protocol decides whether a
/// sentence cut short by the next start character (run together), too long or holding bad
/// bytes (NUL, non-ASCII) is still usable.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sbnav::drivers::common {

struct FramerConfig {
  char start = '$';
  std::size_t max_length = 128;  ///< bytes from the start character up to the terminator
  char comment = '\0';           ///< lines beginning with it are skipped ('\0': none)
};

struct Fragment {
  enum class Kind { kSentence, kGarbage };
  Kind kind = Kind::kSentence;
  /// From the start character (included) up to the terminator (excluded); at most max_length
  /// bytes. Valid only during the callback.
  std::string_view text;
  bool interrupted = false;   ///< ended by the next start character, not by CR or LF
  bool too_long = false;      ///< longer than max_length: `text` holds its first max_length bytes
  bool bad_bytes = false;     ///< held a NUL or a byte outside printable ASCII
  bool unterminated = false;  ///< handed out by flush() at the end of the input
};

struct FramerCounters {
  std::uint64_t bytes = 0;
  std::uint64_t sentences = 0;      ///< sentence fragments handed out
  std::uint64_t garbage = 0;        ///< garbage fragments handed out (whitespace-only runs are not)
  std::uint64_t comment_lines = 0;  ///< lines skipped as comments
};

class SentenceFramer {
 public:
  explicit SentenceFramer(FramerConfig cfg = {}) : cfg_(cfg) { cur_.reserve(cfg_.max_length); }

  /// Consumes `bytes`; calls `on_fragment(const Fragment&)` for each fragment completed.
  template <typename F>
  void feed(std::string_view bytes, F&& on_fragment) {
    counters_.bytes += bytes.size();
    for (const char c : bytes) {
      if (c == '\r' || c == '\n') {
        if (state_ != State::kComment) emit(on_fragment, false, false);
        state_ = State::kLineStart;
        continue;
      }
      if (state_ == State::kComment) continue;
      if (c == cfg_.start) {
        emit(on_fragment, state_ == State::kSentence, false);
        state_ = State::kSentence;
        append(c);
        continue;
      }
      if (state_ == State::kLineStart && cfg_.comment != '\0' && c == cfg_.comment) {
        ++counters_.comment_lines;
        state_ = State::kComment;
        continue;
      }
      if (state_ == State::kLineStart) state_ = State::kGarbage;
      append(c);
    }
  }

  /// End of input: hands out a sentence or garbage still waiting for its terminator.
  template <typename F>
  void flush(F&& on_fragment) {
    if (state_ != State::kComment) emit(on_fragment, false, true);
    state_ = State::kLineStart;
  }

  /// Forgets any partial fragment (after a reconnect).
  void reset() {
    clear();
    state_ = State::kLineStart;
  }

  const FramerCounters& counters() const { return counters_; }

 private:
  enum class State { kLineStart, kSentence, kGarbage, kComment };

  void append(char c) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u > 0x7E) bad_bytes_ = true;
    if (u != ' ' && c != '\t') blank_ = false;
    if (cur_.size() < cfg_.max_length) {
      cur_.push_back(c);
    } else {
      too_long_ = true;
    }
  }

  template <typename F>
  void emit(F& on_fragment, bool interrupted, bool unterminated) {
    const bool sentence = state_ == State::kSentence;
    const bool garbage = state_ == State::kGarbage && !blank_;
    if (sentence || garbage) {
      Fragment f;
      f.kind = sentence ? Fragment::Kind::kSentence : Fragment::Kind::kGarbage;
      f.text = std::string_view(cur_);
      f.interrupted = interrupted;
      f.too_long = too_long_;
      f.bad_bytes = bad_bytes_;
      f.unterminated = unterminated;
      ++(sentence ? counters_.sentences : counters_.garbage);
      on_fragment(static_cast<const Fragment&>(f));
    }
    clear();
  }

  void clear() {
    cur_.clear();
    too_long_ = false;
    bad_bytes_ = false;
    blank_ = true;
  }

  FramerConfig cfg_;
  State state_ = State::kLineStart;
  std::string cur_;
  bool too_long_ = false;
  bool bad_bytes_ = false;
  bool blank_ = true;
  FramerCounters counters_;
};

}  // namespace sbnav::drivers::common
