// Golden outputs of `sbnav sim`: every checked-in mission, seeds 1-3, must give the very bytes
// of estimates.csv and summary.json (wall_s aside, the only machine-dependent field) recorded in
// tests/data/golden/<mission>.txt, so that a refactoring shows any numerical change. The
// reference also holds each series' RMS error, so that a failure says which figure moved.
// A change made on purpose: SBNAV_UPDATE_GOLDEN=1 rewrites the references.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

const fs::path kSource = SBNAV_SOURCE_DIR;
const std::vector<int> kSeeds = {1, 2, 3};

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return "popen failed";
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  if (status != 0) out = "exit status " + std::to_string(status) + ": " + out;
  return out;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string sha256_of(const fs::path& p) {
  const std::string out = run("sha256sum '" + p.string() + "'");
  return out.substr(0, out.find(' '));
}

/// summary.json without its wall_s line (dump(2) puts every top-level key on its own line).
std::string summary_without_wall(const fs::path& p) {
  std::istringstream in(read_file(p));
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("\"wall_s\":") == std::string::npos) out += line + "\n";
  return out;
}

/// "key value" lines of one mission: "<seed> estimates.csv <sha256>", "<seed> summary.json
/// <sha256>", "<seed> rms_m <vehicle>/<estimator> <value>".
using Reference = std::map<std::string, std::string>;

Reference outputs_of(const std::string& mission, int seed, const fs::path& dir) {
  Reference r;
  fs::remove_all(dir);
  const std::string out = run(std::string(SBNAV_BINARY) + " sim '" +
                              (kSource / "missions" / (mission + ".yaml")).string() + "' --seed " +
                              std::to_string(seed) + " --out '" + dir.string() + "' -q");
  EXPECT_TRUE(out.empty()) << mission << " seed " << seed << ": " << out;
  const std::string s = std::to_string(seed) + " ";
  r[s + "estimates.csv"] = sha256_of(dir / "estimates.csv");
  const fs::path filtered = dir / "summary.nowall.json";
  std::ofstream(filtered, std::ios::binary) << summary_without_wall(dir / "summary.json");
  r[s + "summary.json"] = sha256_of(filtered);
  const auto j = nlohmann::json::parse(read_file(dir / "summary.json"));
  for (const auto& [vehicle, ests] : j.at("vehicles").items())
    for (const auto& [est, e] : ests.items()) {
      std::ostringstream v;
      v.precision(17);
      v << e.at("rms_m").get<double>();
      r[s + "rms_m " + vehicle + "/" + est] = v.str();
    }
  return r;
}

Reference load_reference(const fs::path& p) {
  Reference r;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto k = line.rfind(' ');
    r[line.substr(0, k)] = line.substr(k + 1);
  }
  return r;
}

class SimOutputs : public ::testing::TestWithParam<std::string> {};

TEST_P(SimOutputs, are_byte_identical_to_the_reference_for_seeds_1_to_3) {
  const std::string mission = GetParam();
  const fs::path ref_path = kSource / "tests/data/golden" / (mission + ".txt");
  const fs::path work = fs::temp_directory_path() / ("sbnav_golden_" + std::to_string(::getpid()) + "_" + mission);
  Reference got;
  for (const int seed : kSeeds) {
    const auto r = outputs_of(mission, seed, work / std::to_string(seed));
    got.insert(r.begin(), r.end());
  }
  fs::remove_all(work);
  if (std::getenv("SBNAV_UPDATE_GOLDEN")) {
    std::ofstream out(ref_path);
    out << "# sbnav sim missions/" << mission << ".yaml --seed S: sha256 of estimates.csv and of\n"
        << "# summary.json without wall_s, and each series' rms_m (tests/system/test_golden.cpp)\n";
    for (const auto& [k, v] : got) out << k << " " << v << "\n";
    GTEST_SKIP() << "wrote " << ref_path;
  }
  const Reference want = load_reference(ref_path);
  ASSERT_FALSE(want.empty()) << "no reference " << ref_path << " (SBNAV_UPDATE_GOLDEN=1 writes it)";
  for (const auto& [k, v] : want) {
    const auto it = got.find(k);
    if (it == got.end()) {
      ADD_FAILURE() << mission << " seed " << k << ": missing from the new outputs (reference " << v << ")";
    } else if (it->second != v) {
      ADD_FAILURE() << mission << " seed " << k << " changed: " << it->second << " (reference " << v << ")";
    }
  }
  for (const auto& [k, v] : got)
    if (!want.count(k)) ADD_FAILURE() << mission << " seed " << k << ": new, not in the reference (" << v << ")";
}

std::vector<std::string> missions() {
  std::vector<std::string> out;
  for (const auto& f : fs::directory_iterator(kSource / "missions"))
    if (f.path().extension() == ".yaml") out.push_back(f.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

INSTANTIATE_TEST_SUITE_P(Missions, SimOutputs, ::testing::ValuesIn(missions()),
                         [](const auto& info) { return info.param; });

}  // namespace
