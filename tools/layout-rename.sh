#!/usr/bin/env bash
# The text half of the move onto the layout convention of docs/architecture.md (issue 15):
# include prefixes, namespaces and CMake target names that name their folder. The file moves
# themselves are one commit of git history (git follows them); this script rewrites the text of
# C++ and CMake files that still use the old names, so that a branch (or a fork) written before
# the move can be brought onto it:
#
#   tools/layout-rename.sh            rewrite every tracked file
#   tools/layout-rename.sh FILE...    rewrite these files
#
# It is idempotent: running it on converted files changes nothing.
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
if [[ $# -gt 0 ]]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc' '*CMakeLists.txt' '*.cmake' \
                         | grep -v '^tools/layout-rename.sh$')
fi
[[ ${#files[@]} -eq 0 ]] && exit 0

# Names the storage interface declares (recorder/storage): everything else that was
# sbnav::bag is the MCAP library's.
storage='BagError|Schema|Channel|ChannelId|MessageView|Writer|ChannelStats|Reader'
# What recorder/dds declares (the recorder and the player).
recdds='PlayOptions|PlayStats|parse_remaps|play|RecorderOptions|WriterCount|TopicCount|RecorderStats|Recorder|builtin_schema|mission_stamped|leading_int64'

STORAGE="$storage" RECDDS="$recdds" perl -0777 -pi -e '
  my $f = $ARGV;
  my $S = $ENV{STORAGE};
  my $R = $ENV{RECDDS};

  # ---- include paths ----
  s{"sbnav/runtime/security\.hpp"}{"sbnav/runtime/dds/security/security.hpp"}g;
  s{"sbnav/runtime/(cdr|component|dds|health|raw|topics)\.hpp"}{"sbnav/runtime/dds/$1.hpp"}g;
  s{"sbnav/launch/}{"sbnav/runtime/launch/}g;
  s{"sbnav/emulators/modem_emulator\.hpp"}{"sbnav/sim/emulators/modem/modem_emulator.hpp"}g;
  s{"sbnav/emulators/pd6_emulator\.hpp"}{"sbnav/sim/emulators/pd6/pd6_emulator.hpp"}g;
  s{"sbnav/nmea_emulator/}{"sbnav/sim/emulators/nmea/}g;
  s{"sbnav/nmea/nmea\.hpp"}{"sbnav/sim/emulators/nmea/generator/nmea.hpp"}g;
  s{"sbnav/bag/storage\.hpp"}{"sbnav/recorder/storage/storage.hpp"}g;
  s{"sbnav/bag/(\w+)\.hpp"}{"sbnav/recorder/mcap/$1.hpp"}g;
  s{"sbnav/schema/}{"sbnav/recorder/schema/}g;
  s{"sbnav/recorder/(player|recorder)\.hpp"}{"sbnav/recorder/dds/$1.hpp"}g;

  # ---- namespaces: declarations and qualified names ----
  s{\bsbnav::est\b}{sbnav::estimator}g;
  s{(?<![\w:])est::}{estimator::}g;
  s{\bsbnav::planner\b}{sbnav::beacon_planner}g;
  s{(?<![\w:])planner::}{beacon_planner::}g;
  s{\bsbnav::simc\b}{sbnav::sim}g;
  s{(?<![\w:])simc::}{sim::}g;
  s{\bdrivers::pd\b}{drivers::pd6}g;
  s{\bsbnav::rt\b}{sbnav::runtime::dds}g;
  s{(?<![\w:])rt::}{runtime::dds::}g;
  s{\bsbnav::launch\b}{sbnav::runtime::launch}g;
  s{(?<![\w:])launch::}{runtime::launch::}g;
  # sim/emulators: one namespace per emulator; sbnav::nmea (the sentence generator) first.
  s{\bsbnav::nmea\b}{sbnav::sim::emulators::nmea::generator}g;
  s{(?<![\w:])nmea::}{sim::emulators::nmea::generator::}g;
  s{\bsbnav::emulators\b}{sbnav::sim::emulators::nmea}g;
  s{(?<![\w:])emulators::(?!nmea::|modem::|pd6::)}{sim::emulators::nmea::}g;
  if ($f =~ m{^sim/emulators/pd6/}) { s{\bsbnav::emu\b}{sbnav::sim::emulators::pd6}g; }
  s{\bsbnav::emu\b}{sbnav::sim::emulators::modem}g;
  s{(?<![\w:])emu::(?=(Pd6\w*|format_pd6\w*|make_pd6\w*)\b)}{sim::emulators::pd6::}g;
  s{(?<![\w:])emu::}{sim::emulators::modem::}g;
  # recorder: storage, mcap (its internals: mcap::detail), schema, dds.
  if ($f =~ m{^recorder/mcap/}) {
    s{\bnamespace sbnav::bag::mcap\b}{namespace sbnav::recorder::mcap::detail}g;
    s{^namespace mcap \{}{namespace detail \{}mg;
    s{^\}  // namespace mcap$}{\}  // namespace detail}mg;
    s{(?<![\w:])mcap::}{detail::}g;
    s{^using namespace mcap;}{using namespace detail;}mg;
    s{\bsbnav::bag\b}{sbnav::recorder::mcap}g;
  }
  if ($f =~ m{^recorder/storage/}) { s{\bsbnav::bag\b}{sbnav::recorder::storage}g; }
  s{\bnamespace sbnav::bag \{}{namespace sbnav::recorder::mcap \{}g;  # tests of the MCAP library
  s{\bsbnav::bag::testing\b}{sbnav::recorder::storage::testing}g;
  s{(?<![\w:])bag::testing::}{recorder::storage::testing::}g;
  s{\bsbnav::bag::mcap::}{sbnav::recorder::mcap::detail::}g;
  s{(?<![\w:])bag::mcap::}{recorder::mcap::detail::}g;
  s{\bsbnav::bag::(?=($S)\b)}{sbnav::recorder::storage::}g;
  s{(?<![\w:])bag::(?=($S)\b)}{recorder::storage::}g;
  s{\bsbnav::bag::}{sbnav::recorder::mcap::}g;
  s{(?<![\w:])bag::}{recorder::mcap::}g;
  s{\bsbnav::schema\b}{sbnav::recorder::schema}g;
  s{(?<![\w:])schema::}{recorder::schema::}g;
  if ($f =~ m{^recorder/dds/}) { s{\bnamespace sbnav::recorder\b(?!::)}{namespace sbnav::recorder::dds}g; }
  s{\bsbnav::recorder::(?=($R)\b)}{sbnav::recorder::dds::}g;
  s{(?<![\w:])recorder::(?=($R)\b)}{recorder::dds::}g;

  # ---- CMake targets (only in CMake files: "sbnav_recorder" is also a participant name) ----
  if ($f =~ m{(CMakeLists\.txt|\.cmake)$}) {
  s{\bsbnav_runtime\b}{sbnav_runtime_dds}g;
  s{\bsbnav_dds_security\b}{sbnav_runtime_dds_security}g;
  s{\bsbnav_launch\b}{sbnav_runtime_launch}g;
  s{\bsbnav_(modem|pd6|nmea)_emulator\b}{sbnav_sim_emulators_$1_core}g;
  s{\bsbnav_(modem|pd6|nmea)_emulator_component\b}{sbnav_sim_emulators_$1_component}g;
  s{\bsbnav_nmea\b}{sbnav_sim_emulators_nmea_generator}g;
  s{\bsbnav_bag_storage\b}{sbnav_recorder_storage}g;
  s{\bsbnav_mcap\b}{sbnav_recorder_mcap}g;
  s{\bsbnav_cdr\b}{sbnav_recorder_schema}g;
  s{\bsbnav_schemas\b}{sbnav_recorder_schema_builtin}g;
  s{\bsbnav_recorder\b}{sbnav_recorder_dds}g;
  }
' "${files[@]}"
