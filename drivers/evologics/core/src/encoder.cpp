#include "sbnav/drivers/evologics/encoder.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "sbnav/drivers/common/text.hpp"

namespace sbnav::drivers::evologics {

namespace {

constexpr std::size_t kMaxSendImHeaderBytes = 32;  // "<len>,<dst>,noack," after AT*SENDIM,

void check_address(int address) {
  if (address < 1 || address > 255) {
    throw std::invalid_argument("evologics: address " + std::to_string(address) +
                                " outside 1..255");
  }
}

void check_data(std::string_view data) {
  if (data.size() > kMaxImBytes) {
    throw std::invalid_argument("evologics: instant message of " + std::to_string(data.size()) +
                                " bytes, the modem takes at most 64");
  }
}

std::string_view eol(LineEnding e) {
  switch (e) {
    case LineEnding::kLf:
      return "\n";
    case LineEnding::kCr:
      return "\r";
    case LineEnding::kCrLf:
      return "\r\n";
  }
  return "\n";
}

// Locale-free fixed-point text.
void append_fixed(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) throw std::invalid_argument("evologics: non-finite value to format");
  std::array<char, 64> buf{};
  const auto r =
      std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) throw std::invalid_argument("evologics: value too large to format");
  out.append(buf.data(), r.ptr);
}

void append_int(std::string& out, std::int64_t v) { out += std::to_string(v); }

std::string im_text(std::string_view name, const InstantMessage& im, int variant) {
  check_data(im.data);
  std::string s(name);
  s += ',';
  append_int(s, static_cast<std::int64_t>(im.data.size()));
  s += ',';
  append_int(s, im.source);
  s += ',';
  append_int(s, im.destination);
  s += ',';
  if (variant == 0) {
    s += im.ack ? "ack," : "noack,";
  } else if (variant == 1) {
    append_int(s, im.timestamp_us);
    s += ',';
  }
  append_int(s, im.duration_us);
  s += ',';
  append_int(s, im.rssi_db);
  s += ',';
  append_int(s, im.integrity);
  s += ',';
  append_fixed(s, im.velocity_mps, 4);
  s += ',';
  s.append(im.data.data(), im.data.size());
  return s;
}

}  // namespace

std::string encode_send_im(int destination, std::string_view data, bool ack,
                           const CommandFraming& framing) {
  check_address(destination);
  check_data(data);
  std::string s = framing.data_mode ? "+++" : "";
  s += "AT*SENDIM,";
  append_int(s, static_cast<std::int64_t>(data.size()));
  s += ',';
  append_int(s, destination);
  s += ack ? ",ack," : ",noack,";
  s.append(data.data(), data.size());
  s += eol(framing.eol);
  return s;
}

std::string encode_command(std::string_view command, const CommandFraming& framing) {
  if (command.substr(0, 2) != "AT" || !drivers::common::printable(command)) {
    throw std::invalid_argument("evologics: not an AT command: " + std::string(command));
  }
  std::string s = framing.data_mode ? "+++" : "";
  s.append(command.data(), command.size());
  s += eol(framing.eol);
  return s;
}

std::string frame_notification(std::string_view text, bool data_mode) {
  return frame_reply("AT", text, data_mode);
}

std::string frame_reply(std::string_view command, std::string_view text, bool data_mode) {
  std::string s;
  if (data_mode) {
    s = "+++";
    s.append(command.data(), command.size());
    s += ':';
    append_int(s, static_cast<std::int64_t>(text.size()));
    s += ':';
  }
  s.append(text.data(), text.size());
  s += "\r\n";
  return s;
}

std::string format_recvim(const InstantMessage& im) { return im_text("RECVIM", im, 0); }
std::string format_recvims(const InstantMessage& im) { return im_text("RECVIMS", im, 1); }
std::string format_recvpbm(const InstantMessage& im) { return im_text("RECVPBM", im, 2); }

std::string format_delivered_im(int destination) {
  check_address(destination);
  return "DELIVEREDIM," + std::to_string(destination);
}

std::string format_failed_im(int destination) {
  check_address(destination);
  return "FAILEDIM," + std::to_string(destination);
}

std::string format_usbllong(const UsblLong& u) {
  std::string s = "USBLLONG,";
  append_fixed(s, u.current_time_s, 6);
  s += ',';
  append_fixed(s, u.measurement_time_s, 6);
  s += ',';
  append_int(s, u.remote_address);
  for (const double v :
       {u.x_m, u.y_m, u.z_m, u.e_m, u.n_m, u.u_m, u.roll_rad, u.pitch_rad, u.yaw_rad}) {
    s += ',';
    append_fixed(s, v, 4);
  }
  s += ',';
  append_int(s, u.propagation_time_raw);
  s += ',';
  append_int(s, u.rssi_db);
  s += ',';
  append_int(s, u.integrity);
  s += ',';
  append_fixed(s, u.accuracy_m, 4);
  return s;
}

// --- CommandDecoder ---

void CommandDecoder::push(std::string_view bytes) {
  if (pos_ > 0) {
    buf_.erase(0, pos_);
    if (scan_.line == pos_) {  // the waiting line moves to the front with its scan
      scan_ = LineScan{0, scan_.keyword_end - pos_, scan_.line_end_from - pos_};
    } else {
      scan_ = LineScan{};
    }
    pos_ = 0;
  }
  counters_.bytes += bytes.size();
  buf_.append(bytes.data(), bytes.size());
}

bool CommandDecoder::next(Command& cmd) {
  while (true) {
    switch (step(cmd)) {
      case Step::kCommand:
        return true;
      case Step::kContinue:
        break;
      case Step::kNeedMore:
        if (pos_ == buf_.size()) {
          buf_.clear();
          pos_ = 0;
          scan_ = LineScan{};
        }
        return false;
    }
  }
}

CommandDecoder::Step CommandDecoder::skip(std::uint64_t& reason) {
  ++reason;
  skipping_ = true;
  return Step::kContinue;
}

CommandDecoder::Step CommandDecoder::step(Command& cmd) {
  const std::size_t n = buf_.size();
  if (skipping_) {
    const std::size_t e = buf_.find_first_of("\r\n", pos_);
    const std::size_t end = e == std::string::npos ? n : e + 1;
    counters_.discarded_bytes += end - pos_;
    pos_ = end;
    if (e == std::string::npos) return Step::kNeedMore;
    skipping_ = false;
    return Step::kContinue;
  }
  while (pos_ < n && (buf_[pos_] == '\r' || buf_[pos_] == '\n')) ++pos_;  // empty lines
  if (pos_ == n) return Step::kNeedMore;
  std::size_t p = pos_;
  const std::string_view plus("+++");
  const std::string_view head(buf_.data() + p, std::min<std::size_t>(3, n - p));
  bool data_mode = false;
  if (head == plus.substr(0, head.size())) {
    if (head.size() < 3) return Step::kNeedMore;
    data_mode = true;
    p += 3;
  }
  // A line that waited for more bytes is not scanned again from its start (fed one byte at a
  // time, a long line would cost its length squared).
  const bool resume = scan_.line == pos_;
  const std::size_t limit = std::min(n, pos_ + max_line_ + 1);
  std::size_t k = resume ? std::max(p, scan_.keyword_end) : p;
  while (k < limit && buf_[k] != ',' && buf_[k] != '\r' && buf_[k] != '\n') ++k;
  if (k == limit) {
    if (limit == n && n - pos_ <= max_line_) {
      scan_ = LineScan{pos_, k, k};
      return Step::kNeedMore;
    }
    return skip(counters_.line_too_long);
  }
  cmd = Command{};
  cmd.data_mode = data_mode;
  cmd.name = std::string_view(buf_.data() + p, k - p);
  if (cmd.name.substr(0, 2) != "AT" || !drivers::common::printable(cmd.name)) {
    return skip(counters_.bad_command);
  }
  if (cmd.name == "AT*SENDIM" && buf_[k] == ',') {
    // <len>,<dst>,<flag>, then <len> raw bytes.
    std::array<std::size_t, 3> comma{};
    std::size_t q = k + 1;
    for (std::size_t i = 0; i < 3; ++i) {
      while (q < n && buf_[q] != ',' && buf_[q] != '\r' && buf_[q] != '\n' &&
             q - k <= kMaxSendImHeaderBytes) {
        ++q;
      }
      if (q == n) return Step::kNeedMore;
      if (buf_[q] != ',') return skip(counters_.bad_command);
      comma[i] = q++;
    }
    std::int64_t len = 0;
    std::int64_t dst = 0;
    const std::string_view len_s(buf_.data() + k + 1, comma[0] - k - 1);
    const std::string_view dst_s(buf_.data() + comma[0] + 1, comma[1] - comma[0] - 1);
    const std::string_view flag(buf_.data() + comma[1] + 1, comma[2] - comma[1] - 1);
    if (!drivers::common::parse_int(len_s, len) || len < 0 || !drivers::common::parse_int(dst_s, dst) || dst < 1 ||
        dst > 255 || (flag != "ack" && flag != "noack")) {
      return skip(counters_.bad_command);
    }
    if (static_cast<std::size_t>(len) > kMaxImBytes) return skip(counters_.oversize_length);
    const std::size_t data_from = comma[2] + 1;
    const std::size_t data_end = data_from + static_cast<std::size_t>(len);
    if (n <= data_end) return Step::kNeedMore;
    if (buf_[data_end] != '\r' && buf_[data_end] != '\n') return skip(counters_.bad_terminator);
    cmd.args = std::string_view(buf_.data() + k + 1, data_end - k - 1);
    cmd.destination = static_cast<int>(dst);
    cmd.ack = flag == "ack";
    cmd.data = std::string_view(buf_.data() + data_from, static_cast<std::size_t>(len));
    pos_ = data_end + 1;
    ++counters_.commands;
    return Step::kCommand;
  }
  const std::size_t e = buf_.find_first_of("\r\n", resume ? std::max(k, scan_.line_end_from) : k);
  if (e == std::string::npos || e > pos_ + max_line_) {
    if (e == std::string::npos && n - pos_ <= max_line_) {
      scan_ = LineScan{pos_, k, n};
      return Step::kNeedMore;
    }
    return skip(counters_.line_too_long);
  }
  const std::string_view line(buf_.data() + pos_, e - pos_);
  if (!drivers::common::printable(line)) return skip(counters_.bad_command);
  if (k < e) cmd.args = std::string_view(buf_.data() + k + 1, e - k - 1);
  pos_ = e + 1;
  ++counters_.commands;
  return Step::kCommand;
}

}  // namespace sbnav::drivers::evologics
