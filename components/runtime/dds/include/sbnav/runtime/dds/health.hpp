#pragma once
/// @file
/// Health of a component on rt/sbnav/health: state, counters of rejected inputs, last error.

#include <sbnav/msg/HealthPubSubTypes.h>

#include <chrono>
#include <map>
#include <string>

#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::runtime::dds {

enum class HealthState : unsigned char { kBoot = 0, kNormal = 1, kDegraded = 2, kError = 3 };

/// Transient-local, the last 32 samples (profile sbnav_transient_local_writer): a reader that matches
/// late, the recorder above all, still gets the component's first messages.
class HealthPublisher {
 public:
  HealthPublisher(Participant& p, std::string component)
      : participant_(p), component_(std::move(component)), writer_(p, kHealthTopic, "sbnav_transient_local_writer") {}

  void publish(HealthState state, const std::map<std::string, std::uint64_t>& counters,
               const std::string& last_error) {
    msg::Health h;
    h.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count());
    h.component_name(component_);
    h.state(static_cast<unsigned char>(state));
    // Samples the process's writers refused for breaking their IDL (Writer::write), first:
    // the bound below must not cut it off.
    if (const std::uint64_t refused = participant_.refused_out_of_bounds(); refused > 0) {
      msg::Counter c;
      c.name("dds.refused_out_of_bounds");
      c.value(refused);
      h.counters().push_back(c);
    }
    for (const auto& [name, value] : counters) {
      if (h.counters().size() >= 64) break;  // the IDL bound
      msg::Counter c;
      c.name(name.substr(0, 64));
      c.value(value);
      h.counters().push_back(c);
    }
    h.last_error(last_error.substr(0, 256));
    writer_.write(h);
  }
  const std::string& topic() const { return writer_.topic(); }
  std::uint64_t published() const { return writer_.published(); }
  bool wait_for_readers(int n, std::chrono::milliseconds timeout) {
    return writer_.wait_for_readers(n, timeout);
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return writer_.wait_for_acknowledgments(timeout);
  }

 private:
  Participant& participant_;
  std::string component_;
  Writer<msg::Health, msg::HealthPubSubType> writer_;
};

}  // namespace sbnav::runtime::dds
