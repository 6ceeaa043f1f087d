#pragma once
/// @file
/// Byte encoders for the EvoLogics S2C AT interface, both directions: the commands the driver
/// sends to the modem, and the notifications and replies the modem sends (for the emulator).
/// Instant-message data is raw bytes (up to 64): commas, CR, LF and NUL are sent as they are,
/// the modem takes `<len>` bytes.
///
/// Invalid arguments (an address outside 1..254, data longer than 64 bytes) throw
/// std::invalid_argument: they are the caller's error, never the peer's.

#include <cstdint>
#include <string>
#include <string_view>

#include "sbnav/drivers/evologics/decoder.hpp"

namespace sbnav::drivers::evologics {

/// Maximum instant-message payload of the S2C modems.
inline constexpr std::size_t kMaxImBytes = 64;

/// How the modem expects input lines to end: LF over TCP, CR over serial.
enum class LineEnding { kLf, kCr, kCrLf };

struct CommandFraming {
  bool data_mode = true;  ///< prefix commands with `+++` (needed in data mode)
  LineEnding eol = LineEnding::kLf;
};

/// `AT*SENDIM,<len>,<destination>,ack|noack,<data>` with its framing.
std::string encode_send_im(int destination, std::string_view data, bool ack,
                           const CommandFraming& framing);

/// Any command without arguments or with them already formatted: `AT?T`, `AT&V`, `ATO`.
std::string encode_command(std::string_view command, const CommandFraming& framing);

// --- The modem's side (emulator) ---

/// Data mode: `+++AT:<len>:<text>\r\n`; command mode: `<text>\r\n`.
std::string frame_notification(std::string_view text, bool data_mode);

/// Data mode: `+++<command>:<len>:<text>\r\n`; command mode: `<text>\r\n`. Multi-line replies
/// (AT&V, AT?P) in command mode end with an empty line: pass their text with the line ends.
std::string frame_reply(std::string_view command, std::string_view text, bool data_mode);

/// The notification texts, without framing.
std::string format_recvim(const InstantMessage& im);   ///< uses every field but timestamp_us
std::string format_recvims(const InstantMessage& im);  ///< uses every field but ack
std::string format_recvpbm(const InstantMessage& im);  ///< uses neither ack nor timestamp_us
std::string format_delivered_im(int destination);
std::string format_failed_im(int destination);
/// USBLLONG with `propagation_time_raw` as the time field.
std::string format_usbllong(const UsblLong& u);

// --- The modem's input (emulator) ---

/// A command as the modem receives it.
struct Command {
  std::string_view name;   ///< "AT*SENDIM", "AT?T", "ATO", ... (up to the first ',')
  std::string_view args;   ///< everything after the first ',' (AT*SENDIM: up to the data)
  bool data_mode = false;  ///< had the `+++` prefix
  // AT*SENDIM only:
  int destination = 0;
  bool ack = false;
  std::string_view data;  ///< exactly `<len>` raw bytes
};

struct CommandCounters {
  std::uint64_t bytes = 0;
  std::uint64_t commands = 0;
  std::uint64_t bad_command = 0;      ///< not `AT...`, or AT*SENDIM fields that do not parse
  std::uint64_t oversize_length = 0;  ///< AT*SENDIM `<len>` above 64
  std::uint64_t bad_terminator = 0;   ///< AT*SENDIM data not followed by a line end
  std::uint64_t line_too_long = 0;
  std::uint64_t discarded_bytes = 0;

  template <typename F>
  void for_each(F&& f) const {
    f("bytes", bytes);
    f("commands", commands);
    f("bad_command", bad_command);
    f("oversize_length", oversize_length);
    f("bad_terminator", bad_terminator);
    f("line_too_long", line_too_long);
    f("discarded_bytes", discarded_bytes);
  }
};

/// Incremental decoder of the commands a host writes to the modem (the emulator's input):
/// lines ending with LF, CR or CRLF, optionally prefixed with `+++`; AT*SENDIM takes its
/// `<len>` data bytes by length. Views stay valid until the next push()/next()/feed().
class CommandDecoder {
 public:
  explicit CommandDecoder(std::size_t max_line_bytes = 256) : max_line_(max_line_bytes) {}

  void push(std::string_view bytes);
  bool next(Command& cmd);

  template <typename F>
  void feed(std::string_view bytes, F&& on_command) {
    push(bytes);
    Command c;
    while (next(c)) on_command(static_cast<const Command&>(c));
  }

  const CommandCounters& counters() const { return counters_; }

 private:
  enum class Step { kCommand, kContinue, kNeedMore };
  Step step(Command& cmd);
  Step skip(std::uint64_t& reason);

  std::size_t max_line_;
  std::string buf_;
  std::size_t pos_ = 0;
  bool skipping_ = false;
  // How far the line starting at `line` was scanned while it waited for more bytes, so that
  // it is not scanned again from its start (indices into buf_).
  struct LineScan {
    std::size_t line = std::string::npos;
    std::size_t keyword_end = 0;    // [line + prefix, keyword_end) holds no ',', CR or LF
    std::size_t line_end_from = 0;  // [keyword_end, line_end_from) holds no CR or LF
  };
  LineScan scan_;
  CommandCounters counters_;
};

}  // namespace sbnav::drivers::evologics
