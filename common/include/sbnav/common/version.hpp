#pragma once
/// @file
/// sbnav's version, as the build's git checkout said it (cmake/VersionInfo.cmake writes the
/// definitions at build time; library sbnav_version). `sbnav --version` prints them, the
/// Debian package carries full(), and the recorder writes full() and commit() into bags.

namespace sbnav::version {

/// The project's version (CMake's PROJECT_VERSION), e.g. "0.1.0".
const char* upstream();
/// The Debian package version: "0.1.0+git20261222.5738bba" (commit date, UTC, and the short
/// hash), or upstream() when built outside a git checkout.
const char* full();
/// The full 40-hex commit the build was made from, or "unknown".
const char* commit();
/// Whether tracked files differed from commit() when the build ran.
bool dirty();

}  // namespace sbnav::version
