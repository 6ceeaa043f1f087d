#include "journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace sbnav::sim {
namespace {

std::string sys_error(const std::string& what, const std::string& path) {
  return path + ": " + what + ": " + std::strerror(errno);
}

void put_double(std::string& out, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " %a", v);
  out += buf;
}

/// A state name as one field: bytes other than [A-Za-z0-9_.-] as %XX (names come from the
/// estimators, over DDS: any byte may be in them).
std::string escape_name(const std::string& n) {
  std::string out;
  for (unsigned char c : n) {
    if (std::isalnum(c) || c == '_' || c == '.' || c == '-') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out.empty() ? "%" : out;  // "%" alone: the empty name
}

std::string unescape_name(const std::string& f) {
  if (f == "%") return "";
  std::string out;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i] != '%') {
      out += f[i];
      continue;
    }
    if (i + 2 >= f.size() || !std::isxdigit(static_cast<unsigned char>(f[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(f[i + 2])))
      throw JournalError("bad escape in state name '" + f + "'");
    out += static_cast<char>(std::stoi(f.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

/// Splits on single spaces; every field must be non-empty.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t sp = line.find(' ', start);
    f.push_back(line.substr(start, sp == std::string::npos ? std::string::npos : sp - start));
    if (sp == std::string::npos) break;
    start = sp + 1;
  }
  return f;
}

double to_double(const std::string& s) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno == ERANGE) throw JournalError("not a number: '" + s + "'");
  return v;
}

std::int64_t to_int(const std::string& s, std::int64_t lo, std::int64_t hi) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    throw JournalError("not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: '" + s + "'");
  return v;
}

JournalRecord parse(const std::string& line) {
  const auto f = fields(line);
  JournalRecord r;
  if (f.empty() || (f[0] != "E" && f[0] != "S")) throw JournalError("unknown record");
  // An estimate with extra states has " X <n> (name value sigma)*" before its ";".
  const bool with_extra = f[0] == "E" && f.size() >= 14 && f[11] == "X";
  if ((f[0] == "E" && f.size() != 12 && !with_extra) || (f[0] == "S" && f.size() != 5))
    throw JournalError("expected " + std::string(f[0] == "E" ? "12" : "5") + " fields, got " + std::to_string(f.size()));
  r.auv = static_cast<std::size_t>(to_int(f[1], 0, 1 << 20));
  r.estimator = f[2];
  if (r.estimator.empty()) throw JournalError("no estimator name");
  r.t_ns = to_int(f[3], INT64_MIN, INT64_MAX);
  if (f[0] == "S") {
    r.restart = to_int(f[4], 0, 1) == 1;
    return r;
  }
  estimator::Estimate e;
  e.estimator = r.estimator;
  e.stamp_ns = r.t_ns;
  e.x_m = {to_double(f[4]), to_double(f[5])};
  const double xy = to_double(f[7]);
  e.p_m2 << to_double(f[6]), xy, xy, to_double(f[8]);
  e.n_eff = to_double(f[9]);
  e.initialised = to_int(f[10], 0, 1) == 1;
  std::size_t end = 11;
  if (with_extra) {
    const auto n = static_cast<std::size_t>(to_int(f[12], 1, 64));
    if (f.size() != 14 + 3 * n) throw JournalError("expected " + std::to_string(14 + 3 * n) + " fields, got " + std::to_string(f.size()));
    for (std::size_t i = 0; i < n; ++i)
      e.extra.push_back({unescape_name(f[13 + 3 * i]), to_double(f[14 + 3 * i]), to_double(f[15 + 3 * i])});
    end = 13 + 3 * n;
  }
  if (f[end] != ";") throw JournalError("record not terminated");
  r.estimate = e;
  return r;
}

}  // namespace

Journal::Journal(std::string path, std::string mission, std::uint64_t seed, std::string world)
    : path_(std::move(path)), mission_(std::move(mission)), world_(std::move(world)), seed_(seed) {}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Journal::header() const {
  return "sbnav-sim-journal 1 " + mission_ + " " + std::to_string(seed_) + " " + world_;
}

void Journal::create() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw JournalError(sys_error("cannot create the journal", path_));
  const std::string h = header() + "\n";
  if (::write(fd_, h.data(), h.size()) != static_cast<ssize_t>(h.size()))
    throw JournalError(sys_error("cannot write the journal", path_));
}

void Journal::open_append() {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw JournalError(sys_error("cannot open the journal", path_));
}

std::deque<JournalRecord> Journal::resume() {
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    create();
    return {};
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::deque<JournalRecord> out;
  std::size_t pos = 0, good_end = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // cut short by the kill: dropped below
    const std::string line = text.substr(pos, nl - pos);
    ++line_no;
    if (line_no == 1) {
      if (line != header())
        throw JournalError(path_ + ": a journal of another run ('" + line + "', expected '" + header() + "')");
    } else {
      try {
        out.push_back(parse(line));
      } catch (const JournalError& e) {
        throw JournalError(path_ + ":" + std::to_string(line_no) + ": " + e.what());
      }
    }
    pos = nl + 1;
    good_end = pos;
  }
  if (line_no == 0) {  // empty, or the header itself was cut
    create();
    return {};
  }
  if (good_end < text.size() && ::truncate(path_.c_str(), static_cast<off_t>(good_end)) != 0)
    throw JournalError(sys_error("cannot cut the partial last record", path_));
  open_append();
  return out;
}

void Journal::append(const JournalRecord& r) {
  if (fd_ < 0) throw JournalError(path_ + ": journal not open");
  if (r.estimator.empty() || r.estimator.find_first_of(" \n\t") != std::string::npos)
    throw JournalError(path_ + ": estimator name '" + r.estimator + "' cannot be journaled");
  std::string line;
  line.reserve(160);
  line += r.estimate ? "E " : "S ";
  line += std::to_string(r.auv) + " " + r.estimator + " " + std::to_string(r.t_ns);
  if (r.estimate) {
    const estimator::Estimate& e = *r.estimate;
    put_double(line, e.x_m.x());
    put_double(line, e.x_m.y());
    put_double(line, e.p_m2(0, 0));
    put_double(line, e.p_m2(0, 1));
    put_double(line, e.p_m2(1, 1));
    put_double(line, e.n_eff);
    line += e.initialised ? " 1" : " 0";
    if (!e.extra.empty()) {
      line += " X " + std::to_string(e.extra.size());
      for (const auto& x : e.extra) {
        line += " " + escape_name(x.name);
        put_double(line, x.value);
        put_double(line, x.sigma);
      }
    }
    line += " ;";
  } else {
    line += r.restart ? " 1" : " 0";
  }
  line += "\n";
  // One write: a kill leaves a whole record or a cut last line, which resume() drops.
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size())) throw JournalError(sys_error("cannot append to the journal", path_));
}

}  // namespace sbnav::sim
