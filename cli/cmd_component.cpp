// sbnav component: one component, or several in one process (a container).

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "registry.hpp"
#include "sbnav/common/log.hpp"

namespace sbnav::cli {
namespace {
std::atomic<bool> g_stop{false};  // set from the signal handler (lock-free atomic)
void on_component_signal(int) { g_stop = true; }

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: sbnav component NAME --params FILE [--set KEY=VALUE ...] [NAME --params FILE ...] [--check]\n"
               "       sbnav component --list\n\n"
               "Runs the named components in this process until they finish (a simulator at\n"
               "mission end) or SIGINT/SIGTERM. Exit status: 0 ok, 1 a component failed, 2 bad\n"
               "usage or parameters. --set: override one parameter of the file before it (the\n"
               "value is YAML: 9201, true, 10.0.0.1). --check: configure and release them\n"
               "(validates parameter files, nothing runs).\n\ncomponents:\n");
  const runtime::dds::Registry reg = component_registry();
  for (const auto& [n, s] : reg.list()) std::fprintf(to, "  %-10s %s\n", n.c_str(), s.c_str());
  for (const auto& [old_name, n] : reg.aliases())
    std::fprintf(to, "  %-10s old name of %s (still accepted, with a warning)\n", old_name.c_str(), n.c_str());
}
}  // namespace

int cmd_component(int argc, char** argv) {
  const runtime::dds::Registry reg = component_registry();
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string first = argv[1];
  if (first == "--help" || first == "-h" || first == "--list") {
    usage(stdout);
    return 0;
  }
  // --check: configure every component (parameters, files, keys) and release it; no I/O, no
  // run. For validating a vehicle's parameter files before a mission.
  bool check = false;
  if (std::string(argv[argc - 1]) == "--check") {
    check = true;
    --argc;
  }
  std::vector<std::pair<std::unique_ptr<runtime::dds::Component>, runtime::dds::Params>> comps;
  try {
    for (int i = 1; i < argc;) {
      const std::string name = argv[i];
      if (i + 2 >= argc || std::string(argv[i + 1]) != "--params") {
        std::fprintf(stderr, "sbnav component: expected '%s --params FILE'\n", name.c_str());
        return 2;
      }
      comps.emplace_back(reg.make(name), runtime::dds::Params::from_file(argv[i + 2]));
      i += 3;
      while (i < argc && std::string(argv[i]) == "--set") {
        const std::string kv = i + 1 < argc ? argv[i + 1] : "";
        const auto eq = kv.find('=');
        if (eq == std::string::npos) {
          std::fprintf(stderr, "sbnav component: expected '--set KEY=VALUE', got '--set %s'\n", kv.c_str());
          return 2;
        }
        comps.back().second.set(kv.substr(0, eq), kv.substr(eq + 1));
        i += 2;
      }
    }
  } catch (const runtime::dds::ParamError& e) {
    std::fprintf(stderr, "sbnav component: %s\n", e.what());
    return 2;
  }
  // Without a name from the launcher, the log names the components this process runs.
  if (const char* proc = std::getenv("SBNAV_PROCESS_NAME"); !proc || !*proc) {
    std::string names;
    for (const auto& [c, p] : comps) names += (names.empty() ? "" : "+") + c->name();
    log::init(names);
  }
  // Configuration errors are input errors (exit 2); anything later is a failure (exit 1).
  for (auto& [c, p] : comps) {
    try {
      c->configure(p);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sbnav component %s: %s\n", c->name().c_str(), e.what());
      for (auto& [c2, p2] : comps) c2->release();
      return 2;
    }
  }
  if (check) {
    for (auto& [c, p] : comps) {
      std::printf("%s: parameters ok (%s)\n", c->name().c_str(), p.source().c_str());
      c->release();
    }
    return 0;
  }
  std::signal(SIGINT, on_component_signal);
  std::signal(SIGTERM, on_component_signal);
  const std::string failure = runtime::dds::run_container(comps, g_stop);
  if (!failure.empty()) {
    std::fprintf(stderr, "sbnav component: %s\n", failure.c_str());
    return 1;
  }
  return 0;
}

}  // namespace sbnav::cli
