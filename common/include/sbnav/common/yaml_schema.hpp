#pragma once
/// @file
/// Declared-schema reading of YAML files (missions, launch files): yaml-cpp parses; Section
/// adds what it lacks: every key read with its type and range, messages with file, line,
/// column and dotted key, and unknown keys reported instead of ignored.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::yaml {

class SchemaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Allowed interval of a number; `lo_open` excludes the lower bound.
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
};
inline constexpr Limits kPositive{0.0, std::numeric_limits<double>::infinity(), true};
inline constexpr Limits kNonNegative{0.0, std::numeric_limits<double>::infinity(), false};
inline constexpr Limits kFraction{0.0, 1.0, false};

/// Parses `text`; a syntax error becomes a SchemaError naming `source`, line and column.
YAML::Node parse(const std::string& text, const std::string& source);
/// The whole file at `path`; `what` names it in the error ("mission file").
std::string read_file(const std::string& path, const std::string& what);

/// Parses `text` and reads it with `read(root)`, turning every schema or yaml-cpp error into
/// an `Error` (the caller's own exception type) that names `source`, line and column.
template <class Error, class Read>
auto read_document(const std::string& text, const std::string& source, Read&& read) {
  try {
    return read(parse(text, source));
  } catch (const SchemaError& e) {
    throw Error(e.what());
  } catch (const YAML::Exception& e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

/// The text of the file at `path`, or an `Error` saying it cannot be opened.
template <class Error>
std::string read_file_or(const std::string& path, const std::string& what) {
  try {
    return read_file(path, what);
  } catch (const SchemaError& e) {
    throw Error(e.what());
  }
}

/// A YAML map with its dotted path; remembers the keys read so the rest can be reported.
class Section {
 public:
  /// `what` describes the document in the error when the top level is not a map.
  Section(YAML::Node node, std::string path, const std::string* source,
          const std::string& what = "document");

  [[noreturn]] void fail(const YAML::Node& at, const std::string& msg) const;
  [[noreturn]] void fail_key(const std::string& key, const std::string& msg) const;
  [[noreturn]] void fail_at(const YAML::Mark& m, const std::string& key,
                            const std::string& msg) const;

  std::string join(const std::string& key) const;
  bool has(const std::string& key) const;
  /// Marks `key` as read and returns its node (possibly undefined).
  YAML::Node take(const std::string& key);

  double number(const std::string& key, double def, Limits lim, bool required = false);
  double number(const std::string& key, double def, double lo, double hi) {
    return number(key, def, Limits{lo, hi, false});
  }
  double required(const std::string& key, Limits lim) { return number(key, 0.0, lim, true); }
  double check_number(const YAML::Node& n, const std::string& key, Limits lim) const;
  std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi);
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key, const std::string& def, bool required = false);
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed);
  Section section(const std::string& key);
  std::vector<Section> sections(const std::string& key, bool required);
  /// Throws naming the first key that was never read.
  void done() const;

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  const std::string* source() const { return source_; }

 private:
  /// Where errors about this map's keys point: the map's own mark, or for a section that is
  /// absent from the document (an empty map stands in for it) the mark of the map that
  /// should have held it, so that a required key of a missing section is reported at a real
  /// line instead of yaml-cpp's null mark (printed as 0:0).
  YAML::Mark mark() const;
  /// The mark of `key` itself when this map has it (a `key:` without a value has a null
  /// value that yaml-cpp marks at the next token, often the next line), else mark().
  YAML::Mark key_mark(const std::string& key) const;

  YAML::Node node_;
  std::string path_;
  const std::string* source_;
  std::set<std::string> used_;
  YAML::Mark absent_at_ = YAML::Mark::null_mark();
};

/// Names of vehicles, processes and missions: 1-64 letters, digits or '_'.
bool valid_name(const std::string& s);

}  // namespace sbnav::yaml
