#include "sbnav/common/yaml_schema.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

namespace sbnav::yaml {
namespace {
std::string describe(const Limits& l) {
  std::ostringstream os;
  if (l.hi == std::numeric_limits<double>::infinity()) {
    os << (l.lo_open ? "> " : ">= ") << l.lo;
  } else if (l.lo == -std::numeric_limits<double>::infinity()) {
    os << "<= " << l.hi;
  } else {
    os << "in " << (l.lo_open ? "(" : "[") << l.lo << ", " << l.hi << "]";
  }
  return os.str();
}
bool absent(const YAML::Node& n) { return !n.IsDefined() || n.IsNull(); }
}  // namespace

YAML::Node parse(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << source << ":" << (e.mark.line + 1) << ":" << (e.mark.column + 1)
       << ": YAML syntax error: " << e.msg;
    throw SchemaError(os.str());
  }
}

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SchemaError(path + ": cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Section::Section(YAML::Node node, std::string path, const std::string* source,
                 const std::string& what)
    : node_(std::move(node)), path_(std::move(path)), source_(source) {
  if (!node_.IsMap()) fail(node_, path_.empty() ? what + " must be a YAML map" : "must be a map");
}

void Section::fail(const YAML::Node& at, const std::string& msg) const {
  fail_at(at.Mark(), path_, msg);
}

void Section::fail_key(const std::string& key, const std::string& msg) const {
  const YAML::Node n = node_[key];
  fail_at(n.IsDefined() && !n.IsNull() ? n.Mark() : key_mark(key), join(key), msg);
}

YAML::Mark Section::mark() const {
  const YAML::Mark m = node_.Mark();
  return m.is_null() ? absent_at_ : m;
}

YAML::Mark Section::key_mark(const std::string& key) const {
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first.Mark();
  return mark();
}

void Section::fail_at(const YAML::Mark& m, const std::string& key, const std::string& msg) const {
  std::ostringstream os;
  os << *source_ << ":" << (m.line + 1) << ":" << (m.column + 1) << ": '"
     << (key.empty() ? "<top>" : key) << "': " << msg;
  throw SchemaError(os.str());
}

std::string Section::join(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool Section::has(const std::string& key) const { return !absent(node_[key]); }

YAML::Node Section::take(const std::string& key) {
  used_.insert(key);
  return node_[key];
}

double Section::number(const std::string& key, double def, Limits lim, bool required) {
  const YAML::Node n = take(key);
  if (absent(n)) {
    if (required) fail_key(key, "required key is missing");
    return def;
  }
  return check_number(n, join(key), lim);
}

double Section::check_number(const YAML::Node& n, const std::string& key, Limits lim) const {
  if (!n.IsScalar()) fail_at(n.Mark(), key, "must be a number");
  const std::string& s = n.Scalar();
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail_at(n.Mark(), key, "must be a number, got '" + s + "'");
  }
  if (std::isnan(v)) fail_at(n.Mark(), key, "NaN is not a valid value");
  if (!std::isfinite(v)) fail_at(n.Mark(), key, "must be finite, got '" + s + "'");
  const bool below = lim.lo_open ? !(v > lim.lo) : !(v >= lim.lo);
  if (below || v > lim.hi) fail_at(n.Mark(), key, "value " + s + " out of range: must be " + describe(lim));
  return v;
}

std::int64_t Section::integer(const std::string& key, std::int64_t def, std::int64_t lo,
                              std::int64_t hi) {
  const YAML::Node n = take(key);
  if (absent(n)) return def;
  if (!n.IsScalar()) fail_key(key, "must be an integer");
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail_key(key, "must be an integer, got '" + n.Scalar() + "'");
  }
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range: must be in [" << lo << ", " << hi << "]";
    fail_key(key, os.str());
  }
  return v;
}

bool Section::boolean(const std::string& key, bool def) {
  const YAML::Node n = take(key);
  if (absent(n)) return def;
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail_key(key, "must be true or false, got '" + (n.IsScalar() ? n.Scalar() : "?") + "'");
  }
}

std::string Section::string(const std::string& key, const std::string& def, bool required) {
  const YAML::Node n = take(key);
  if (absent(n)) {
    if (required) fail_key(key, "required key is missing");
    return def;
  }
  if (!n.IsScalar()) fail_key(key, "must be a string");
  return n.Scalar();
}

std::string Section::choice(const std::string& key, const std::string& def,
                            const std::vector<std::string>& allowed) {
  const std::string v = string(key, def);
  std::string list;
  for (const auto& a : allowed) {
    if (a == v) return v;
    list += (list.empty() ? "" : ", ") + a;
  }
  fail_key(key, "'" + v + "' is not one of: " + list);
}

Section Section::section(const std::string& key) {
  const YAML::Node n = take(key);
  if (absent(n)) {
    // An absent (or null) section reads as an empty map; its errors point at the key when it
    // is written as `key:` or `key: ~`, else at the map that should have held it.
    Section empty(YAML::Node(YAML::NodeType::Map), join(key), source_);
    empty.absent_at_ = key_mark(key);
    return empty;
  }
  if (!n.IsMap()) fail_key(key, "must be a map");
  return Section(n, join(key), source_);
}

std::vector<Section> Section::sections(const std::string& key, bool required) {
  const YAML::Node n = take(key);
  std::vector<Section> out;
  if (absent(n)) {
    if (required) fail_key(key, "required key is missing");
    return out;
  }
  if (!n.IsSequence()) fail_key(key, "must be a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = join(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) fail_at(n[i].Mark(), k, "must be a map");
    out.emplace_back(n[i], k, source_);
  }
  return out;
}

void Section::done() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k)) fail_at(kv.first.Mark(), join(k), "unknown key");
  }
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

}  // namespace sbnav::yaml
