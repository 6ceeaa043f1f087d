#include "sbnav/drivers/evologics/decoder.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "sbnav/drivers/common/text.hpp"

namespace sbnav::drivers::evologics {

using drivers::common::parse_double;
using drivers::common::parse_int;
using drivers::common::trim;

namespace {

constexpr std::size_t kMaxCommandBytes = 32;    // `<cmd>` of a data-mode frame
constexpr std::size_t kMaxLengthDigits = 5;     // `<len>`
constexpr std::size_t kMaxImHeaderBytes = 160;  // RECVIM... up to the comma before the data

// Notifications of the S2C interface that sbnav recognises but does not use.
constexpr std::array<std::string_view, 27> kOtherNotifications = {
    "RECVSTART",    "RECVEND",    "RECVFAILED",   "RECVNOISE",   "SENDSTART",    "SENDEND",
    "BITRATE",      "SRCLEVEL",   "PHYON",        "PHYOFF",      "USBLANGLES",   "USBLPHYD",
    "USBLPHYP",     "CANCELEDIM", "CANCELLEDIM",  "CANCELEDIMS", "CANCELLEDIMS", "CANCELEDPBM",
    "CANCELLEDPBM", "EXPIREDIMS", "DELIVEREDIMS", "FAILEDIMS",   "SENTIMS",      "DELIVERED",
    "FAILED",       "DROPCNT",    "RADDR"};

bool is_other_notification(std::string_view name) {
  for (const auto n : kOtherNotifications) {
    if (n == name) return true;
  }
  return false;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool multiline_command(std::string_view command) { return command == "AT&V" || command == "AT?P"; }

bool to_int(std::string_view s, int& out) {
  std::int64_t v = 0;
  if (!parse_int(trim(s), v) || v < -2147483647 || v > 2147483647) return false;
  out = static_cast<int>(v);
  return true;
}

bool to_int64(std::string_view s, std::int64_t& out) { return parse_int(trim(s), out); }

bool to_double(std::string_view s, double& out) { return parse_double(trim(s), out); }

// The first `count` comma-separated fields of `text` into `out`, the rest (which may hold
// commas) into `rest`. False if `text` has fewer than `count` commas.
bool split_header(std::string_view text, std::size_t count, std::string_view* out,
                  std::string_view& rest) {
  std::size_t from = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t at = text.find(',', from);
    if (at == std::string_view::npos) return false;
    out[i] = text.substr(from, at - from);
    from = at + 1;
  }
  rest = text.substr(from);
  return true;
}

}  // namespace

double to_seconds(std::int64_t value, TimeUnit unit) {
  return static_cast<double>(value) * (unit == TimeUnit::kMicroseconds ? 1e-6 : 1e-3);
}

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kRecvIm:
      return "RECVIM";
    case EventKind::kRecvIms:
      return "RECVIMS";
    case EventKind::kRecvPbm:
      return "RECVPBM";
    case EventKind::kDeliveredIm:
      return "DELIVEREDIM";
    case EventKind::kFailedIm:
      return "FAILEDIM";
    case EventKind::kPropagationTime:
      return "propagation_time";
    case EventKind::kOk:
      return "OK";
    case EventKind::kError:
      return "ERROR";
    case EventKind::kBusy:
      return "BUSY";
    case EventKind::kUsblLong:
      return "USBLLONG";
    case EventKind::kMultipath:
      return "multipath";
    case EventKind::kReply:
      return "reply";
    case EventKind::kOtherNotification:
      return "other_notification";
    case EventKind::kUnknown:
      return "unknown";
  }
  return "?";
}

Decoder::Decoder(DecoderConfig cfg) : cfg_(cfg) {}

void Decoder::push(std::string_view bytes) {
  if (pos_ > 0) {
    buf_.erase(0, pos_);
    if (scan_.line == pos_) {  // the waiting line moves to the front with its scan
      scan_ = LineScan{0, scan_.keyword_end - pos_, scan_.newline_from - pos_};
    } else {
      scan_ = LineScan{};
    }
    pos_ = 0;
  }
  counters_.bytes += bytes.size();
  buf_.append(bytes.data(), bytes.size());
}

void Decoder::expect_reply(std::string_view command) {
  pending_.assign(command.data(), command.size());
  multiline_ = multiline_command(command);
  reply_text_.clear();
}

void Decoder::reset() {
  buf_.clear();
  pos_ = 0;
  scan_ = LineScan{};
  skipping_line_ = false;
  pending_.clear();
  multiline_ = false;
  reply_text_.clear();
}

bool Decoder::next(Event& ev) {
  while (true) {
    switch (step(ev)) {
      case Step::kEvent:
        return true;
      case Step::kContinue:
        break;
      case Step::kNeedMore:
        if (pos_ > 0 && pos_ == buf_.size()) {
          buf_.clear();
          pos_ = 0;
          scan_ = LineScan{};
        }
        return false;
    }
  }
}

Decoder::Step Decoder::step(Event& ev) {
  const std::size_t n = buf_.size();
  if (pos_ >= n) return Step::kNeedMore;
  if (skipping_line_) {
    const std::size_t nl = buf_.find('\n', pos_);
    const std::size_t end = nl == std::string::npos ? n : nl + 1;
    counters_.discarded_bytes += end - pos_;
    pos_ = end;
    if (nl == std::string::npos) return Step::kNeedMore;
    skipping_line_ = false;
    return Step::kContinue;
  }
  // A `+++` frame, or the start of one at the end of the buffer.
  const std::size_t avail = n - pos_;
  const std::string_view head(buf_.data() + pos_, avail < 3 ? avail : 3);
  if (head == std::string_view("+++").substr(0, head.size())) {
    if (head.size() < 3) return Step::kNeedMore;
    return frame(ev);
  }
  if (cfg_.data_mode) {
    // Not a frame here: stray bytes up to the next candidate.
    std::size_t plus = buf_.find('+', pos_ + 1);
    if (plus == std::string::npos) plus = n;
    counters_.stray_bytes += plus - pos_;
    pos_ = plus;
    return plus == n ? Step::kNeedMore : Step::kContinue;
  }
  return line(ev);
}

Decoder::Step Decoder::reject_frame(std::uint64_t& reason) {
  ++reason;
  // Resynchronise just after the `+++` that started the bad frame: a good frame may begin
  // inside what its wrong header claimed as payload. In command mode the rest of the line
  // goes with it.
  counters_.discarded_bytes += 3;
  pos_ += 3;
  if (!cfg_.data_mode) skipping_line_ = true;
  return Step::kContinue;
}

Decoder::Step Decoder::frame(Event& ev) {
  const std::size_t n = buf_.size();
  std::size_t p = pos_ + 3;
  if (p == n) return Step::kNeedMore;
  if (buf_[p] == '+') {  // "++++": the first one is not part of the frame
    ++counters_.stray_bytes;
    ++pos_;
    return Step::kContinue;
  }
  // <cmd>
  const std::size_t cmd_from = p;
  while (p < n && buf_[p] != ':') {
    const auto u = static_cast<unsigned char>(buf_[p]);
    if (u <= 0x20 || u > 0x7E || p - cmd_from >= kMaxCommandBytes) {
      return reject_frame(counters_.bad_header);
    }
    ++p;
  }
  if (p == n) return Step::kNeedMore;
  if (p == cmd_from) return reject_frame(counters_.bad_header);
  const std::string_view cmd(buf_.data() + cmd_from, p - cmd_from);
  ++p;
  // <len>
  const std::size_t len_from = p;
  std::size_t len = 0;
  while (p < n && buf_[p] != ':') {
    const char c = buf_[p];
    if (c < '0' || c > '9' || p - len_from >= kMaxLengthDigits) {
      return reject_frame(counters_.bad_header);
    }
    len = len * 10 + static_cast<std::size_t>(c - '0');
    ++p;
  }
  if (p == n) return Step::kNeedMore;
  if (p == len_from) return reject_frame(counters_.bad_header);
  if (len > cfg_.max_payload_bytes) return reject_frame(counters_.oversize_length);
  ++p;
  // <payload> CRLF (a bare LF is accepted too)
  if (n - p < len + 1) return Step::kNeedMore;
  std::size_t end = p + len;
  if (buf_[end] == '\r') {
    if (end + 1 == n) return Step::kNeedMore;
    if (buf_[end + 1] != '\n') return reject_frame(counters_.bad_terminator);
    end += 2;
  } else if (buf_[end] == '\n') {
    end += 1;
  } else {
    return reject_frame(counters_.bad_terminator);
  }
  const std::string_view payload(buf_.data() + p, len);
  const std::size_t frame_bytes = end - pos_;
  pos_ = end;
  ++counters_.frames;
  const bool ok = cmd == "AT" ? notification(payload, true, ev) : reply(cmd, payload, true, ev);
  if (!ok) counters_.discarded_bytes += frame_bytes;
  return ok ? Step::kEvent : Step::kContinue;
}

void Decoder::skip_line(std::uint64_t& reason, std::size_t from) {
  ++reason;
  pos_ = from;
  skipping_line_ = true;
}

Decoder::Step Decoder::line(Event& ev) {
  const std::size_t n = buf_.size();
  const char c = buf_[pos_];
  if (c == '\n' || c == '\r') {
    // An empty line (or a lone CR): the end of a multi-line reply.
    std::size_t end = pos_ + 1;
    if (c == '\r') {
      if (end == n) return Step::kNeedMore;
      if (buf_[end] == '\n') ++end;
    }
    pos_ = end;
    if (multiline_ && !reply_text_.empty()) {
      reply_cmd_ = pending_;
      pending_.clear();
      multiline_ = false;
      ++counters_.lines;
      return reply(reply_cmd_, reply_text_, false, ev) ? Step::kEvent : Step::kContinue;
    }
    return Step::kContinue;
  }
  // The keyword decides whether the line carries `<len>` raw bytes.
  // A line that waited for more bytes is not scanned again from its start: what was scanned
  // of it is remembered (fed one byte at a time, a long line would cost its length squared).
  const bool resume = scan_.line == pos_;
  const std::size_t limit = std::min(n, pos_ + cfg_.max_line_bytes + 1);
  std::size_t k = resume ? scan_.keyword_end : pos_;
  while (k < limit && buf_[k] != ',' && buf_[k] != '\n' && buf_[k] != '\r') ++k;
  if (k == limit) {
    if (limit == n && n - pos_ <= cfg_.max_line_bytes) {
      scan_ = LineScan{pos_, k, k};
      return Step::kNeedMore;
    }
    skip_line(counters_.line_too_long, pos_);
    return Step::kContinue;
  }
  if (buf_[k] == ',') {
    const std::string_view kw(buf_.data() + pos_, k - pos_);
    if (kw == "RECVIM" || kw == "RECVIMS") return binary_line(k, 9, ev);
    if (kw == "RECVPBM") return binary_line(k, 8, ev);
  }
  const std::size_t nl = buf_.find('\n', resume ? std::max(k, scan_.newline_from) : k);
  if (nl == std::string::npos || nl > pos_ + cfg_.max_line_bytes + 1) {
    if (nl == std::string::npos && n - pos_ <= cfg_.max_line_bytes + 1) {
      scan_ = LineScan{pos_, k, n};
      return Step::kNeedMore;
    }
    skip_line(counters_.line_too_long, pos_);
    return Step::kContinue;
  }
  std::size_t end = nl;
  if (end > pos_ && buf_[end - 1] == '\r') --end;
  const std::string_view text(buf_.data() + pos_, end - pos_);
  const std::size_t line_bytes = nl + 1 - pos_;
  pos_ = nl + 1;
  if (!drivers::common::printable(text)) {
    ++counters_.bad_characters;
    counters_.discarded_bytes += line_bytes;
    return Step::kContinue;
  }
  ++counters_.lines;
  if (text_line(text, ev)) return Step::kEvent;
  counters_.discarded_bytes += line_bytes;
  return Step::kContinue;
}

Decoder::Step Decoder::binary_line(std::size_t keyword_end, std::size_t header_commas, Event& ev) {
  const std::size_t n = buf_.size();
  std::size_t commas = 1;
  std::size_t p = keyword_end + 1;
  std::size_t len_end = 0;
  while (commas < header_commas) {
    if (p == n) {
      if (p - pos_ > kMaxImHeaderBytes) break;
      return Step::kNeedMore;
    }
    const char c = buf_[p];
    if (c == '\n' || c == '\r' || p - pos_ > kMaxImHeaderBytes) break;
    if (c == ',') {
      ++commas;
      if (commas == 2) len_end = p;
    }
    ++p;
  }
  if (commas < header_commas) {
    skip_line(counters_.bad_fields, pos_);
    return Step::kContinue;
  }
  std::int64_t len = 0;
  if (!to_int64(std::string_view(buf_.data() + keyword_end + 1, len_end - keyword_end - 1), len) ||
      len < 0) {
    skip_line(counters_.bad_fields, pos_);
    return Step::kContinue;
  }
  if (static_cast<std::uint64_t>(len) > cfg_.max_im_bytes) {
    skip_line(counters_.oversize_length, pos_);
    return Step::kContinue;
  }
  const std::size_t data_end = p + static_cast<std::size_t>(len);
  if (n <= data_end) return Step::kNeedMore;
  std::size_t end = data_end;
  if (buf_[end] == '\r') {
    if (end + 1 == n) return Step::kNeedMore;
    if (buf_[end + 1] != '\n') {
      skip_line(counters_.bad_terminator, p);
      return Step::kContinue;
    }
    end += 2;
  } else if (buf_[end] == '\n') {
    end += 1;
  } else {
    skip_line(counters_.bad_terminator, p);
    return Step::kContinue;
  }
  const std::string_view text(buf_.data() + pos_, data_end - pos_);
  const std::size_t line_bytes = end - pos_;
  pos_ = end;
  ++counters_.lines;
  if (notification(text, false, ev)) return Step::kEvent;
  counters_.discarded_bytes += line_bytes;
  return Step::kContinue;
}

bool Decoder::text_line(std::string_view text, Event& ev) {
  const std::string_view kw = text.substr(0, text.find(','));
  const bool known =
      kw == "DELIVEREDIM" || kw == "FAILEDIM" || kw == "USBLLONG" || is_other_notification(kw);
  if (known) return notification(text, false, ev);
  const bool status = text == "OK" || starts_with(text, "ERROR") || starts_with(text, "BUSY");
  if (status || (!pending_.empty() && !multiline_)) {
    reply_cmd_ = pending_;
    pending_.clear();
    multiline_ = false;
    reply_text_.clear();
    return reply(reply_cmd_, text, false, ev);
  }
  if (multiline_) {
    if (reply_text_.size() + text.size() + 1 > cfg_.max_payload_bytes) {
      ++counters_.oversize_length;
      pending_.clear();
      multiline_ = false;
      reply_text_.clear();
      return false;
    }
    reply_text_.append(text.data(), text.size());
    reply_text_.push_back('\n');
    return false;
  }
  return notification(text, false, ev);
}

bool Decoder::accept(Event& /*ev*/) {
  ++counters_.events;
  return true;
}

bool Decoder::notification(std::string_view text, bool framed, Event& ev) {
  ev = Event{};
  ev.framed = framed;
  ev.text = text;
  const std::size_t comma = text.find(',');
  ev.name = text.substr(0, comma);
  const std::string_view name = ev.name;
  std::array<std::string_view, 17> f{};
  std::string_view rest;

  if (name == "RECVIM" || name == "RECVIMS" || name == "RECVPBM") {
    const bool pbm = name == "RECVPBM";
    const std::size_t header = pbm ? 8 : 9;
    if (!split_header(text, header, f.data(), rest)) {
      ++counters_.bad_fields;
      return false;
    }
    std::int64_t len = 0;
    InstantMessage& im = ev.im;
    std::size_t i = 4;
    bool ok =
        to_int64(f[1], len) && len >= 0 && to_int(f[2], im.source) && to_int(f[3], im.destination);
    if (ok && name == "RECVIM") {
      const std::string_view flag = trim(f[i++]);
      ok = flag == "ack" || flag == "noack";
      im.ack = flag == "ack";
    } else if (ok && name == "RECVIMS") {
      ok = to_int64(f[i++], im.timestamp_us);
    }
    ok = ok && to_int64(f[i], im.duration_us) && to_int(f[i + 1], im.rssi_db) &&
         to_int(f[i + 2], im.integrity) && to_double(f[i + 3], im.velocity_mps);
    if (!ok) {
      ++counters_.bad_fields;
      return false;
    }
    if (static_cast<std::uint64_t>(len) > cfg_.max_im_bytes) {
      ++counters_.oversize_length;
      return false;
    }
    if (rest.size() != static_cast<std::size_t>(len)) {
      ++counters_.length_mismatch;
      return false;
    }
    im.data = rest;
    ev.kind =
        name == "RECVIM" ? EventKind::kRecvIm : (pbm ? EventKind::kRecvPbm : EventKind::kRecvIms);
    return accept(ev);
  }
  if (name == "DELIVEREDIM" || name == "FAILEDIM") {
    const std::size_t count = drivers::common::split(text, ',', f.data(), f.size());
    if (count != 2 || !to_int(f[1], ev.address)) {
      ++counters_.bad_fields;
      return false;
    }
    ev.kind = name == "FAILEDIM" ? EventKind::kFailedIm : EventKind::kDeliveredIm;
    return accept(ev);
  }
  if (name == "USBLLONG") {
    const std::size_t count = drivers::common::split(text, ',', f.data(), f.size());
    UsblLong& u = ev.usbl;
    double prop = 0.0;
    const bool ok =
        count == 17 && to_double(f[1], u.current_time_s) && to_double(f[2], u.measurement_time_s) &&
        to_int(f[3], u.remote_address) && to_double(f[4], u.x_m) && to_double(f[5], u.y_m) &&
        to_double(f[6], u.z_m) && to_double(f[7], u.e_m) && to_double(f[8], u.n_m) &&
        to_double(f[9], u.u_m) && to_double(f[10], u.roll_rad) && to_double(f[11], u.pitch_rad) &&
        to_double(f[12], u.yaw_rad) && to_double(f[13], prop) && prop >= 0.0 && prop < 9.0e15 &&
        to_int(f[14], u.rssi_db) && to_int(f[15], u.integrity) && to_double(f[16], u.accuracy_m);
    if (!ok) {
      ++counters_.bad_fields;
      return false;
    }
    u.propagation_time_raw = static_cast<std::int64_t>(std::llround(prop));
    u.propagation_time_s = prop * to_seconds(1, cfg_.propagation_time_unit);
    ev.kind = EventKind::kUsblLong;
    return accept(ev);
  }
  if (is_other_notification(name)) {
    ++counters_.other_notifications;
    ev.kind = EventKind::kOtherNotification;
    return accept(ev);
  }
  if (!framed && !drivers::common::printable(text)) {
    ++counters_.bad_characters;
    return false;
  }
  ++counters_.unknown;
  ev.kind = EventKind::kUnknown;
  ev.name = {};
  return accept(ev);
}

bool Decoder::reply(std::string_view command, std::string_view text, bool framed, Event& ev) {
  if (framed && command == pending_) {
    pending_.clear();
    multiline_ = false;
  }
  ev = Event{};
  ev.framed = framed;
  ev.command = command;
  ev.text = text;
  if (text == "OK") {
    ev.kind = EventKind::kOk;
    return accept(ev);
  }
  if (starts_with(text, "ERROR")) {
    ev.kind = EventKind::kError;
    return accept(ev);
  }
  if (starts_with(text, "BUSY")) {
    ev.kind = EventKind::kBusy;
    return accept(ev);
  }
  if (command == "AT?T") {
    std::int64_t v = 0;
    if (!to_int64(text, v) || v < 0) {
      ++counters_.bad_fields;
      return false;
    }
    ev.kind = EventKind::kPropagationTime;
    ev.propagation_time_raw = v;
    ev.propagation_time_s = to_seconds(v, cfg_.propagation_time_unit);
    return accept(ev);
  }
  ev.kind = command == "AT?P" ? EventKind::kMultipath : EventKind::kReply;
  return accept(ev);
}

int parse_multipath(std::string_view text, MultipathRow* out, std::size_t max) {
  std::size_t rows = 0;
  while (!text.empty()) {
    const std::size_t eol = text.find_first_of("\r\n");
    const std::string_view row = trim(text.substr(0, eol));
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    if (row.empty()) continue;
    const std::size_t gap = row.find_first_of(" \t");
    if (gap == std::string_view::npos || rows == max) return -1;
    MultipathRow r;
    if (!parse_int(row.substr(0, gap), r.time) || !parse_int(trim(row.substr(gap)), r.level)) {
      return -1;
    }
    out[rows++] = r;
  }
  return static_cast<int>(rows);
}

}  // namespace sbnav::drivers::evologics
