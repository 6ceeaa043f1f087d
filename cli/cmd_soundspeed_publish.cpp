// sbnav soundspeed publish: a CTD stand-in, one SoundSpeedProfile message for a vehicle's
// estimators, on the latched (transient-local) topic; --hold keeps it there for late readers.

#include <sbnav/msg/SoundSpeedProfilePubSubTypes.h>

#include <csignal>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/estimator/sound_speed.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/topics.hpp"

namespace sbnav::cli {
namespace {

std::atomic<bool> g_stop_requested{false};
void on_stop_signal(int) { g_stop_requested = true; }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int cmd_soundspeed_publish(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("profile", po::value<std::string>()->required(), "CSV file of depth_m,c_mps rows")(
      "auv", po::value<std::string>()->required(), "vehicle whose estimators take it")(
      "ns", po::value<std::string>()->default_value(""), "topic namespace (a simulated world)")(
      "stamp-ns", po::value<std::int64_t>(),
      "instant it applies from (ns; default: now, UTC, as a vehicle's clock; a simulation's "
      "mission time starts at 0)")(
      "source", po::value<std::string>()->default_value("ctd"), "who measured it (64 characters at most)")(
      "readers", po::value<int>()->default_value(1),
      "wait for this many readers: the vehicle's estimator, plus a recorder if one runs (2 in "
      "sbnav run)")(
      "hold", po::value<double>()->default_value(0.0),
      "seconds to stay after the acknowledgment (-1: until SIGINT / SIGTERM): the topic is "
      "transient-local, so an estimator that starts or restarts meanwhile still gets the profile")(
      "timeout", po::value<double>()->default_value(10.0), "seconds to wait for them and their acknowledgment");
  po::positional_options_description pos;
  pos.add("profile", 1);
  const std::string usage = "sbnav soundspeed publish PROFILE.csv --auv NAME [--ns NS] [--stamp-ns N]";
  auto p = parse_options(argc, argv, usage, desc, pos,
                         "Publishes the profile once on rt/sbnav/[NS/]NAME/sound_speed, after its readers\n"
                         "matched, and waits until they acknowledged it (--hold: and stays, so that a\n"
                         "reader matching later gets it too). An estimator whose range_model\n"
                         "has a sound_speed_profile corrects the ranges stamped from --stamp-ns on with it.\n"
                         "Exit status: 0 acknowledged, 1 no reader or no acknowledgment in time, 2 bad\n"
                         "usage or invalid profile.");
  if (p.exit_status) return *p.exit_status;
  const std::string source = p.vm["source"].as<std::string>();
  const double timeout_s = p.vm["timeout"].as<double>();
  const int readers = p.vm["readers"].as<int>();
  const double hold_s = p.vm["hold"].as<double>();
  if (source.size() > 64 || !(timeout_s > 0.0 && timeout_s <= 3600.0) || readers < 0 ||
      !(hold_s == -1.0 || (hold_s >= 0.0 && hold_s <= 1e6))) {
    std::cerr << "sbnav soundspeed publish: --source is at most 64 characters, --timeout in (0, 3600] s, "
                 "--readers >= 0, --hold -1 or in [0, 1e6] s\n";
    return 2;
  }
  msg::SoundSpeedProfile m;
  try {
    const estimator::SoundSpeedProfile profile = estimator::load_profile_csv(p.vm["profile"].as<std::string>());
    std::vector<double> depth, c;
    for (const auto& pt : profile.points()) {
      depth.push_back(pt.depth_m);
      c.push_back(pt.c_mps);
    }
    m.depth_m(depth);
    m.c_mps(c);
  } catch (const estimator::ProfileError& e) {
    std::cerr << "sbnav soundspeed publish: invalid profile: " << e.what() << "\n";
    return 2;
  }
  m.stamp_ns(p.vm.count("stamp-ns") ? p.vm["stamp-ns"].as<std::int64_t>()
                                    : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                          std::chrono::system_clock::now().time_since_epoch())
                                          .count());
  m.source(source);
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(timeout_s * 1000.0));
  const std::string topic = runtime::dds::topic_name(p.vm["ns"].as<std::string>(), p.vm["auv"].as<std::string>(), "sound_speed");
  try {
    runtime::dds::Participant part("ctd");
    runtime::dds::Writer<msg::SoundSpeedProfile, msg::SoundSpeedProfilePubSubType> w(part, topic,
                                                                                 runtime::dds::kLatchedWriterProfile);
    if (readers > 0 && !w.wait_for_readers(readers, timeout)) {
      std::cerr << "sbnav soundspeed publish: fewer than " << readers << " readers on " << topic << "\n";
      return 1;
    }
    w.write(m);
    if (!w.wait_for_acknowledgments(timeout)) {
      std::cerr << "sbnav soundspeed publish: not acknowledged on " << topic << "\n";
      return 1;
    }
    std::printf("published %zu points on %s from %lld ns\n", m.depth_m().size(), topic.c_str(),
                static_cast<long long>(m.stamp_ns()));
    std::fflush(stdout);
    if (hold_s != 0.0) {
      install_stop_handlers();
      const auto until = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<std::int64_t>(std::max(hold_s, 0.0) * 1000.0));
      while (!g_stop_requested.load() && (hold_s < 0.0 || std::chrono::steady_clock::now() < until))
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      w.wait_for_acknowledgments(timeout);  // a reader that matched while holding got it
    }
  } catch (const std::exception& e) {
    std::cerr << "sbnav soundspeed publish: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace sbnav::cli
