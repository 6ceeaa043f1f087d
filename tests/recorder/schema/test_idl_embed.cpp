// sbnav_idl_embed, the build tool behind builtin_idl(): include inlining and its errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(SBNAV_SOURCE_DIR) / "tests/recorder/schema/data/embed";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct EmbedRun {
  int status;
  std::string output;  // the generated C++
  std::string errors;  // stderr
};

EmbedRun embed(const std::string& arguments) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("sbnav_idl_embed_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  const fs::path out = dir / "out.cpp";
  const fs::path err = dir / "err.txt";
  const std::string command = std::string(SBNAV_IDL_EMBED) + " --output " + out.string() +
                              " --include-dir " + kData.string() + " " + arguments + " 2> " +
                              err.string();
  EmbedRun r{std::system(command.c_str()), slurp(out), slurp(err)};
  fs::remove_all(dir);
  return r;
}

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

}  // namespace

TEST(IdlEmbed, inlines_each_included_file_once_and_maps_only_the_files_own_types) {
  const EmbedRun r = embed((kData / "Stamped.idl").string());
  ASSERT_EQ(r.status, 0) << r.errors;
  EXPECT_EQ(count(r.output, "struct Time {"), 1u) << r.output;
  EXPECT_EQ(count(r.output, "struct Stamped {"), 1u);
  EXPECT_EQ(count(r.output, "#include \\\"common"), 0u);
  EXPECT_EQ(count(r.output, "{\"ext::Stamped\", "), 1u);
  EXPECT_EQ(count(r.output, "{\"ext::Time\", "), 0u);  // Time.idl is not an input
  const EmbedRun both =
      embed((kData / "common/Time.idl").string() + " " + (kData / "Stamped.idl").string());
  ASSERT_EQ(both.status, 0) << both.errors;
  EXPECT_EQ(count(both.output, "{\"ext::Time\", std::string(kIdl0, sizeof kIdl0 - 1)}"), 1u)
      << both.output;
  EXPECT_EQ(count(both.output, "{\"ext::Stamped\", std::string(kIdl1, sizeof kIdl1 - 1)}"), 1u);
}

TEST(IdlEmbed, fails_with_the_included_files_line_and_column) {
  const EmbedRun r = embed((kData / "Broken.idl").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find((kData / "common/Bad.idl").string() +
                          ":2:16: error: long double is not supported"),
            std::string::npos)
      << r.errors;
  const EmbedRun missing = embed((kData / "Missing.idl").string());
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.errors.find("Missing.idl:1: cannot inline #include nope.idl: not found in"),
            std::string::npos)
      << missing.errors;
  const EmbedRun usage = embed("");
  EXPECT_NE(usage.status, 0);
  EXPECT_NE(usage.errors.find("usage: sbnav_idl_embed"), std::string::npos) << usage.errors;
}
