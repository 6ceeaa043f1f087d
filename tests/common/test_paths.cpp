// Where shipped files are found: a build tree's own paths, an installed host's /etc/sbnav.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sbnav/common/paths.hpp"

namespace {
namespace fs = std::filesystem;

TEST(Paths, a_build_tree_has_no_installed_data_and_keeps_every_path_as_typed) {
  ::unsetenv("SBNAV_CONFIG_DIR");
  EXPECT_FALSE(sbnav::paths::installed_data_dir()) << "tests run from the build tree";
  EXPECT_FALSE(sbnav::paths::config_dir());
  EXPECT_EQ(sbnav::paths::resolve_input("missions/none.yaml"), "missions/none.yaml");
  EXPECT_EQ(sbnav::paths::data_file("qos/sbnav_qos.xml", "/src/qos/sbnav_qos.xml"), "/src/qos/sbnav_qos.xml");
}

TEST(Paths, a_relative_name_not_in_the_working_folder_comes_from_the_config_folder) {
  const fs::path root = fs::temp_directory_path() / ("sbnav_paths_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "etc" / "launch");
  fs::create_directories(root / "cwd" / "launch");
  std::ofstream(root / "etc" / "launch" / "auv.yaml") << "launch: auv\n";
  const fs::path old = fs::current_path();
  fs::current_path(root / "cwd");
  ::setenv("SBNAV_CONFIG_DIR", (root / "etc").c_str(), 1);
  EXPECT_EQ(sbnav::paths::resolve_input("launch/auv.yaml"), (root / "etc" / "launch" / "auv.yaml").string());
  // What the working folder holds wins: a shell in a checkout means the checkout's file.
  std::ofstream(root / "cwd" / "launch" / "auv.yaml") << "launch: mine\n";
  EXPECT_EQ(sbnav::paths::resolve_input("launch/auv.yaml"), "launch/auv.yaml");
  EXPECT_EQ(sbnav::paths::resolve_input("launch/asv.yaml"), "launch/asv.yaml") << "found nowhere: as typed";
  EXPECT_EQ(sbnav::paths::resolve_input("/abs/auv.yaml"), "/abs/auv.yaml");
  ::unsetenv("SBNAV_CONFIG_DIR");
  fs::current_path(old);
  fs::remove_all(root);
}

}  // namespace
