// Launch files: parsing, validation and command resolution.

#include <gtest/gtest.h>

#include <fstream>

#include "launch_test_util.hpp"
#include "sbnav/runtime/launch/spec.hpp"

namespace sbnav::runtime::launch {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

const std::string kGood = R"(launch: demo
grace_s: 2.5
unique_participant_ids: true
env: {FASTRTPS_DEFAULT_PROFILES_FILE: /path/x.xml}
processes:
  - name: sim
    command: [sbnav, component, sim, --params, sim.yaml]
    env: {KEY: value, LEVEL: 3}
    role: main
    restart:
      max_restarts: 4
      backoff_s: 0.25
      backoff_max_s: 2
    output: logs/sim.log
  - name: est_1
    command: [estimator]
    output: discard
    stop_stage: 2
  - name: plain
    command: [/bin/true]
    start_delay_s: 1.5
)";

/// The LaunchError message of parsing `text` ("" when it parses).
std::string error_of(const std::string& text) {
  try {
    parse_launch(text, "t.yaml");
  } catch (const LaunchError& e) {
    return e.what();
  }
  return "";
}

const std::string kHead = "launch: t\nprocesses:\n  - name: a\n    command: [x]\n";

TEST(LaunchParse, good_file_gives_every_field) {
  const LaunchSpec l = parse_launch(kGood, "good.yaml");
  EXPECT_EQ(l.name, "demo");
  EXPECT_EQ(l.source, "good.yaml");
  EXPECT_DOUBLE_EQ(l.grace_s, 2.5);
  EXPECT_TRUE(l.unique_participant_ids);
  EXPECT_EQ(l.env.at("FASTRTPS_DEFAULT_PROFILES_FILE"), "/path/x.xml");
  ASSERT_EQ(l.processes.size(), 3u);
  const ProcessSpec& sim = l.processes[0];
  EXPECT_EQ(sim.name, "sim");
  EXPECT_EQ(sim.command,
            (std::vector<std::string>{"sbnav", "component", "sim", "--params", "sim.yaml"}));
  EXPECT_EQ(sim.env.at("KEY"), "value");
  EXPECT_EQ(sim.env.at("LEVEL"), "3");
  EXPECT_EQ(sim.role, Role::kMain);
  EXPECT_EQ(sim.restart.max_restarts, 4);
  EXPECT_EQ(sim.stop_stage, 0);
  EXPECT_EQ(l.processes[1].stop_stage, 2);
  EXPECT_DOUBLE_EQ(sim.restart.backoff_s, 0.25);
  EXPECT_DOUBLE_EQ(sim.restart.backoff_max_s, 2.0);
  EXPECT_EQ(sim.output, Output::kFile);
  EXPECT_EQ(sim.output_path, "logs/sim.log");
  EXPECT_EQ(l.processes[1].output, Output::kDiscard);
  EXPECT_EQ(l.processes[1].role, Role::kService);
  EXPECT_EQ(l.processes[2].output, Output::kInherit);
  EXPECT_DOUBLE_EQ(l.processes[2].start_delay_s, 1.5);
  EXPECT_DOUBLE_EQ(sim.start_delay_s, 0.0);
  EXPECT_NO_THROW(validate(l));
}

TEST(LaunchParse, a_process_with_enabled_false_is_read_and_marked_off) {
  const LaunchSpec s = parse_launch("launch: x\nprocesses:\n  - name: a\n    command: [/bin/true]\n"
                                    "  - name: b\n    command: [/bin/true]\n    enabled: false\n", "t.yaml");
  ASSERT_EQ(s.processes.size(), 2u);
  EXPECT_TRUE(s.processes[0].enabled);
  EXPECT_FALSE(s.processes[1].enabled);
  EXPECT_NE(error_of("launch: x\nprocesses:\n  - name: a\n    command: [/bin/true]\n    enabled: maybe\n"), "");
}

TEST(LaunchParse, defaults_are_documented_values) {
  const LaunchSpec l = parse_launch(kHead, "t.yaml");
  EXPECT_DOUBLE_EQ(l.grace_s, 5.0);
  EXPECT_FALSE(l.unique_participant_ids);
  EXPECT_TRUE(l.env.empty());
  const ProcessSpec& p = l.processes.at(0);
  EXPECT_EQ(p.role, Role::kService);
  EXPECT_EQ(p.restart.max_restarts, 3);
  EXPECT_DOUBLE_EQ(p.restart.backoff_s, 0.5);
  EXPECT_DOUBLE_EQ(p.restart.backoff_max_s, 8.0);
  EXPECT_EQ(p.output, Output::kInherit);
}

TEST(LaunchParse, unknown_key_is_an_error_naming_key_and_line) {
  const std::string e = error_of(kHead + "    restart: {max_restart: 2}\n");
  EXPECT_NE(e.find("t.yaml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("'processes[0].restart.max_restart'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  const std::string top =
      error_of("launch: t\ngrace: 3\nprocesses:\n  - {name: a, command: [x]}\n");
  EXPECT_NE(top.find("t.yaml:2:1: 'grace': unknown key"), std::string::npos) << top;
}

TEST(LaunchParse, wrong_types_are_errors_naming_key_and_line) {
  const std::string cmd = error_of("launch: t\nprocesses:\n  - name: a\n    command: x y\n");
  EXPECT_NE(cmd.find("t.yaml:4:"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("'processes[0].command'"), std::string::npos) << cmd;
  const std::string grace =
      error_of("launch: t\ngrace_s: soon\nprocesses:\n  - {name: a, command: [x]}\n");
  EXPECT_NE(grace.find("t.yaml:2:"), std::string::npos) << grace;
  EXPECT_NE(grace.find("'grace_s': must be a number"), std::string::npos) << grace;
  const std::string restarts = error_of(kHead + "    restart: {max_restarts: 2.5}\n");
  EXPECT_NE(restarts.find("'processes[0].restart.max_restarts': must be an integer"),
            std::string::npos)
      << restarts;
  const std::string env = error_of(kHead + "    env: [A, B]\n");
  EXPECT_NE(env.find("t.yaml:5:"), std::string::npos) << env;
  EXPECT_NE(env.find("'processes[0].env'"), std::string::npos) << env;
  const std::string role = error_of(kHead + "    role: boss\n");
  EXPECT_NE(role.find("'processes[0].role': 'boss' is not one of: main, service"),
            std::string::npos)
      << role;
  const std::string ids = error_of("unique_participant_ids: maybe\n" + kHead);
  EXPECT_NE(ids.find("t.yaml:1:"), std::string::npos) << ids;
  EXPECT_NE(ids.find("'unique_participant_ids'"), std::string::npos) << ids;
  const std::string list = error_of("launch: t\nprocesses: {a: 1}\n");
  EXPECT_NE(list.find("'processes': must be a list"), std::string::npos) << list;
}

TEST(LaunchParse, negative_and_nan_numbers_are_errors) {
  const std::string neg = error_of(kHead + "    restart:\n      max_restarts: -1\n");
  EXPECT_NE(neg.find("t.yaml:6:"), std::string::npos) << neg;
  EXPECT_NE(neg.find("'processes[0].restart.max_restarts': value -1 out of range"),
            std::string::npos)
      << neg;
  const std::string nan = error_of(kHead + "    restart: {backoff_s: .nan}\n");
  EXPECT_NE(nan.find("'processes[0].restart.backoff_s': NaN"), std::string::npos) << nan;
  const std::string grace =
      error_of("launch: t\ngrace_s: -2\nprocesses:\n  - {name: a, command: [x]}\n");
  EXPECT_NE(grace.find("'grace_s': value -2 out of range"), std::string::npos) << grace;
  const std::string stage = error_of(kHead + "    stop_stage: 10\n");
  EXPECT_NE(stage.find("'processes[0].stop_stage': value 10 out of range"), std::string::npos)
      << stage;
  const std::string delay = error_of(kHead + "    start_delay_s: -0.5\n");
  EXPECT_NE(delay.find("'processes[0].start_delay_s': value -0.5 out of range"), std::string::npos)
      << delay;
  const std::string inf = error_of(kHead + "    restart: {backoff_max_s: .inf}\n");
  EXPECT_NE(inf.find("must be finite"), std::string::npos) << inf;
  const std::string order = error_of(kHead + "    restart: {backoff_s: 4, backoff_max_s: 1}\n");
  EXPECT_NE(order.find("'processes[0].restart.backoff_max_s': must be >= backoff_s"),
            std::string::npos)
      << order;
}

TEST(LaunchParse, duplicate_and_invalid_names_are_errors) {
  const std::string dup = error_of(kHead + "  - name: a\n    command: [y]\n");
  EXPECT_NE(dup.find("t.yaml:5:"), std::string::npos) << dup;
  EXPECT_NE(dup.find("'processes[1].name': duplicate process name"), std::string::npos) << dup;
  const std::string bad = error_of("launch: t\nprocesses:\n  - name: my-proc\n    command: [x]\n");
  EXPECT_NE(bad.find("t.yaml:3:"), std::string::npos) << bad;
  EXPECT_NE(bad.find("'processes[0].name'"), std::string::npos) << bad;
}

TEST(LaunchParse, missing_and_empty_parts_are_errors) {
  EXPECT_NE(error_of("processes: []\n").find("'launch': required key is missing"),
            std::string::npos);
  EXPECT_NE(error_of("launch: t\n").find("'processes': required key is missing"),
            std::string::npos);
  EXPECT_NE(error_of("launch: t\nprocesses: []\n").find("needs at least one process"),
            std::string::npos);
  EXPECT_NE(
      error_of("launch: t\nprocesses:\n  - name: a\n").find("'processes[0].command': required"),
      std::string::npos);
  EXPECT_NE(
      error_of("launch: t\nprocesses:\n  - {name: a, command: []}\n").find("must not be empty"),
      std::string::npos);
}

TEST(LaunchParse, environment_names_are_checked) {
  const std::string bad = error_of(kHead + "    env: {1X: a}\n");
  EXPECT_NE(bad.find("'processes[0].env.1X': not a valid environment variable name"),
            std::string::npos)
      << bad;
  const std::string reserved = error_of(
      "launch: t\nenv: {SBNAV_PROCESS_NAME: x}\nprocesses:\n"
      "  - {name: a, command: [x]}\n");
  EXPECT_NE(reserved.find("t.yaml:2:"), std::string::npos) << reserved;
  EXPECT_NE(reserved.find("is set by the launcher"), std::string::npos) << reserved;
}

TEST(LaunchParse, yaml_syntax_error_names_the_line) {
  const std::string e = error_of("launch: t\nprocesses:\n  - name: [a\n");
  EXPECT_NE(e.find("t.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(LaunchParse, load_reads_a_file_and_names_it) {
  TempDir d;
  std::ofstream(d / "l.yaml") << kGood;
  EXPECT_EQ(load_launch(d / "l.yaml").processes.size(), 3u);
  std::ofstream(d / "bad.yaml") << kHead << "    colour: red\n";
  try {
    load_launch(d / "bad.yaml");
    FAIL() << "no error";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find(d / "bad.yaml:5:5: 'processes[0].colour': unknown key"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load_launch(d / "none.yaml"), LaunchError);
}

TEST(LaunchParse, specs_built_in_memory_are_validated_by_the_supervisor) {
  LaunchSpec l = test::launch_of({test::child("a", {}), test::child("a", {})});
  EXPECT_THROW(Supervisor s(l), LaunchError);
  l.processes[1].name = "b";
  l.processes[1].restart.max_restarts = -1;
  EXPECT_THROW(Supervisor s(l), LaunchError);
  l.processes[1].restart.max_restarts = 1;
  l.processes[1].env["SBNAV_LAUNCH_RESTART"] = "7";
  EXPECT_THROW(Supervisor s(l), LaunchError);
  l.processes[1].env.clear();
  EXPECT_NO_THROW(Supervisor s(l));
}

TEST(LaunchBackoff, doubles_from_backoff_s_and_is_capped) {
  RestartPolicy p;
  p.backoff_s = 0.5;
  p.backoff_max_s = 3.0;
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 1), 0.5);
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 2), 1.0);
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 3), 2.0);
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 4), 3.0);
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 1000), 3.0);
  p.backoff_s = 0.0;
  EXPECT_DOUBLE_EQ(backoff_delay_s(p, 5), 0.0);
}

TEST(LaunchResolve, sbnav_means_the_given_executable_and_others_come_from_path) {
  ProcessSpec p;
  p.name = "a";
  p.command = {"sbnav", "component", "x"};
  EXPECT_EQ(resolve_command(p, test::kSbnav, "").at(0), test::kSbnav);
  EXPECT_EQ(resolve_command(p, test::kSbnav, "").at(2), "x");
  EXPECT_THROW(resolve_command(p, "/nonexistent/sbnav", ""), LaunchError);
  p.command = {"sh", "-c", "true"};
  EXPECT_EQ(resolve_command(p, test::kSbnav, "/nonexistent:/bin:/usr/bin").at(0), "/bin/sh");
  p.command = {"no_such_program_sbnav"};
  try {
    resolve_command(p, test::kSbnav, "/bin:/usr/bin");
    FAIL() << "no error";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("'no_such_program_sbnav' not found on PATH"),
              std::string::npos);
  }
  TempDir d;
  std::ofstream(d / "data.txt") << "not a program\n";
  fs::permissions(d / "data.txt", fs::perms::owner_read | fs::perms::owner_write);
  p.command = {d / "data.txt"};
  EXPECT_THROW(resolve_command(p, test::kSbnav, ""), LaunchError);
  p.command = {d.str()};  // a folder
  EXPECT_THROW(resolve_command(p, test::kSbnav, ""), LaunchError);
  EXPECT_FALSE(self_executable().empty());
}

TEST(LaunchResolve, environment_layers_launch_then_process_then_name) {
  LaunchSpec l = test::launch_of({test::child("a", {})});
  l.env = {{"A", "launch"}, {"B", "launch"}};
  l.processes[0].env = {{"B", "process"}};
  const auto env = process_environment(
      l, l.processes[0], {{"A", "base"}, {"C", "base"}, {"SBNAV_LAUNCH_RESTART", "9"}});
  EXPECT_EQ(env.at("A"), "launch");
  EXPECT_EQ(env.at("B"), "process");
  EXPECT_EQ(env.at("C"), "base");
  EXPECT_EQ(env.at("SBNAV_PROCESS_NAME"), "a");
  EXPECT_EQ(env.count("SBNAV_LAUNCH_RESTART"), 0u);
}

}  // namespace
}  // namespace sbnav::runtime::launch

namespace sbnav::runtime::launch {
namespace {

// ${NAME} in a command word comes from the environment the process will see; an unset name
// or an unclosed ${ is an error with the file, line and key.
TEST(LaunchSpec, commands_expand_environment_variables_and_unset_ones_are_errors) {
  ::setenv("SBNAV_TEST_HOST", "10.77.2.1", 1);
  ::unsetenv("SBNAV_TEST_UNSET");
  const LaunchSpec l = parse_launch(R"(launch: x
env: {OUT: /tmp/o}
processes:
  - name: a
    env: {PORT: "9201"}
    command: [sbnav, component, dvl, --set, "host=${SBNAV_TEST_HOST}", --set, "port=${PORT}", "${OUT}/a.mcap", "$HOME-kept-as-is-$"]
)", "t.yaml");
  const std::vector<std::string> want = {"sbnav", "component", "dvl", "--set", "host=10.77.2.1",
                                         "--set", "port=9201", "/tmp/o/a.mcap", "$HOME-kept-as-is-$"};
  EXPECT_EQ(l.processes.at(0).command, want);
  const std::string unset = error_of("launch: x\nprocesses:\n  - name: a\n    command: [a, \"${SBNAV_TEST_UNSET}/b\"]\n");
  EXPECT_NE(unset.find("t.yaml:4"), std::string::npos) << unset;
  EXPECT_NE(unset.find("${SBNAV_TEST_UNSET}: environment variable not set"), std::string::npos) << unset;
  const std::string open = error_of("launch: x\nprocesses:\n  - name: a\n    command: [\"${OUT\"]\n");
  EXPECT_NE(open.find("without '}'"), std::string::npos) << open;
  ::unsetenv("SBNAV_TEST_HOST");
}

}  // namespace
}  // namespace sbnav::runtime::launch
