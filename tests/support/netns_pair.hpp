#pragma once
// Two network namespaces A and B joined by a veth pair, <subnet>.1/24 in A and <subnet>.2/24
// in B, loopback up, no other route (no multicast). Removed with their veth ends on every
// path. For tests that need root; create_namespaces() tells when they cannot run.

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "process.hpp"

namespace sbnav::test {

class NetnsPair {
 public:
  /// `tag`: two letters naming the test in the namespace and interface names; `subnet`: the
  /// first three octets; `index` (0-9): several pairs in one test.
  NetnsPair(const std::string& tag, const std::string& subnet, int index = 0) : subnet_(subnet) {
    const std::string id = std::to_string(::getpid()) + "-" + std::to_string(index);
    a_ = "sbnav-" + tag + "-" + id + "-a";
    b_ = "sbnav-" + tag + "-" + id + "-b";
    const std::string short_id = std::to_string(::getpid() % 1000000) + std::to_string(index);
    veth_a_ = "sb" + tag + short_id + "a";  // interface names: at most 15 characters
    veth_b_ = "sb" + tag + short_id + "b";
  }
  ~NetnsPair() {
    if (made_a_) run_command("ip netns del " + a_);  // takes its veth end along
    if (made_b_) run_command("ip netns del " + b_);
    // A veth still in the root namespace (failure before it moved): the pair goes with it.
    run_command("ip link del " + veth_a_ + " 2>/dev/null");
  }
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  /// "" or why not (no root, no ip netns here).
  std::string create_namespaces() {
    auto r = run_command("ip netns add " + a_);
    if (r.status != 0) return "ip netns add " + a_ + ": " + r.output;
    made_a_ = true;
    r = run_command("ip netns add " + b_);
    if (r.status != 0) return "ip netns add " + b_ + ": " + r.output;
    made_b_ = true;
    return "";
  }
  /// The veth, its addresses, everything up: "" or the failing command and its output.
  std::string connect() {
    const std::vector<std::string> steps = {
        "ip link add " + veth_a_ + " type veth peer name " + veth_b_,
        "ip link set " + veth_a_ + " netns " + a_,
        "ip link set " + veth_b_ + " netns " + b_,
        "ip -n " + a_ + " addr add " + address_a() + "/24 dev " + veth_a_,
        "ip -n " + b_ + " addr add " + address_b() + "/24 dev " + veth_b_,
        "ip -n " + a_ + " link set " + veth_a_ + " up",
        "ip -n " + b_ + " link set " + veth_b_ + " up",
        "ip -n " + a_ + " link set lo up",
        "ip -n " + b_ + " link set lo up",
    };
    for (const auto& s : steps) {
      const auto r = run_command(s);
      if (r.status != 0) return s + ": " + r.output;
    }
    return "";
  }
  /// Both of the above: "" or the first error.
  std::string create() {
    const std::string why = create_namespaces();
    return why.empty() ? connect() : why;
  }
  /// `ip -n A link set VETH down|up`: "" or the error.
  std::string set_link(bool up) const {
    const std::string s = "ip -n " + a_ + " link set " + veth_a_ + (up ? " up" : " down");
    const auto r = run_command(s);
    return r.status == 0 ? "" : s + ": " + r.output;
  }
  /// The command prefix that runs in A (B), or `argv` behind it.
  std::vector<std::string> in_a(std::vector<std::string> argv = {}) const { return in(a_, argv); }
  std::vector<std::string> in_b(std::vector<std::string> argv = {}) const { return in(b_, argv); }
  std::string address_a() const { return subnet_ + ".1"; }
  std::string address_b() const { return subnet_ + ".2"; }
  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& veth_b() const { return veth_b_; }
  /// Bytes received on B's veth end so far (-1 if unreadable).
  long long rx_bytes_b() const {
    const auto r = run_command("ip netns exec " + b_ + " cat /sys/class/net/" + veth_b_ + "/statistics/rx_bytes");
    return r.status == 0 ? std::atoll(r.output.c_str()) : -1;
  }

 private:
  static std::vector<std::string> in(const std::string& ns, std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"ip", "netns", "exec", ns});
    return argv;
  }
  std::string subnet_, a_, b_, veth_a_, veth_b_;
  bool made_a_ = false, made_b_ = false;
};

}  // namespace sbnav::test
