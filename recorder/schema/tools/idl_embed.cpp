// Build tool: writes the C++ source of sbnav::recorder::schema::builtin_idl() from IDL files.
//
//   sbnav_idl_embed --output FILE.cpp [--include-dir DIR]... FILE.idl...
//
// Each file's #include lines are inlined (each file once, searched next to the including
// file, then in the include dirs), the result is parsed with sbnav's IDL parser (an error
// fails the build with file:line:column), and every struct and union the file itself defines
// maps to that self-contained text.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sbnav/recorder/schema/types.hpp"

namespace fs = std::filesystem;
namespace sch = sbnav::recorder::schema;

namespace {

struct Origin {
  fs::path file;
  uint32_t line;
};

struct ToolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ToolError(path.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Inliner {
 public:
  explicit Inliner(std::vector<fs::path> include_dirs) : include_dirs_(std::move(include_dirs)) {}

  // The self-contained text of `path` and, per output line, where it came from.
  std::string run(const fs::path& path, std::vector<Origin>& origins) {
    seen_.clear();
    std::string out;
    add(fs::weakly_canonical(path), out, origins, 0);
    return out;
  }

 private:
  void add(const fs::path& path, std::string& out, std::vector<Origin>& origins, int depth) {
    if (depth > 32) throw ToolError(path.string() + ": #include nested deeper than 32 files");
    seen_.insert(path);
    const std::string text = read_file(path);
    static const std::regex include(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"].*$)");
    std::istringstream lines(text);
    std::string line;
    uint32_t number = 0;
    while (std::getline(lines, line)) {
      ++number;
      std::smatch m;
      if (std::regex_match(line, m, include)) {
        const fs::path target = resolve(path, m[1].str(), number);
        if (seen_.count(target) == 0) add(target, out, origins, depth + 1);
        continue;
      }
      static const std::regex other_include(R"(^\s*#\s*include\b.*$)");
      if (std::regex_match(line, other_include)) {
        throw ToolError(path.string() + ":" + std::to_string(number) +
                        ": cannot inline this #include (expected #include \"file\" or <file>)");
      }
      out += line;
      out += '\n';
      origins.push_back({path, number});
    }
  }

  fs::path resolve(const fs::path& from, const std::string& name, uint32_t line) const {
    std::vector<fs::path> candidates{from.parent_path() / name};
    for (const auto& dir : include_dirs_) candidates.push_back(dir / name);
    for (const auto& c : candidates) {
      std::error_code ec;
      if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c);
    }
    std::string searched;
    for (const auto& c : candidates) searched += " " + c.parent_path().string();
    throw ToolError(from.string() + ":" + std::to_string(line) + ": cannot inline #include " +
                    name + ": not found in" + searched);
  }

  std::vector<fs::path> include_dirs_;
  std::set<fs::path> seen_;
};

std::string literal(const std::string& text) {
  std::string out;
  std::string line = "    \"";
  for (unsigned char c : text) {
    if (c == '\n') {
      out += line + "\\n\"\n";
      line = "    \"";
    } else if (c == '\\' || c == '"') {
      line += '\\';
      line += static_cast<char>(c);
    } else if (c == '?') {
      line += "\\?";  // no trigraphs
    } else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      line += buf;
    } else {
      line += static_cast<char>(c);
    }
  }
  if (line.size() > 5) out += line + "\"\n";
  if (out.empty()) out = "    \"\"\n";
  return out;
}

int run(int argc, char** argv) {
  fs::path output;
  std::vector<fs::path> include_dirs;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--output" || arg == "--include-dir") && i + 1 < argc) {
      (arg == "--output" ? output : include_dirs.emplace_back()) = argv[++i];
    } else if (!arg.empty() && arg[0] == '-') {
      throw ToolError("unknown option " + arg +
                      "\nusage: sbnav_idl_embed --output FILE.cpp [--include-dir DIR]... "
                      "FILE.idl...");
    } else {
      inputs.emplace_back(arg);
    }
  }
  if (output.empty() || inputs.empty()) {
    throw ToolError("usage: sbnav_idl_embed --output FILE.cpp [--include-dir DIR]... FILE.idl...");
  }

  Inliner inliner(include_dirs);
  std::vector<std::string> texts;
  std::map<std::string, std::pair<std::size_t, fs::path>> types;  // name -> text, file
  for (const auto& input : inputs) {
    std::vector<Origin> origins;
    const std::string text = inliner.run(input, origins);
    const auto origin_of = [&](uint32_t line) {
      return line >= 1 && line <= origins.size() ? origins[line - 1]
                                                 : Origin{fs::path(input), line};
    };
    try {
      const auto registry = sch::TypeRegistry::from_idl(text);
      const fs::path self = fs::weakly_canonical(input);
      for (const auto& name : registry.message_type_names()) {
        uint32_t line = 0;
        if (const auto* s = registry.find_struct(name)) line = s->line;
        if (const auto* u = registry.find_union(name)) line = u->line;
        if (origin_of(line).file != self) continue;  // defined by an included file
        const auto [it, inserted] = types.emplace(name, std::make_pair(texts.size(), self));
        if (!inserted) {
          throw ToolError(input.string() + ": type " + name + " is defined in " +
                          it->second.second.string() + " too");
        }
      }
    } catch (const sch::IdlError& e) {
      const Origin o = origin_of(e.line());
      throw ToolError(o.file.string() + ":" + std::to_string(o.line) + ":" +
                      std::to_string(e.column()) + ": error: " + e.message());
    }
    texts.push_back(text);
  }

  std::ostringstream cpp;
  cpp << "// Generated by sbnav_idl_embed from idl/**/*.idl at build time. Do not edit.\n"
      << "#include \"sbnav/recorder/schema/builtin.hpp\"\n\nnamespace sbnav::recorder::schema {\nnamespace {\n";
  for (std::size_t i = 0; i < texts.size(); ++i) {
    cpp << "// " << inputs[i].filename().string() << "\nconst char kIdl" << i << "[] =\n"
        << literal(texts[i]) << "    ;\n";
  }
  cpp << "}  // namespace\n\nconst std::map<std::string, std::string>& builtin_idl() {\n"
      << "  static const std::map<std::string, std::string> table = {\n";
  for (const auto& [name, where] : types) {
    cpp << "      {\"" << name << "\", std::string(kIdl" << where.first << ", sizeof kIdl"
        << where.first << " - 1)},\n";
  }
  cpp << "  };\n  return table;\n}\n\n}  // namespace sbnav::recorder::schema\n";

  std::ofstream out(output, std::ios::binary | std::ios::trunc);
  out << cpp.str();
  if (!out) throw ToolError(output.string() + ": cannot write");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sbnav_idl_embed: " << e.what() << "\n";
    return 1;
  }
}
