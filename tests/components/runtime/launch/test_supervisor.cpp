// The supervisor: starts, restarts, completion, giving up, stopping, shared-memory hygiene.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "launch_test_util.hpp"

namespace sbnav::runtime::launch {
namespace {

using test::alive;
using test::child;
using test::launch_of;
using test::Running;
using test::TempDir;
using test::test_options;
using test::wait_until;
namespace fs = std::filesystem;

TEST(LaunchSupervisor, main_exiting_0_completes_and_services_get_sigterm) {
  TempDir d;
  auto main = child("main", {"--pidfile", d.str(), "--wait-for", d / "svc_b.0.pid", "--exit", "0"},
                    Role::kMain);
  Running run(launch_of(
      {child("svc_a", {"--pidfile", d.str(), "--sleep", "30"}),
       child("svc_b", {"--wait-for", d / "svc_a.0.pid", "--pidfile", d.str(), "--sleep", "30"}),
       main}));
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kCompleted) << r.table();
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.exit_status(), 0);
  ASSERT_EQ(r.processes.size(), 3u);
  const ProcessReport& m = *r.find("main");
  EXPECT_EQ(m.state, ProcessState::kExited);
  EXPECT_TRUE(m.last.success());
  EXPECT_EQ(m.starts, 1);
  for (const std::string name : {"svc_a", "svc_b"}) {
    const ProcessReport& s = *r.find(name);
    EXPECT_EQ(s.state, ProcessState::kStopped) << name;
    EXPECT_EQ(s.last.kind, ExitStatus::Kind::kSignaled) << name;
    EXPECT_EQ(s.last.signal, SIGTERM) << name;
    ASSERT_EQ(s.pids.size(), 1u);
    EXPECT_EQ(s.pids[0], *d.pid(name + ".0.pid"));
    EXPECT_FALSE(alive(s.pids[0])) << name;
    EXPECT_NE(::kill(s.pids[0], 0), 0) << name << " was not reaped";
  }
  EXPECT_NE(r.table().find("svc_a"), std::string::npos);
}

TEST(LaunchSupervisor, a_disabled_process_is_not_started) {
  TempDir d;
  auto off = child("off", {"--pidfile", d.str(), "--sleep", "30"});
  off.enabled = false;
  Running run(launch_of({child("main", {"--pidfile", d.str(), "--exit", "0"}, Role::kMain), off}));
  const LaunchReport r = run.join();
  EXPECT_TRUE(r.ok()) << r.table();
  EXPECT_EQ(r.processes.size(), 1u);
  EXPECT_EQ(r.find("off"), nullptr);
  EXPECT_FALSE(std::filesystem::exists(d / "off.0.pid"));
}

TEST(LaunchSupervisor, service_killed_by_sigkill_is_restarted_and_the_launch_goes_on) {
  TempDir d;
  Running run(launch_of({child("svc", {"--pidfile", d.str(), "--sleep", "30"}),
                         child("other", {"--pidfile", d.str(), "--sleep", "30"})}));
  const auto first = d.pid("svc.0.pid");
  ASSERT_TRUE(first);
  ASSERT_EQ(::kill(*first, SIGKILL), 0);
  const auto second = d.pid("svc.1.pid");
  ASSERT_TRUE(second) << "svc was not restarted";
  EXPECT_NE(*first, *second);
  EXPECT_TRUE(alive(*second));
  const LaunchReport live = run.supervisor().status();
  EXPECT_EQ(live.outcome, Outcome::kRunning);
  EXPECT_EQ(live.find("svc")->restarts, 1);
  EXPECT_EQ(live.find("svc")->starts, 2);
  EXPECT_EQ(live.find("svc")->state, ProcessState::kRunning);
  EXPECT_EQ(live.find("other")->starts, 1);
  const auto other = d.pid("other.0.pid");
  ASSERT_TRUE(other);
  EXPECT_TRUE(alive(*other)) << "a restart must not touch the other processes";

  const LaunchReport r = run.stop();
  EXPECT_EQ(r.outcome, Outcome::kStopped) << r.table();
  const ProcessReport& s = *r.find("svc");
  EXPECT_EQ(s.restarts, 1);
  EXPECT_EQ(s.pids, (std::vector<pid_t>{*first, *second}));
  EXPECT_FALSE(alive(*second));
  EXPECT_FALSE(alive(*other));
}

TEST(LaunchSupervisor, child_that_always_fails_gives_up_after_max_restarts) {
  TempDir d;
  auto bad = child("bad", {"--pidfile", d.str(), "--exit", "1"});
  bad.restart.max_restarts = 2;
  Running run(launch_of({bad, child("svc", {"--pidfile", d.str(), "--sleep", "30"})}));
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kFailed) << r.table();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.exit_status(), 1);
  const ProcessReport& b = *r.find("bad");
  EXPECT_EQ(b.starts, 3);
  EXPECT_EQ(b.restarts, 2);
  EXPECT_EQ(b.pids.size(), 3u);
  EXPECT_EQ(b.state, ProcessState::kFailed);
  EXPECT_EQ(b.last.kind, ExitStatus::Kind::kExited);
  EXPECT_EQ(b.last.code, 1);
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(fs::exists(d / ("bad." + std::to_string(k) + ".pid"))) << k;
  EXPECT_FALSE(fs::exists(d / "bad.3.pid"));
  EXPECT_NE(r.message.find("bad gave up after 2 restarts"), std::string::npos) << r.message;
  EXPECT_EQ(r.find("svc")->state, ProcessState::kStopped);
  EXPECT_FALSE(alive(r.find("svc")->pids.at(0)));
}

TEST(LaunchSupervisor, crash_by_a_signal_is_restarted_and_a_service_exiting_0_is_not) {
  TempDir d;
  auto crash = child("crash", {"--pidfile", d.str(), "--crash"});
  crash.restart.max_restarts = 1;
  Running run(launch_of({crash, child("once", {"--pidfile", d.str(), "--exit", "0"})}));
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kFailed) << r.table();
  EXPECT_EQ(r.find("crash")->starts, 2);
  EXPECT_EQ(r.find("crash")->last.signal, SIGSEGV);
  EXPECT_EQ(r.find("once")->starts, 1);
  EXPECT_EQ(r.find("once")->state, ProcessState::kExited);
}

TEST(LaunchSupervisor, without_a_main_the_launch_ends_when_every_process_exited_0) {
  TempDir d;
  Running run(launch_of({child("a", {"--exit", "0"}), child("b", {"--sleep", "0.1"})}));
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kCompleted) << r.table();
  EXPECT_EQ(r.find("b")->state, ProcessState::kExited);
}

TEST(LaunchSupervisor, request_stop_kills_a_child_ignoring_sigterm_after_the_grace) {
  TempDir d;
  Running run(
      launch_of({child("stubborn", {"--ignore-term", "--pidfile", d.str(), "--sleep", "30"}),
                 child("polite", {"--pidfile", d.str(), "--sleep", "30"})},
                0.3));
  const auto stubborn = d.pid("stubborn.0.pid");
  const auto polite = d.pid("polite.0.pid");
  ASSERT_TRUE(stubborn && polite);
  const LaunchReport r = run.stop();
  EXPECT_EQ(r.outcome, Outcome::kStopped) << r.table();
  EXPECT_EQ(r.exit_status(), 0);
  EXPECT_EQ(r.find("stubborn")->last.signal, SIGKILL);
  EXPECT_EQ(r.find("polite")->last.signal, SIGTERM);
  EXPECT_EQ(r.find("stubborn")->state, ProcessState::kStopped);
  EXPECT_FALSE(alive(*stubborn));
  EXPECT_FALSE(alive(*polite));
}

TEST(LaunchSupervisor, stop_stages_stop_in_order_and_a_later_stage_outlives_an_earlier_one) {
  TempDir d;
  auto early = child("early", {"--ignore-term", "--pidfile", d.str(), "--sleep", "30"});
  auto late = child("late", {"--pidfile", d.str(), "--sleep", "30"});
  late.stop_stage = 1;
  std::ostringstream log;
  SupervisorOptions o = test_options();
  o.log = &log;
  Running run(launch_of({late, early}, 0.4), o);
  const auto early_pid = d.pid("early.0.pid");
  const auto late_pid = d.pid("late.0.pid");
  ASSERT_TRUE(early_pid && late_pid);
  const LaunchReport r = run.stop();
  EXPECT_EQ(r.outcome, Outcome::kStopped) << r.table();
  EXPECT_EQ(r.find("early")->last.signal, SIGKILL);  // ignored SIGTERM, killed after the grace
  EXPECT_EQ(r.find("late")->last.signal, SIGTERM);   // got SIGTERM only then, and obeyed
  const std::string text = log.str();
  const auto s0 = text.find("stopping stage 0"), k0 = text.find("early: still running, SIGKILL"),
             s1 = text.find("stopping stage 1");
  ASSERT_NE(s0, std::string::npos) << text;
  ASSERT_NE(k0, std::string::npos) << text;
  ASSERT_NE(s1, std::string::npos) << text;
  EXPECT_LT(s0, k0);
  EXPECT_LT(k0, s1);
  EXPECT_FALSE(alive(*early_pid));
  EXPECT_FALSE(alive(*late_pid));
}

TEST(LaunchSupervisor, stop_sends_sigterm_to_the_whole_process_group) {
  test::become_subreaper();
  TempDir d;
  Running run(launch_of(
      {child("parent", {"--grandchild", d.str(), "--pidfile", d.str(), "--sleep", "30"})}));
  const auto parent = d.pid("parent.0.pid");
  const auto grandchild = d.pid("parent.grandchild.pid");
  ASSERT_TRUE(parent && grandchild);
  EXPECT_EQ(::getpgid(*grandchild), *parent);
  const LaunchReport r = run.stop();
  EXPECT_EQ(r.outcome, Outcome::kStopped);
  EXPECT_FALSE(alive(*parent));
  EXPECT_TRUE(wait_until([&] { return fs::exists(d / "parent.grandchild.term"); }, 5.0))
      << "the grandchild got no SIGTERM";
  EXPECT_TRUE(test::reap(*grandchild, 5.0));
  EXPECT_FALSE(alive(*grandchild));
}

TEST(LaunchSupervisor, when_a_leader_exits_the_rest_of_its_group_is_killed) {
  test::become_subreaper();
  TempDir d;
  auto p = child("parent", {"--grandchild", d.str(), "--pidfile", d.str(), "--wait-for", d / "go",
                            "--exit", "0"});
  Running run(launch_of({p, child("svc", {"--sleep", "30"})}));
  const auto grandchild = d.pid("parent.grandchild.pid");
  ASSERT_TRUE(grandchild);
  std::ofstream(d / "go").put('\n');
  ASSERT_TRUE(wait_until(
      [&] { return run.supervisor().status().find("parent")->state == ProcessState::kExited; }));
  EXPECT_TRUE(test::reap(*grandchild, 5.0)) << "the grandchild survived its leader";
  EXPECT_FALSE(alive(*grandchild));
  EXPECT_FALSE(fs::exists(d / "parent.grandchild.term")) << "SIGKILL, not SIGTERM";
  run.stop();
}

TEST(LaunchSupervisor, sigint_to_the_launcher_stops_everything_and_reports_130) {
  TempDir d;
  SupervisorOptions o = test_options();
  o.handle_signals = true;
  Running run(launch_of({child("svc", {"--pidfile", d.str(), "--sleep", "30"})}), o);
  const auto pid = d.pid("svc.0.pid");
  ASSERT_TRUE(pid);
  ASSERT_EQ(::kill(::getpid(), SIGINT), 0);
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kInterrupted) << r.table();
  EXPECT_EQ(r.signal, SIGINT);
  EXPECT_EQ(r.exit_status(), 130);
  EXPECT_FALSE(alive(*pid));
  // The handler is gone with run(): the default disposition is back.
  struct sigaction now {};
  ::sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

TEST(LaunchSupervisor, request_stop_before_run_starts_nothing) {
  TempDir d;
  Supervisor sup(launch_of({child("svc", {"--pidfile", d.str(), "--sleep", "30"})}),
                 test_options());
  sup.request_stop();
  const LaunchReport r = sup.run();
  EXPECT_EQ(r.outcome, Outcome::kStopped);
  EXPECT_EQ(r.find("svc")->starts, 0);
  EXPECT_FALSE(fs::exists(d / "svc.0.pid"));
  EXPECT_THROW(sup.run(), std::logic_error);
}

TEST(LaunchSupervisor, a_command_that_cannot_be_found_fails_before_anything_starts) {
  TempDir d;
  ProcessSpec missing;
  missing.name = "missing";
  missing.command = {"no_such_program_sbnav"};
  Running run(launch_of({child("svc", {"--pidfile", d.str(), "--sleep", "30"}), missing}));
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kFailed);
  EXPECT_NE(r.message.find("no_such_program_sbnav"), std::string::npos) << r.message;
  EXPECT_EQ(r.find("svc")->starts, 0);
  EXPECT_EQ(r.find("missing")->state, ProcessState::kFailed);
}

TEST(LaunchSupervisor, children_get_the_environment_and_output_goes_to_the_file) {
  TempDir d;
  auto p = child("env_probe",
                 {"--print-env", "SBNAV_PROCESS_NAME", "--print-env", "SBNAV_LAUNCH_RESTART",
                  "--print-env", "FROM_LAUNCH", "--print-env", "FROM_PROCESS", "--exit", "1"});
  p.restart.max_restarts = 1;
  p.env = {{"FROM_PROCESS", "p"}, {"FROM_LAUNCH", "overridden"}};
  p.output = Output::kFile;
  p.output_path = d / "logs/env_probe.log";
  auto quiet = child("quiet", {"--print-env", "FROM_LAUNCH", "--exit", "0"});
  quiet.output = Output::kDiscard;
  LaunchSpec l = launch_of({p, quiet});
  l.env = {{"FROM_LAUNCH", "l"}};
  Running run(l);
  const LaunchReport r = run.join();
  EXPECT_EQ(r.find("env_probe")->starts, 2);
  EXPECT_EQ(test::slurp(d / "logs/env_probe.log"),
            "SBNAV_PROCESS_NAME=env_probe\nSBNAV_LAUNCH_RESTART=0\nFROM_LAUNCH=overridden\n"
            "FROM_PROCESS=p\n"
            "SBNAV_PROCESS_NAME=env_probe\nSBNAV_LAUNCH_RESTART=1\nFROM_LAUNCH=overridden\n"
            "FROM_PROCESS=p\n");
}

// unique_participant_ids: every start, restarts included, gets its own participant id, so a
// restarted process never takes the DDS ports its dead predecessor's peers still remember.
TEST(LaunchSupervisor, unique_participant_ids_gives_every_start_its_own_id) {
  TempDir d;
  auto p = child("restarted", {"--print-env", "SBNAV_PARTICIPANT_ID", "--exit", "1"});
  p.restart.max_restarts = 2;
  p.output = Output::kFile;
  p.output_path = d / "restarted.log";
  auto other = child("other", {"--print-env", "SBNAV_PARTICIPANT_ID", "--exit", "0"});
  other.output = Output::kFile;
  other.output_path = d / "other.log";
  LaunchSpec l = launch_of({p, other});
  l.unique_participant_ids = true;
  Running run(l);
  run.join();
  std::set<std::string> ids;
  std::istringstream lines(test::slurp(d / "restarted.log") + test::slurp(d / "other.log"));
  for (std::string line; std::getline(lines, line);) {
    ASSERT_EQ(line.rfind("SBNAV_PARTICIPANT_ID=", 0), 0u) << line;
    EXPECT_TRUE(ids.insert(line).second) << "given twice: " << line;
  }
  EXPECT_EQ(ids.size(), 4u);  // three starts of one, one of the other
  // Without it, Fast DDS chooses (the variable is not set).
  auto plain = child("plain", {"--print-env", "SBNAV_PARTICIPANT_ID", "--exit", "0"});
  plain.output = Output::kFile;
  plain.output_path = d / "plain.log";
  Running run2(launch_of({plain}));
  run2.join();
  EXPECT_EQ(test::slurp(d / "plain.log"), "SBNAV_PARTICIPANT_ID unset\n");
}

// A process with a start delay, listed first, starts after one listed later without a delay
// has run (it sees that one's pid file), as a first start: SBNAV_LAUNCH_RESTART=0, no restart.
TEST(LaunchSupervisor, a_start_delay_starts_a_process_after_the_undelayed_ones) {
  TempDir d;
  ProcessSpec late;
  late.name = "late";
  late.command = {"/bin/sh", "-c",
                  "if test -e " + (d / "early.0.pid") + "; then w=after; else w=before; fi; "
                  "echo \"$w $SBNAV_LAUNCH_RESTART\" > " + (d / "late.txt")};
  late.start_delay_s = 0.3;
  auto early = child("early", {"--pidfile", d.str(), "--wait-for", d / "late.txt", "--exit", "0"},
                     Role::kMain);
  Running run(launch_of({late, early}));
  const LaunchReport& r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kCompleted) << r.table();
  EXPECT_EQ(test::slurp(d / "late.txt"), "after 0\n");
  const ProcessReport& l = *r.find("late");
  EXPECT_EQ(l.starts, 1);
  EXPECT_EQ(l.restarts, 0);
  EXPECT_EQ(l.state, ProcessState::kExited);
  // Validated like the rest when built in memory.
  late.start_delay_s = -1.0;
  EXPECT_THROW(Supervisor(launch_of({late})), LaunchError);
}

// A launch that ends inside a process's start delay reports that process as not started, with
// the reason, never as "pending" (which would read as if it still might start).
TEST(LaunchSupervisor, a_process_whose_start_delay_outlasts_the_launch_is_reported_not_started) {
  TempDir d;
  ProcessSpec late;
  late.name = "late";
  late.command = {"/bin/sh", "-c", "echo started > " + (d / "late.txt")};
  late.start_delay_s = 60.0;
  auto main = child("main", {"--exit", "0"}, Role::kMain);
  Running run(launch_of({late, main}));
  const LaunchReport& r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kCompleted) << r.table();
  const ProcessReport& l = *r.find("late");
  EXPECT_EQ(l.state, ProcessState::kNotStarted);
  EXPECT_STREQ(to_string(l.state), "not started");
  EXPECT_EQ(l.starts, 0);
  EXPECT_TRUE(l.pids.empty());
  EXPECT_NE(l.why.find("every main process exited 0"), std::string::npos) << l.why;
  EXPECT_NE(l.why.find("start delay of 60 s"), std::string::npos) << l.why;
  EXPECT_FALSE(fs::exists(d / "late.txt"));
  const std::string table = r.table();
  EXPECT_EQ(table.find("pending"), std::string::npos) << table;
  EXPECT_NE(table.find("late: not started: the launch ended"), std::string::npos) << table;
  // A process that did start has no reason attached.
  EXPECT_TRUE(r.find("main")->why.empty());
}

TEST(LaunchSupervisor, sbnav_as_first_word_runs_the_configured_executable) {
  TempDir d;
  ProcessSpec p;
  p.name = "via_sbnav";
  p.role = Role::kMain;
  p.command = {"sbnav", "--pidfile", d.str(), "--exit", "0"};
  SupervisorOptions o = test_options();
  o.sbnav_executable = test::kChild;
  Running run(launch_of({p}), o);
  const LaunchReport r = run.join();
  EXPECT_EQ(r.outcome, Outcome::kCompleted) << r.table();
  EXPECT_TRUE(fs::exists(d / "via_sbnav.0.pid"));
}

TEST(LaunchShm, files_of_a_child_killed_by_sigkill_are_removed_and_older_ones_kept) {
  TempDir d;
  const std::string shm = d / "shm";
  fs::create_directories(shm);
  for (const std::string f : {"fastrtps_before", "sem.fastrtps_before", "unrelated"})
    std::ofstream(shm + "/" + f).put('x');
  auto writer = child("writer", {"--touch", shm + "/fastrtps_test_%p", "--touch",
                                 shm + "/sem.fastrtps_test_%p_mutex", "--touch", shm + "/other_%p",
                                 "--pidfile", d.str(), "--sleep", "30"});
  auto reader = child("reader", {"--hold", shm + "/fast_datasharing_live_%p", "--pidfile", d.str(),
                                 "--sleep", "30"});
  SupervisorOptions o = test_options();
  o.shm.enabled = true;
  o.shm.dir = shm;
  Running run(launch_of({writer, reader}), o);
  const auto w0 = d.pid("writer.0.pid");
  const auto rd = d.pid("reader.0.pid");
  ASSERT_TRUE(w0 && rd);
  const std::string w0_seg = shm + "/fastrtps_test_" + std::to_string(*w0);
  const std::string w0_sem = shm + "/sem.fastrtps_test_" + std::to_string(*w0) + "_mutex";
  const std::string live = shm + "/fast_datasharing_live_" + std::to_string(*rd);
  ASSERT_TRUE(fs::exists(w0_seg) && fs::exists(w0_sem) && fs::exists(live));
  ASSERT_EQ(::kill(*w0, SIGKILL), 0);
  const auto w1 = d.pid("writer.1.pid");
  ASSERT_TRUE(w1);
  EXPECT_FALSE(fs::exists(w0_seg));
  EXPECT_FALSE(fs::exists(w0_sem));
  EXPECT_TRUE(fs::exists(shm + "/other_" + std::to_string(*w0))) << "not a Fast DDS name";
  EXPECT_TRUE(fs::exists(live)) << "held open by a live process";
  EXPECT_TRUE(fs::exists(shm + "/fastrtps_test_" + std::to_string(*w1)));
  EXPECT_EQ(run.supervisor().status().find("writer")->shm_removed, 2);

  const LaunchReport r = run.stop();
  EXPECT_FALSE(fs::exists(live)) << "the final stop removes what the launch left";
  EXPECT_FALSE(fs::exists(shm + "/fastrtps_test_" + std::to_string(*w1)));
  for (const std::string f : {"fastrtps_before", "sem.fastrtps_before", "unrelated"})
    EXPECT_TRUE(fs::exists(shm + "/" + f)) << f;
  EXPECT_EQ(r.shm_removed.size(), 5u) << r.table();
  EXPECT_EQ(r.find("writer")->shm_removed, 2);
  EXPECT_NE(r.table().find("removed 5 leftover shared-memory files"), std::string::npos)
      << r.table();
}

// The port a process took (--port-lock: as Fast DDS's SHM transport takes one) stays taken by
// the launcher after the process is killed: its restart shifts past it, as past a live peer's.
// Without it the restart takes the dead port over, and peers still writing into the dead
// process's segment lose it silently (ShmHygiene::hold_dead_ports).
TEST(LaunchShm, a_killed_process_s_port_is_held_so_its_restarts_take_other_ports) {
  for (const bool hold : {true, false}) {
    SCOPED_TRACE(hold ? "holding dead ports" : "not holding");
    TempDir d;
    const std::string shm = d / "shm";
    fs::create_directories(shm);
    auto sim = child("sim", {"--port-lock", shm, "7411", d.str(), "--pidfile", d.str(), "--sleep", "30"});
    auto peer = child("peer", {"--port-lock", shm, "7413", d.str(), "--pidfile", d.str(), "--sleep", "30"});
    SupervisorOptions o = test_options();
    o.shm.enabled = true;
    o.shm.dir = shm;
    o.shm.hold_dead_ports = hold;
    Running run(launch_of({sim, peer}), o);
    ASSERT_TRUE(d.pid("peer.0.pid"));
    EXPECT_EQ(d.pid("peer.0.port"), 7413);
    std::vector<int> ports;
    for (int start = 0; start < 3; ++start) {
      const auto pid = d.pid("sim." + std::to_string(start) + ".pid");
      ASSERT_TRUE(pid) << start;
      ports.push_back(*d.pid("sim." + std::to_string(start) + ".port"));
      if (start < 2) {
        ASSERT_EQ(::kill(*pid, SIGKILL), 0);
      }
    }
    const LaunchReport r = run.stop();
    if (hold) {
      EXPECT_EQ(ports, (std::vector<int>{7411, 7415, 7417})) << "past the held ports and the live peer's";
      EXPECT_EQ(r.find("sim")->shm_ports_held, (std::vector<unsigned>{7411, 7415}));
    } else {
      EXPECT_EQ(ports, (std::vector<int>{7411, 7411, 7411})) << "the dead process's port taken over";
      EXPECT_TRUE(r.find("sim")->shm_ports_held.empty());
    }
    EXPECT_TRUE(r.find("peer")->shm_ports_held.empty());
    std::vector<std::string> left;
    for (const auto& f : fs::directory_iterator(shm)) left.push_back(f.path().filename().string());
    EXPECT_TRUE(left.empty()) << "the final stop releases and removes the held ports: " << left.size() << " left";
  }
}

// The cleaner holds only `fastrtps_port<N>_el` files nobody has open (a dead owner's), with a
// flock another opener cannot take, until release(); other names are removed as before.
TEST(LaunchShm, cleaner_holds_the_locks_of_dead_ports_until_release) {
  TempDir d;
  ShmHygiene cfg;
  cfg.dir = d.str();
  ShmCleaner c(cfg);
  c.snapshot();
  for (const std::string f : {"fastrtps_port7411_el", "fastrtps_port7411", "fastrtps_port7413_el", "fastrtps_portx_el",
                              "fastrtps_port99999_el", "fastrtps_port_el", "fastrtps_1f2e_el"})
    std::ofstream(d / f).put('x');
  auto removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_1f2e_el", "fastrtps_port7411", "fastrtps_port99999_el",
                                               "fastrtps_port_el", "fastrtps_portx_el"}));
  EXPECT_EQ(c.last_held(), (std::vector<unsigned>{7411, 7413}));
  const auto try_lock = [&](const std::string& f) {
    const int fd = ::open((d / f).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool ok = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    ::close(fd);
    return ok;
  };
  EXPECT_FALSE(try_lock("fastrtps_port7411_el")) << "held: a participant probing 7411 moves on";
  EXPECT_TRUE(c.clean().empty());
  EXPECT_TRUE(c.last_held().empty()) << "held once, not again";
  EXPECT_EQ(c.held(), (std::vector<unsigned>{7411, 7413}));
  // The held file removed and made anew (as Fast DDS's zombie test does): the new one is held.
  fs::remove(d / "fastrtps_port7411_el");
  std::ofstream(d / "fastrtps_port7411_el").put('x');
  EXPECT_TRUE(try_lock("fastrtps_port7411_el")) << "a new file, not held yet";
  EXPECT_TRUE(c.clean().empty());
  EXPECT_EQ(c.last_held(), (std::vector<unsigned>{7411}));
  EXPECT_FALSE(try_lock("fastrtps_port7411_el"));
  c.release();
  EXPECT_TRUE(c.held().empty());
  removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_port7411_el", "fastrtps_port7413_el"}));
  EXPECT_TRUE(c.last_held().empty()) << "nothing is held after release()";
}

// With the launch's domains given, a dead port of another domain (a concurrent launch's) is
// neither held nor removed while holding; the final clean treats it as any other file.
TEST(LaunchShm, cleaner_holds_only_ports_of_the_launch_s_domains) {
  TempDir d;
  ShmHygiene cfg;
  cfg.dir = d.str();
  ShmCleaner c(cfg);
  c.hold_only_domains({0, 2});
  c.snapshot();
  // 7411: domain 0; 7661: domain 1; 7911: domain 2; 7399: below every domain.
  for (const std::string f : {"fastrtps_port7411_el", "fastrtps_port7661_el", "fastrtps_port7911_el", "fastrtps_port7399_el"})
    std::ofstream(d / f).put('x');
  EXPECT_TRUE(c.clean().empty());
  EXPECT_EQ(c.last_held(), (std::vector<unsigned>{7411, 7911}));
  EXPECT_TRUE(fs::exists(d / "fastrtps_port7661_el"));
  EXPECT_TRUE(fs::exists(d / "fastrtps_port7399_el"));
  c.release();
  auto removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_port7399_el", "fastrtps_port7411_el", "fastrtps_port7661_el",
                                               "fastrtps_port7911_el"}));
}

// A live port's named mutex (sem.fastrtps_port<N>_mutex) is open only while locked. Removing it
// made Fast DDS keep the port's segment for ever (~Port opens the mutex to remove it): so it
// stays while its segment is in use, and goes with its segment, or alone when it has none.
TEST(LaunchShm, cleaner_keeps_the_mutex_of_a_live_port_and_removes_it_with_its_segment) {
  TempDir d;
  ShmHygiene cfg;
  cfg.dir = d.str();
  cfg.hold_dead_ports = false;
  ShmCleaner c(cfg);
  c.snapshot();
  for (const std::string f : {"fastrtps_port7410", "sem.fastrtps_port7410_mutex", "fastrtps_port7412",
                              "sem.fastrtps_port7412_mutex", "sem.fastrtps_port7414_mutex"})
    std::ofstream(d / f).put('x');
  const int live = ::open((d / "fastrtps_port7410").c_str(), O_RDONLY | O_CLOEXEC);  // its owner
  ASSERT_GE(live, 0);
  auto removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_port7412", "sem.fastrtps_port7412_mutex",
                                               "sem.fastrtps_port7414_mutex"}));
  EXPECT_TRUE(fs::exists(d / "sem.fastrtps_port7410_mutex")) << "the live port's mutex";
  ::close(live);  // the owner ended
  removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_port7410", "sem.fastrtps_port7410_mutex"}));
}

TEST(LaunchShm, cleaner_keeps_the_snapshot_and_does_nothing_when_disabled) {
  TempDir d;
  std::ofstream(d / "fastrtps_old").put('x');
  ShmHygiene cfg;
  cfg.dir = d.str();
  ShmCleaner c(cfg);
  EXPECT_TRUE(c.clean().empty()) << "nothing before snapshot()";
  c.snapshot();
  std::ofstream(d / "fastrtps_new").put('x');
  std::ofstream(d / "fastrtps_new_el").put('x');
  std::ofstream(d / "mine").put('x');
  auto removed = c.clean();
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_new", "fastrtps_new_el"}));
  EXPECT_TRUE(fs::exists(d / "fastrtps_old"));
  EXPECT_TRUE(fs::exists(d / "mine"));
  cfg.enabled = false;
  ShmCleaner off(cfg);
  off.snapshot();
  std::ofstream(d / "fastrtps_other").put('x');
  EXPECT_TRUE(off.clean().empty());
  EXPECT_TRUE(fs::exists(d / "fastrtps_other"));
}

}  // namespace
}  // namespace sbnav::runtime::launch
