#pragma once
/// @file
/// What a launch starts: the processes, their commands, environment, role, restart policy and
/// output. Built in memory (`sbnav run`) or read from a launch file (YAML, `sbnav launch`),
/// which is validated like a mission: a bad value, a missing required key or an unknown key
/// raises LaunchError naming the file, line, column and dotted key.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::runtime::launch {

class LaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A "main" process that exits 0 completes the launch (once every main has); a "service" that
/// exits 0 is only recorded.
enum class Role { kService, kMain };

/// Where a process's stdout and stderr go. kJournal: a journald stream of their own
/// (sd_journal_stream_fd), named by the process's name, with `<N>` level prefixes honoured; off
/// systemd (no journald socket) it falls back to kInherit, with a warning, so one launch file
/// serves a vehicle's service and a shell.
enum class Output { kInherit, kDiscard, kFile, kJournal };

/// Restarts after a death by a signal or a non-zero exit. Restart k (1-based) waits
/// `min(backoff_s * 2^(k-1), backoff_max_s)`; the next failure after `max_restarts` restarts
/// fails the launch. The count is never reset.
struct RestartPolicy {
  int max_restarts = 3;
  double backoff_s = 0.5;
  double backoff_max_s = 8.0;
};

struct ProcessSpec {
  std::string name;                        ///< unique in the launch, [A-Za-z0-9_]{1,64}
  /// argv; a first word "sbnav" is the sbnav executable. In a launch file, `${NAME}` in a word
  /// is replaced when the file is read by the environment variable NAME as the process will
  /// see it (the launcher's environment, then the launch's env, then the process's env); an
  /// unset NAME is an error naming the file and line. One file serves hosts that differ only
  /// in addresses or output folders.
  std::vector<std::string> command;
  std::map<std::string, std::string> env;  ///< on top of the launch's env
  Role role = Role::kService;
  RestartPolicy restart;
  Output output = Output::kInherit;
  std::string output_path;  ///< Output::kFile: stdout + stderr appended (relative to the cwd; `${NAME}` expanded as in commands)
  /// Stopping goes by stage, lowest first: stage k+1 gets SIGTERM once every process of stage
  /// k has exited (each stage has the full grace period). A recorder at a later stage than the
  /// components it records sees their last messages.
  int stop_stage = 0;
  /// The first start waits this long after the launch begins (restarts only wait their
  /// back-off). Lets a recorder listed without a delay be running, and matched, before the
  /// components it records publish: what a volatile topic publishes before the recorder
  /// matched is not in the bag (counted as the writer's leading loss).
  double start_delay_s = 0.0;
  /// `enabled: false` keeps a process in the file (checked, shown by --dry-run) without
  /// starting it: a vehicle's optional processes (the AUV's live bridge) are one line away.
  bool enabled = true;
};

struct LaunchSpec {
  std::string name;
  std::string source;    ///< the file it came from, for messages ("" when built in memory)
  double grace_s = 5.0;  ///< SIGTERM -> SIGKILL grace period when stopping
  std::map<std::string, std::string> env;  ///< applied to every process
  std::vector<ProcessSpec> processes;
  /// Each start of a process gets its own Fast DDS participant id (SBNAV_PARTICIPANT_ID,
  /// 0, 1, 2, ... per start, which sets its ports). A restarted process then never takes the
  /// ports of its dead predecessor, which its peers keep for a lease duration (10 s): with
  /// the same locators, a restarted simulator's traffic stalled for about 40 s when the
  /// predecessor's lease ran out (Fast DDS 2.9.1). Ports already taken by others are skipped
  /// by Fast DDS as with automatic ids. On in sbnav run and the launch files in launch/;
  /// key `unique_participant_ids: true` (default false). With unicast initial peers, Fast DDS
  /// reaches only ids 0-3 of a peer address unless its maxInitialPeersRange is raised.
  bool unique_participant_ids = false;
};

/// Loads and validates a launch file.
LaunchSpec load_launch(const std::string& path);
/// Same from YAML text; `source` names it in messages.
LaunchSpec parse_launch(const std::string& yaml_text, const std::string& source);
/// Checks a spec built in memory with the same rules as a file (names, commands, numbers,
/// environment names); throws LaunchError.
void validate(const LaunchSpec& spec);

/// Delay before restart number `restart` (1-based) under `p`, in seconds.
double backoff_delay_s(const RestartPolicy& p, int restart);

/// The running executable (/proc/self/exe); throws LaunchError if it cannot be read.
std::string self_executable();

/// This process's environment as a map.
std::map<std::string, std::string> current_environment();
/// The environment `p` starts with: `base` (usually current_environment()), then the launch's
/// env, then the process's env, then SBNAV_PROCESS_NAME (SBNAV_LAUNCH_RESTART is added per
/// start).
std::map<std::string, std::string> process_environment(const LaunchSpec& spec, const ProcessSpec& p,
                                                       std::map<std::string, std::string> base);

/// argv with its first word made an executable path: "sbnav" becomes `sbnav_executable`, a
/// word with a '/' is kept, any other is searched in `path_env` (a PATH value). Throws
/// LaunchError naming the process when nothing executable is found.
std::vector<std::string> resolve_command(const ProcessSpec& p, const std::string& sbnav_executable,
                                         const std::string& path_env);

}  // namespace sbnav::runtime::launch
