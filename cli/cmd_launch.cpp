// sbnav launch: start the processes of a launch file, supervise them, stop them.

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/log.hpp"
#include "sbnav/common/paths.hpp"
#include "sbnav/runtime/launch/spec.hpp"
#include "sbnav/runtime/launch/supervisor.hpp"
#include "sbnav/runtime/launch/systemd.hpp"

namespace sbnav::cli {
namespace {

/// A word as a shell would need it typed.
std::string quoted(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789_-./:=,+@%") == std::string::npos) {
    return w;
  }
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// --dry-run: what would be started. Returns 0, or 1 when a command cannot be found.
int dry_run(const runtime::launch::LaunchSpec& spec, const runtime::launch::SupervisorOptions& opts) {
  int status = 0;
  std::printf("launch %s: %zu process%s, grace %g s\n", spec.name.c_str(), spec.processes.size(),
              spec.processes.size() == 1 ? "" : "es", spec.grace_s);
  const auto base = runtime::launch::current_environment();
  std::string exe = opts.sbnav_executable;
  if (exe.empty()) exe = runtime::launch::self_executable();
  for (const auto& p : spec.processes) {
    const auto env = runtime::launch::process_environment(spec, p, base);
    const auto path = env.find("PATH");
    std::string cmd;
    try {
      for (const auto& w : runtime::launch::resolve_command(
               p, exe, path == env.end() ? "/usr/local/bin:/usr/bin:/bin" : path->second))
        cmd += (cmd.empty() ? "" : " ") + quoted(w);
    } catch (const runtime::launch::LaunchError& e) {
      cmd = std::string("<") + e.what() + ">";
      status = 1;
    }
    std::printf("  %-16s %-7s %s\n", p.name.c_str(),
                !p.enabled ? "off" : p.role == runtime::launch::Role::kMain ? "main" : "service", cmd.c_str());
    if (!p.enabled) {
      std::printf("  %-16s disabled (enabled: false): not started\n", "");
      continue;
    }
    std::string vars;
    for (const auto& [k, v] : spec.env) vars += " " + k + "=" + quoted(v);
    for (const auto& [k, v] : p.env) vars += " " + k + "=" + quoted(v);
    const std::string out = p.output == runtime::launch::Output::kInherit   ? "inherit"
                            : p.output == runtime::launch::Output::kDiscard ? "discard"
                                                                   : "append to " + p.output_path;
    char delay[48] = "";
    if (p.start_delay_s > 0.0) std::snprintf(delay, sizeof delay, "starts after %g s, ", p.start_delay_s);
    std::printf("  %-16s %srestart <= %d (back-off %g s doubling to %g s), output %s%s%s\n", "",
                delay, p.restart.max_restarts, p.restart.backoff_s, p.restart.backoff_max_s,
                out.c_str(), vars.empty() ? "" : ", env", vars.c_str());
  }
  return status;
}

}  // namespace

int cmd_launch(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "launch YAML file")(
      "dry-run,n", po::bool_switch(), "print the resolved commands, start nothing")(
      "shm-dir", po::value<std::string>()->default_value("/dev/shm"),
      "folder watched for leftover Fast DDS shared-memory files")(
      "no-shm-clean", po::bool_switch(), "never remove shared-memory files")(
      "quiet,q", po::bool_switch(), "no event log, no table")(
      "host", po::value<std::string>(),
      "the host role this launch is for (asv, auv): refuse to start when $SBNAV_HOST names another");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(
      argc, argv, "sbnav launch LAUNCH.yaml [--dry-run] [--shm-dir DIR] [--quiet] [--host ROLE]", desc, pos,
      "Starts every process of the launch file, each in its own process group; restarts the ones\n"
      "that crash (exponential back-off, up to restart.max_restarts); when every 'main' process\n"
      "has exited 0, or on SIGINT/SIGTERM, stops all: SIGTERM, then SIGKILL after grace_s.\n"
      "Fast DDS shared-memory files left by killed processes are removed. A first command word\n"
      "'sbnav' is this executable. Logs events on stderr and prints a table at the end.\n"
      "Exit status: 0 completed, 1 a process gave up or could not start, 2 bad usage or launch\n"
      "file, 130 SIGINT, 143 SIGTERM.");
  if (p.exit_status) return *p.exit_status;
  if (p.vm.count("host")) {
    // /etc/default/sbnav's SBNAV_HOST says which host this is; sbnav@<other> then refuses.
    const char* host = std::getenv("SBNAV_HOST");
    const std::string want = p.vm["host"].as<std::string>();
    if (host && *host && want != host) {
      std::cerr << "sbnav launch: this host is '" << host << "' (SBNAV_HOST, /etc/default/sbnav on an "
                << "installed host), not '" << want << "': not starting " << p.vm["file"].as<std::string>()
                << "\n";
      return 2;
    }
  }
  runtime::launch::LaunchSpec spec;
  try {
    spec = runtime::launch::load_launch(paths::resolve_input(p.vm["file"].as<std::string>()));
  } catch (const runtime::launch::LaunchError& e) {
    std::cerr << "sbnav: invalid launch file: " << e.what() << "\n";
    return 2;
  }
  const bool quiet = p.vm["quiet"].as<bool>();
  runtime::launch::SupervisorOptions opts;
  opts.shm.dir = p.vm["shm-dir"].as<std::string>();
  opts.shm.enabled = !p.vm["no-shm-clean"].as<bool>();
  opts.log = quiet ? nullptr : &std::cerr;
  if (p.vm["dry-run"].as<bool>()) return dry_run(spec, opts);
  // Under systemd: the event log is a journald stream (warnings at priority 4), and the
  // service's readiness, status and watchdog come from the supervision loop.
  opts.syslog_prefix = log::stderr_is_journal();
  runtime::launch::SystemdNotifier notifier;
  if (notifier.active()) {
    opts.on_pass = [&notifier](const runtime::launch::LaunchReport& r) { notifier.pass(r); };
    opts.on_stopping = [&notifier](const std::string& why) { notifier.stopping(why); };
  }
  runtime::launch::Supervisor sup(std::move(spec), opts);
  const runtime::launch::LaunchReport report = sup.run();
  if (!quiet) std::cout << report.table() << std::flush;
  if (quiet && !report.ok()) std::cerr << "sbnav launch: " << report.message << "\n";
  return report.exit_status();
}

}  // namespace sbnav::cli
