#include "sbnav/sim/grid.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "mission_tree.hpp"
#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/sim/mission_loader.hpp"

namespace sbnav::sim {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

std::string where(const std::string& source, const YAML::Mark& m) {
  if (m.is_null()) return source + ": ";
  return source + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

std::string kind_of(const YAML::Node& n) {
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list";
  return "a value";
}

struct Resolved {
  YAML::Node node;
  std::string canonical;  ///< list entries by index: beacons[0].adaptive.radius_m
};

/// Follows `key` from `root`. Throws GridError naming the first part that is not there.
Resolved resolve(const YAML::Node& root, const std::string& key, const std::string& source) {
  const std::string head = "grid key '" + key + "': ";
  const std::vector<std::string> parts = split(key, '.');
  for (const auto& p : parts)
    if (p.empty()) throw GridError(head + "has an empty part (a dotted path such as acoustic.cycle_s)");
  // Node::operator= on a bound node writes through to the tree; reset() rebinds.
  YAML::Node cur;
  cur.reset(root);
  std::string walked;  // the path so far, as given
  std::string canonical;
  for (const auto& part : parts) {
    const std::string here = walked.empty() ? "the mission's top level" : "'" + walked + "'";
    YAML::Node next;
    bool found = false;
    if (cur.IsMap()) {
      std::string keys;
      for (const auto& kv : cur) {
        const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
        keys += (keys.empty() ? "" : ", ") + k;
        if (k == part) {
          next.reset(kv.second);
          found = true;
        }
      }
      if (!found)
        throw GridError(where(source, cur.Mark()) + head + here + " has no key '" + part +
                        "' (keys there: " + keys +
                        "); a grid sets keys the mission file has, so write the key there first "
                        "(with its default value)");
      canonical += (canonical.empty() ? "" : ".") + part;
    } else if (cur.IsSequence()) {
      std::size_t index = 0;
      if (all_digits(part)) {
        index = part.size() > 9 ? cur.size() : std::stoul(part);
        found = index < cur.size();
        if (!found)
          throw GridError(where(source, cur.Mark()) + head + here + " has " +
                          std::to_string(cur.size()) + " entries: no index " + part);
      } else {
        std::string names;
        for (std::size_t i = 0; i < cur.size(); ++i) {
          const YAML::Node e = cur[i];
          const YAML::Node name = e.IsMap() ? e["name"] : YAML::Node();
          if (!name.IsDefined() || !name.IsScalar()) continue;
          names += (names.empty() ? "" : ", ") + name.Scalar();
          if (!found && name.Scalar() == part) {
            index = i;
            found = true;
          }
        }
        if (!found)
          throw GridError(where(source, cur.Mark()) + head + here + " has no entry named '" + part +
                          "' (entries: " + (names.empty() ? "none named" : names) + "; or an index 0.." +
                          std::to_string(cur.size() == 0 ? 0 : cur.size() - 1) + ")");
      }
      next.reset(cur[index]);
      canonical += "[" + std::to_string(index) + "]";
    } else {
      throw GridError(where(source, cur.Mark()) + head + here + " is " + kind_of(cur) +
                      ", not a map or a list: there is no '" + part + "' under it");
    }
    cur.reset(next);
    walked += (walked.empty() ? "" : ".") + part;
  }
  if (cur.IsMap() || cur.IsSequence())
    throw GridError(where(source, cur.Mark()) + head + "is " + kind_of(cur) +
                    ", not a value: a grid sets values (YAML scalars); name a key inside it");
  Resolved r;
  r.node.reset(cur);
  r.canonical = canonical;
  return r;
}

void check_point_keys(const YAML::Node& root, const GridPoint& point, const std::string& source) {
  std::map<std::string, std::string> seen;  // canonical -> key as given
  for (const auto& [key, value] : point) {
    if (key == "seed")
      throw GridError("grid key 'seed': a sweep's seeds are --first-seed and --runs, not a grid key");
    if (key == "mission")
      throw GridError("grid key 'mission': the mission's name names the whole study, not a grid key");
    const Resolved r = resolve(root, key, source);
    const auto [it, fresh] = seen.emplace(r.canonical, key);
    if (!fresh)
      throw GridError(it->second == key ? "grid key '" + key + "' is given twice"
                                        : "grid keys '" + it->second + "' and '" + key +
                                              "' name the same value (" + r.canonical + ")");
  }
}

}  // namespace

GridAxis parse_grid_arg(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos)
    throw GridError("--grid '" + arg + "': expected KEY=V1,V2,... (e.g. acoustic.cycle_s=25,50,100)");
  GridAxis a;
  a.key = trim(arg.substr(0, eq));
  if (a.key.empty()) throw GridError("--grid '" + arg + "': no key before '='");
  const std::string list = trim(arg.substr(eq + 1));
  if (list.empty()) throw GridError("--grid '" + arg + "': no values after '=' (an empty grid)");
  std::set<std::string> seen;
  const auto parts = split(list, ',');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string v = trim(parts[i]);
    if (v.empty())
      throw GridError("--grid '" + arg + "': value " + std::to_string(i + 1) + " is empty");
    if (!seen.insert(v).second) throw GridError("--grid '" + arg + "': value '" + v + "' is given twice");
    a.values.push_back(v);
  }
  return a;
}

std::vector<GridPoint> grid_points(const std::vector<GridAxis>& axes) {
  std::vector<GridPoint> out(1);
  for (const auto& a : axes) {
    std::vector<GridPoint> next;
    for (const auto& p : out)
      for (const auto& v : a.values) {
        GridPoint q = p;
        q.emplace_back(a.key, v);
        next.push_back(std::move(q));
      }
    out = std::move(next);
  }
  return out;
}

std::vector<std::size_t> grid_coordinates(const std::vector<GridAxis>& axes, std::size_t point) {
  std::vector<std::size_t> c(axes.size());
  for (std::size_t i = axes.size(); i-- > 0;) {
    const std::size_t n = std::max<std::size_t>(1, axes[i].values.size());
    c[i] = point % n;
    point /= n;
  }
  return c;
}

Mission parse_mission_at(const std::string& yaml_text, const std::string& source,
                         const GridPoint& point) {
  return yaml::read_document<MissionError>(yaml_text, source, [&](YAML::Node root) {
    check_point_keys(root, point, source);
    for (const auto& [key, value] : point) {
      YAML::Node n;
      n.reset(resolve(root, key, source).node);
      n = value;  // Node::Assign(std::string) sets the scalar and keeps the key's mark
      n.SetTag("?");
    }
    return detail::read_mission_tree(root, source);
  });
}

void check_grid_keys(const std::string& yaml_text, const std::string& source,
                     const std::vector<GridAxis>& axes) {
  yaml::read_document<MissionError>(yaml_text, source, [&](YAML::Node root) {
    GridPoint keys;
    for (const auto& a : axes) keys.emplace_back(a.key, "");
    check_point_keys(root, keys, source);
    return 0;
  });
}

}  // namespace sbnav::sim
