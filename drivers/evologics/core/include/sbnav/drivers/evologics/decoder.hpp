#pragma once
/// @file
/// Stream decoder for the output of an EvoLogics S2C modem (AT interface over TCP or serial).
///
/// Two framings, both handled whatever the configured mode:
/// - data mode: `+++<cmd>:<len>:<payload>\r\n`, `<cmd>` being `AT` for asynchronous
///   notifications and the command itself (`AT?T`, `AT*SENDIM`, ...) for replies; `<len>`
///   counts the payload bytes, which may hold commas, CR, LF or NUL. Bytes outside frames are
///   stray (acoustic burst data, line noise): counted and skipped up to the next `+++`.
/// - command mode: CRLF-terminated lines. RECVIM, RECVIMS and RECVPBM carry `<len>` raw data
///   bytes after their header fields, so their data is taken by length, not up to a newline.
///   Replies in command mode do not name their command; expect_reply() tells the decoder
///   which command was sent last, so that a bare `1234` is read as the answer to `AT?T`.
///
/// Feed bytes as they arrive (any split, down to one byte at a time) and pull events. Nothing
/// malformed becomes an event: every rejection is counted by reason in DecoderCounters, and
/// the decoder resynchronises on the next frame or line. Event views point into the decoder's
/// buffer: they stay valid until the next call of push(), next() or feed().

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sbnav::drivers::evologics {

/// Unit of the modem's propagation time (AT?T, USBLLONG). The S2C manual says AT?T answers in
/// milliseconds, but its own example (and the USBLLONG sample, whose time matches its X, Y, Z
/// at 1500 m/s) only fits microseconds: microseconds by default.
enum class TimeUnit { kMicroseconds, kMilliseconds };

double to_seconds(std::int64_t value, TimeUnit unit);

enum class EventKind : std::uint8_t {
  kRecvIm,             ///< instant message received: `im`
  kRecvIms,            ///< synchronous instant message received: `im` with timestamp_us
  kRecvPbm,            ///< piggy-back message received: `im`
  kDeliveredIm,        ///< `address` acknowledged our instant message
  kFailedIm,           ///< our instant message to `address` was not acknowledged
  kPropagationTime,    ///< answer to AT?T: `propagation_time_raw`, `propagation_time_s`
  kOk,                 ///< `command` accepted
  kError,              ///< `command` refused; `text` holds the modem's reason
  kBusy,               ///< `command` refused, modem busy; `text` holds the reason
  kUsblLong,           ///< USBL position fix: `usbl`
  kMultipath,          ///< answer to AT?P: `text` (see parse_multipath())
  kReply,              ///< any other answer: `command`, `text` (see for_each_setting())
  kOtherNotification,  ///< a documented notification sbnav does not use: `name`, `text`
  kUnknown,            ///< an unknown notification or unexpected line: `text`, raw
};

const char* to_string(EventKind kind);

/// Fields of RECVIM, RECVIMS and RECVPBM.
struct InstantMessage {
  int source = 0;
  int destination = 0;
  bool ack = false;               ///< RECVIM: sent with "ack"
  std::int64_t timestamp_us = 0;  ///< RECVIMS: the modem's reception timestamp
  std::int64_t duration_us = 0;
  int rssi_db = 0;
  int integrity = 0;
  double velocity_mps = 0.0;  ///< relative velocity, Doppler
  std::string_view data;      ///< exactly `<len>` raw bytes
};

/// USBLLONG: position of a remote modem in the USBL head's frame (x, y, z) and in local ENU
/// (e, n, u) with the attitude used.
struct UsblLong {
  double current_time_s = 0.0;
  double measurement_time_s = 0.0;
  int remote_address = 0;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double e_m = 0.0, n_m = 0.0, u_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  std::int64_t propagation_time_raw = 0;
  double propagation_time_s = 0.0;
  int rssi_db = 0;
  int integrity = 0;
  double accuracy_m = 0.0;
};

struct Event {
  EventKind kind = EventKind::kUnknown;
  bool framed = false;       ///< arrived in a data-mode `+++` frame
  std::string_view command;  ///< replies: the command answered ("AT?T"); may be empty
  std::string_view name;     ///< notifications: the keyword ("RECVIM", "SENDEND")
  std::string_view text;     ///< the notification or reply payload, without framing
  int address = 0;           ///< DELIVEREDIM / FAILEDIM
  std::int64_t propagation_time_raw = 0;
  double propagation_time_s = 0.0;
  InstantMessage im;
  UsblLong usbl;
};

struct DecoderConfig {
  /// Data mode: bytes outside `+++` frames are stray. Command mode: they are lines.
  bool data_mode = true;
  std::size_t max_payload_bytes = 1024;  ///< largest `<len>` of a data-mode frame
  std::size_t max_line_bytes = 1024;     ///< longest command-mode line
  std::size_t max_im_bytes = 64;         ///< largest `<len>` of RECVIM/RECVIMS/RECVPBM data
  TimeUnit propagation_time_unit = TimeUnit::kMicroseconds;
};

/// Why input was rejected, and how much was accepted. Rejected bytes are counted in
/// stray_bytes (data mode, outside frames) or discarded_bytes (rejected frames and lines).
struct DecoderCounters {
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;  ///< well-formed data-mode frames
  std::uint64_t lines = 0;   ///< well-formed command-mode lines
  std::uint64_t events = 0;
  std::uint64_t stray_bytes = 0;      ///< data mode: bytes outside frames
  std::uint64_t bad_header = 0;       ///< `+++` not followed by `<cmd>:<len>:`
  std::uint64_t oversize_length = 0;  ///< `<len>` above the configured maximum
  std::uint64_t bad_terminator = 0;   ///< `<len>` bytes not followed by CRLF: wrong length
  std::uint64_t line_too_long = 0;
  std::uint64_t bad_characters = 0;   ///< NUL or non-ASCII in a text line
  std::uint64_t bad_fields = 0;       ///< a known notification or reply whose fields do not parse
  std::uint64_t length_mismatch = 0;  ///< frame `<len>` and the message's own `<len>` disagree
  std::uint64_t unknown = 0;          ///< unknown notifications / unexpected lines (kUnknown)
  std::uint64_t other_notifications = 0;  ///< known but unused notifications
  std::uint64_t discarded_bytes = 0;      ///< bytes of rejected frames and lines

  /// Calls f(name, value) for every counter, for Health.
  template <typename F>
  void for_each(F&& f) const {
    f("bytes", bytes);
    f("frames", frames);
    f("lines", lines);
    f("events", events);
    f("stray_bytes", stray_bytes);
    f("bad_header", bad_header);
    f("oversize_length", oversize_length);
    f("bad_terminator", bad_terminator);
    f("line_too_long", line_too_long);
    f("bad_characters", bad_characters);
    f("bad_fields", bad_fields);
    f("length_mismatch", length_mismatch);
    f("unknown", unknown);
    f("other_notifications", other_notifications);
    f("discarded_bytes", discarded_bytes);
  }
};

class Decoder {
 public:
  explicit Decoder(DecoderConfig cfg = {});

  /// Appends received bytes. Invalidates the views of the last event.
  void push(std::string_view bytes);

  /// The next complete event, if any. Invalidates the views of the previous event.
  bool next(Event& ev);

  /// push(), then calls on_event(const Event&) for every event now complete.
  template <typename F>
  void feed(std::string_view bytes, F&& on_event) {
    push(bytes);
    Event ev;
    while (next(ev)) on_event(static_cast<const Event&>(ev));
  }

  /// Command mode: the command just sent ("AT?T", "AT*SENDIM", "AT&V", ...), whose reply
  /// will come as a bare line. Multi-line replies (AT&V, AT?P) end at an empty line.
  void expect_reply(std::string_view command);

  void set_data_mode(bool data_mode) { cfg_.data_mode = data_mode; }
  bool data_mode() const { return cfg_.data_mode; }

  /// Forgets buffered bytes and any expected reply (after a reconnect).
  void reset();

  const DecoderCounters& counters() const { return counters_; }
  const DecoderConfig& config() const { return cfg_; }

 private:
  enum class Step { kEvent, kContinue, kNeedMore };

  Step step(Event& ev);
  Step frame(Event& ev);
  Step line(Event& ev);
  Step binary_line(std::size_t keyword_end, std::size_t header_commas, Event& ev);
  Step reject_frame(std::uint64_t& reason);
  void skip_line(std::uint64_t& reason, std::size_t from);
  bool text_line(std::string_view text, Event& ev);
  bool notification(std::string_view text, bool framed, Event& ev);
  bool reply(std::string_view command, std::string_view text, bool framed, Event& ev);
  bool accept(Event& ev);

  DecoderConfig cfg_;
  std::string buf_;
  std::size_t pos_ = 0;
  bool skipping_line_ = false;
  std::string pending_;     // command mode: the command whose reply is awaited
  bool multiline_ = false;  // pending_ answers with lines up to an empty line
  std::string reply_text_;  // multi-line reply collected so far
  std::string reply_cmd_;   // its command, kept while the event is out
  // Command mode: how far the line starting at `line` was scanned while it waited for more
  // bytes, so that it is not scanned again from its start (indices into buf_).
  struct LineScan {
    std::size_t line = std::string::npos;
    std::size_t keyword_end = 0;   // [line, keyword_end) holds no ',', CR or LF
    std::size_t newline_from = 0;  // [keyword_end, newline_from) holds no LF
  };
  LineScan scan_;
  DecoderCounters counters_;
};

/// One row of the AT?P answer: `<time> <level>` (the manual calls the columns the multipath
/// timeline and the signal integrity of each path).
struct MultipathRow {
  std::int64_t time = 0;
  std::int64_t level = 0;
};

/// Parses the AT?P answer text into `out` (at most `max` rows). Returns the number of rows, or
/// -1 if a row does not parse or there are more than `max`.
int parse_multipath(std::string_view text, MultipathRow* out, std::size_t max);

/// Calls f(key, value) for every `Key: value` line of an AT&V answer (CR, LF or CRLF lines).
/// Returns false, after the lines before it, at the first non-empty line without ": ".
template <typename F>
bool for_each_setting(std::string_view text, F&& f) {
  while (!text.empty()) {
    const std::size_t eol = text.find_first_of("\r\n");
    const std::string_view row = text.substr(0, eol);
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    if (row.empty()) continue;
    const std::size_t colon = row.find(": ");
    if (colon == std::string_view::npos) return false;
    f(row.substr(0, colon), row.substr(colon + 2));
  }
  return true;
}

}  // namespace sbnav::drivers::evologics
