#pragma once
/// @file
/// Where sbnav's shipped files are at run time, in a build tree and in an installed package.
///
/// A build tree runs from `build/bin/sbnav` and finds the QoS profiles, missions and launch
/// files in the source tree. The Debian package installs the executable as `/usr/bin/sbnav`,
/// the read-only data under `/usr/share/sbnav/` (QoS profiles, missions, example launch files)
/// and the host's configuration under `/etc/sbnav/` (the vehicle's launch and parameter files,
/// conffiles). The data folder is found next to the running executable
/// (`<exe>/../share/sbnav`), so a package relocated by its prefix, or `cmake --install
/// --prefix /opt/sbnav`, works too.
///
/// A relative path given on the command line (a mission, a launch file) means what it says
/// first, relative to the working folder; only when no such file exists is it looked up in
/// the configuration folder, then in the data folder. `sbnav sim missions/paper_sim.yaml` then
/// runs from any folder on an installed system, and `sbnav launch launch/auv.yaml` takes the
/// host's edited `/etc/sbnav/launch/auv.yaml`.

#include <filesystem>
#include <optional>
#include <string>

namespace sbnav::paths {

/// `<exe>/../share/sbnav` of the running executable when that folder exists (an installed
/// sbnav), else nullopt (a build tree).
std::optional<std::filesystem::path> installed_data_dir();

/// The configuration folder: $SBNAV_CONFIG_DIR, else `/etc/sbnav` for an executable
/// installed under /usr, else `<prefix>/etc/sbnav`; nullopt in a build tree.
std::optional<std::filesystem::path> config_dir();

/// A shipped data file: `installed_data_dir()/relative` when it exists there, else
/// `build_tree_path` (the source tree's copy, compiled in).
std::filesystem::path data_file(const std::string& relative, const std::string& build_tree_path);

/// A file named by a user: `path` itself when it exists or is absolute; else the first of
/// `config_dir()/path` and `installed_data_dir()/path` that exists; else `path` unchanged (the
/// caller's open then fails naming what the user typed).
std::string resolve_input(const std::string& path);

}  // namespace sbnav::paths
