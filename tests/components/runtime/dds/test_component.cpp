// Declared parameters, the component lifecycle, the registry and the container
// (sbnav/runtime/component.hpp). No DDS.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "sbnav/common/log.hpp"
#include "sbnav/runtime/dds/component.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

/// The message of the ParamError `f` throws; fails the test when it throws nothing else.
template <class F>
std::string param_error(F&& f) {
  try {
    f();
  } catch (const runtime::dds::ParamError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ParamError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected ParamError, nothing thrown";
  return {};
}

// ---------------------------------------------------------------------------------------------
// Params

TEST(ComponentParams, absent_number_integer_string_and_boolean_read_as_their_defaults) {
  runtime::dds::Params p = runtime::dds::Params::from_text("other: 1\n", "defaults.yaml");
  EXPECT_EQ(p.number("gain", 2.5, "m", 0.0, 10.0, "a gain"), 2.5);
  EXPECT_EQ(p.integer("count", 7, 0, 100, "a count"), 7);
  EXPECT_EQ(p.string("name", "auv1", "a name"), "auv1");
  EXPECT_TRUE(p.boolean("on", true, "a switch"));
  EXPECT_FALSE(p.boolean("off", false, "another switch"));
  (void)p.integer("other", 0, 0, 10, "read so finish() passes");
  EXPECT_NO_THROW(p.finish());
}

TEST(ComponentParams, null_values_read_as_their_defaults) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain:\ncount: ~\nname: null\non:\n", "nulls.yaml");
  EXPECT_EQ(p.number("gain", 2.5, "m", 0.0, 10.0, "a gain"), 2.5);
  EXPECT_EQ(p.integer("count", 7, 0, 100, "a count"), 7);
  EXPECT_EQ(p.string("name", "auv1", "a name"), "auv1");
  EXPECT_TRUE(p.boolean("on", true, "a switch"));
  EXPECT_NO_THROW(p.finish());
}

TEST(ComponentParams, present_values_are_read_instead_of_the_defaults) {
  runtime::dds::Params p = runtime::dds::Params::from_text(
      "gain: 4.25\ncount: -3\nname: asv1\non: false\nwhole: 3\n", "values.yaml");
  EXPECT_EQ(p.number("gain", 2.5, "m", 0.0, 10.0, "a gain"), 4.25);
  EXPECT_EQ(p.integer("count", 7, -10, 100, "a count"), -3);
  EXPECT_EQ(p.string("name", "auv1", "a name"), "asv1");
  EXPECT_FALSE(p.boolean("on", true, "a switch"));
  EXPECT_EQ(p.number("whole", 1.0, "s", 0.0, 10.0, "an integer is a number too"), 3.0);
  EXPECT_NO_THROW(p.finish());
}

TEST(ComponentParams, every_declaration_is_listed_with_its_key_and_description) {
  runtime::dds::Params p = runtime::dds::Params::from_text("", "empty.yaml");
  (void)p.number("gain", 2.5, "m", 0.0, 10.0, "a gain");
  (void)p.integer("count", 7, 0, 100, "a count");
  (void)p.string("mission", "", "the mission file", false);
  (void)p.boolean("on", true, "a switch");
  ASSERT_EQ(p.declared().size(), 4u);
  EXPECT_THAT(p.declared()[0], AllOf(HasSubstr("gain"), HasSubstr("[m]"), HasSubstr("a gain")));
  EXPECT_THAT(p.declared()[1], AllOf(HasSubstr("count"), HasSubstr("7"), HasSubstr("a count")));
  EXPECT_THAT(p.declared()[2], AllOf(HasSubstr("mission"), HasSubstr("the mission file")));
  EXPECT_THAT(p.declared()[3], AllOf(HasSubstr("on"), HasSubstr("true"), HasSubstr("a switch")));
  EXPECT_EQ(p.source(), "empty.yaml");
}

TEST(ComponentParams, number_out_of_range_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\nb: 2\ngain: 50\n", "range.yaml");
  const std::string msg = param_error([&] { p.number("gain", 1.0, "", 0.0, 10.0, "a gain"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("range.yaml:3:"), HasSubstr("'gain'"), HasSubstr("range")));
}

TEST(ComponentParams, number_below_range_throws) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: -0.5\n", "below.yaml");
  const std::string msg = param_error([&] { p.number("gain", 1.0, "", 0.0, 10.0, "a gain"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("below.yaml:1:"), HasSubstr("'gain'")));
}

TEST(ComponentParams, nan_number_throws_even_with_an_infinite_range) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\ngain: .nan\n", "nan.yaml");
  const std::string msg = param_error([&] {
    p.number("gain", 1.0, "", -INFINITY, INFINITY, "a gain");
  });
  EXPECT_THAT(msg, AllOf(HasSubstr("nan.yaml:2:"), HasSubstr("'gain'")));
}

TEST(ComponentParams, infinite_number_throws) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: .inf\n", "inf.yaml");
  const std::string msg = param_error([&] { p.number("gain", 1.0, "", 0.0, 1e300, "a gain"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("inf.yaml:1:"), HasSubstr("'gain'")));
}

TEST(ComponentParams, integer_out_of_range_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\n\ncount: 101\n", "int.yaml");
  const std::string msg = param_error([&] { p.integer("count", 1, 0, 100, "a count"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("int.yaml:3:"), HasSubstr("'count'"), HasSubstr("range")));
}

TEST(ComponentParams, text_where_a_number_is_declared_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\ngain: fast\n", "type.yaml");
  const std::string msg = param_error([&] { p.number("gain", 1.0, "", 0.0, 10.0, "a gain"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("type.yaml:2:"), HasSubstr("'gain'"), HasSubstr("number")));
}

TEST(ComponentParams, a_sequence_where_a_number_is_declared_throws) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: [1, 2]\n", "seq.yaml");
  const std::string msg = param_error([&] { p.number("gain", 1.0, "", 0.0, 10.0, "a gain"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("seq.yaml:1:"), HasSubstr("'gain'")));
}

TEST(ComponentParams, a_fraction_where_an_integer_is_declared_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\nb: 2\ncount: 1.5\n", "frac.yaml");
  const std::string msg = param_error([&] { p.integer("count", 1, 0, 100, "a count"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("frac.yaml:3:"), HasSubstr("'count'"), HasSubstr("integer")));
}

TEST(ComponentParams, a_non_boolean_where_a_boolean_is_declared_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\non: maybe\n", "bool.yaml");
  const std::string msg = param_error([&] { p.boolean("on", false, "a switch"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("bool.yaml:2:"), HasSubstr("'on'"), HasSubstr("true or false")));
}

TEST(ComponentParams, a_map_where_a_string_is_declared_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("a: 1\nname: {first: x}\n", "str.yaml");
  const std::string msg = param_error([&] { p.string("name", "", "a name"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("str.yaml:2:"), HasSubstr("'name'"), HasSubstr("string")));
}

TEST(ComponentParams, a_missing_required_string_throws_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("vehicle: auv1\n", "required.yaml");
  const std::string msg = param_error([&] { p.string("mission", "", "the mission", true); });
  EXPECT_THAT(msg, AllOf(HasSubstr("required.yaml:1:"), HasSubstr("'mission'"),
                         HasSubstr("required")));
}

TEST(ComponentParams, a_null_required_string_throws) {
  runtime::dds::Params p = runtime::dds::Params::from_text("vehicle: auv1\nmission: ~\n", "required_null.yaml");
  const std::string msg = param_error([&] { p.string("mission", "", "the mission", true); });
  EXPECT_THAT(msg, AllOf(HasSubstr("required_null.yaml:"), HasSubstr("'mission'"),
                         HasSubstr("required")));
}

TEST(ComponentParams, an_undeclared_key_makes_finish_throw_naming_source_line_and_key) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 1\nvehicel: auv1\n", "typo.yaml");
  (void)p.number("gain", 1.0, "", 0.0, 10.0, "a gain");
  (void)p.string("vehicle", "", "the vehicle");
  const std::string msg = param_error([&] { p.finish(); });
  EXPECT_THAT(msg, AllOf(HasSubstr("typo.yaml:2:"), HasSubstr("'vehicel'"), HasSubstr("unknown")));
  EXPECT_THAT(msg, Not(HasSubstr("'gain'")));
}

TEST(ComponentParams, finish_passes_when_every_key_was_declared_even_absent_ones) {
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 1\n", "ok.yaml");
  (void)p.number("gain", 1.0, "", 0.0, 10.0, "a gain");
  (void)p.number("other", 1.0, "", 0.0, 10.0, "absent, the default");
  EXPECT_NO_THROW(p.finish());
}

TEST(ComponentParams, a_yaml_syntax_error_throws_naming_the_source_and_line) {
  const std::string msg =
      param_error([] { runtime::dds::Params::from_text("a: 1\nb: [1, 2\nc: 3\n", "syntax.yaml"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("syntax.yaml:"), HasSubstr("YAML syntax error")));
}

TEST(ComponentParams, a_sequence_at_the_root_throws) {
  const std::string msg = param_error([] { runtime::dds::Params::from_text("- 1\n- 2\n", "list.yaml"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("list.yaml"), HasSubstr("map")));
}

TEST(ComponentParams, a_scalar_at_the_root_throws) {
  const std::string msg = param_error([] { runtime::dds::Params::from_text("just text\n", "scalar.yaml"); });
  EXPECT_THAT(msg, AllOf(HasSubstr("scalar.yaml"), HasSubstr("map")));
}

TEST(ComponentParams, empty_text_is_an_empty_map) {
  runtime::dds::Params p = runtime::dds::Params::from_text("", "empty.yaml");
  EXPECT_EQ(p.number("gain", 3.0, "", 0.0, 10.0, "a gain"), 3.0);
  EXPECT_NO_THROW(p.finish());
}

TEST(ComponentParams, a_missing_file_throws_naming_it) {
  const std::string path = "/nonexistent/sbnav/params.yaml";
  const std::string msg = param_error([&] { runtime::dds::Params::from_file(path); });
  EXPECT_THAT(msg, HasSubstr(path));
}

// ---------------------------------------------------------------------------------------------
// A component that records its lifecycle calls.

struct CallLog {
  void add(const std::string& s) {
    std::lock_guard<std::mutex> lock(m);
    calls.push_back(s);
  }
  std::vector<std::string> get() const {
    std::lock_guard<std::mutex> lock(m);
    return calls;
  }
  mutable std::mutex m;
  std::vector<std::string> calls;
};

class CountingComponent : public runtime::dds::Component {
 public:
  CountingComponent(std::string name, CallLog* log) : Component(std::move(name)), log_(log) {}

  int configured = 0, activated = 0, deactivated = 0, released = 0;
  double gain = 0.0;

  // Behaviour for the container tests.
  bool finishing = false;                        ///< finishes() is true
  std::chrono::milliseconds done_after{0};       ///< done() that long after activation
  std::chrono::milliseconds fail_after{-1};      ///< failure() that long after activation
  std::string failure_message = "lost the link";
  bool throw_on_activate = false;

  bool finishes() const override { return finishing; }
  bool done() const override {
    return state() == runtime::dds::State::kActive && std::chrono::steady_clock::now() >= activated_at_ + done_after;
  }
  std::string failure() const override {
    if (fail_after.count() < 0 || state() != runtime::dds::State::kActive) return {};
    return std::chrono::steady_clock::now() >= activated_at_ + fail_after ? failure_message
                                                                          : std::string();
  }

 protected:
  void on_configure(runtime::dds::Params& p) override {
    ++configured;
    gain = p.number("gain", 1.0, "", 0.0, 10.0, "a gain");
    log("configure");
  }
  void on_activate() override {
    ++activated;
    log("activate");
    activated_at_ = std::chrono::steady_clock::now();
    if (throw_on_activate) throw std::runtime_error("cannot open the device");
  }
  void on_deactivate() override {
    ++deactivated;
    log("deactivate");
  }
  void on_release() override {
    ++released;
    log("release");
  }

 private:
  void log(const std::string& what) {
    if (log_) log_->add(name() + "." + what);
  }
  CallLog* log_;
  std::chrono::steady_clock::time_point activated_at_{};
};

runtime::dds::Params no_params() { return runtime::dds::Params::from_text("", "test"); }

// ---------------------------------------------------------------------------------------------
// Lifecycle

TEST(ComponentLifecycle, configure_activate_deactivate_release_run_in_order) {
  CallLog log;
  CountingComponent c("c", &log);
  EXPECT_EQ(c.state(), runtime::dds::State::kUnconfigured);
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 2\n", "c.yaml");
  c.configure(p);
  EXPECT_EQ(c.state(), runtime::dds::State::kInactive);
  EXPECT_EQ(c.gain, 2.0);
  c.activate();
  EXPECT_EQ(c.state(), runtime::dds::State::kActive);
  c.deactivate();
  EXPECT_EQ(c.state(), runtime::dds::State::kInactive);
  c.release();
  EXPECT_EQ(c.state(), runtime::dds::State::kReleased);
  EXPECT_THAT(log.get(), ElementsAre("c.configure", "c.activate", "c.deactivate", "c.release"));
  EXPECT_EQ(c.configured, 1);
  EXPECT_EQ(c.activated, 1);
  EXPECT_EQ(c.deactivated, 1);
  EXPECT_EQ(c.released, 1);
}

TEST(ComponentLifecycle, activate_before_configure_throws_logic_error_and_calls_nothing) {
  CountingComponent c("c", nullptr);
  EXPECT_THROW(c.activate(), std::logic_error);
  EXPECT_EQ(c.activated, 0);
  EXPECT_EQ(c.state(), runtime::dds::State::kUnconfigured);
}

TEST(ComponentLifecycle, configure_twice_throws_logic_error_and_configures_once) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = no_params();
  c.configure(p);
  runtime::dds::Params q = no_params();
  EXPECT_THROW(c.configure(q), std::logic_error);
  EXPECT_EQ(c.configured, 1);
  EXPECT_EQ(c.state(), runtime::dds::State::kInactive);
}

TEST(ComponentLifecycle, configure_while_active_throws_logic_error) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.activate();
  runtime::dds::Params q = no_params();
  EXPECT_THROW(c.configure(q), std::logic_error);
  EXPECT_EQ(c.configured, 1);
  EXPECT_EQ(c.state(), runtime::dds::State::kActive);
  c.release();
}

TEST(ComponentLifecycle, activate_twice_throws_logic_error_and_activates_once) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.activate();
  EXPECT_THROW(c.activate(), std::logic_error);
  EXPECT_EQ(c.activated, 1);
  c.release();
}

TEST(ComponentLifecycle, release_is_idempotent) {
  CallLog log;
  CountingComponent c("c", &log);
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.release();
  c.release();
  EXPECT_EQ(c.released, 1);
  EXPECT_EQ(c.deactivated, 0);
  EXPECT_EQ(c.state(), runtime::dds::State::kReleased);
  EXPECT_THAT(log.get(), ElementsAre("c.configure", "c.release"));
}

TEST(ComponentLifecycle, release_from_active_deactivates_first) {
  CallLog log;
  CountingComponent c("c", &log);
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.activate();
  c.release();
  c.release();
  EXPECT_EQ(c.state(), runtime::dds::State::kReleased);
  EXPECT_EQ(c.deactivated, 1);
  EXPECT_EQ(c.released, 1);
  EXPECT_THAT(log.get(), ElementsAre("c.configure", "c.activate", "c.deactivate", "c.release"));
}

TEST(ComponentLifecycle, release_of_an_unconfigured_component_releases_it) {
  CountingComponent c("c", nullptr);
  c.release();
  EXPECT_EQ(c.state(), runtime::dds::State::kReleased);
  EXPECT_EQ(c.deactivated, 0);
  EXPECT_THROW(c.activate(), std::logic_error);
  runtime::dds::Params p = no_params();
  EXPECT_THROW(c.configure(p), std::logic_error);
}

TEST(ComponentLifecycle, deactivate_when_not_active_does_nothing) {
  CountingComponent c("c", nullptr);
  c.deactivate();
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.deactivate();
  EXPECT_EQ(c.deactivated, 0);
  EXPECT_EQ(c.state(), runtime::dds::State::kInactive);
}

TEST(ComponentLifecycle, a_deactivated_component_can_be_activated_again) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = no_params();
  c.configure(p);
  c.activate();
  c.deactivate();
  c.activate();
  EXPECT_EQ(c.state(), runtime::dds::State::kActive);
  EXPECT_EQ(c.activated, 2);
  c.release();
  EXPECT_EQ(c.deactivated, 2);
}

TEST(ComponentLifecycle, configure_rejects_an_unknown_key_and_stays_unconfigured) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 2\ngian: 3\n", "c.yaml");
  const std::string msg = param_error([&] { c.configure(p); });
  EXPECT_THAT(msg, AllOf(HasSubstr("c.yaml:2:"), HasSubstr("'gian'")));
  EXPECT_EQ(c.state(), runtime::dds::State::kUnconfigured);
  EXPECT_THROW(c.activate(), std::logic_error);
  // Fixed parameters configure it.
  runtime::dds::Params q = runtime::dds::Params::from_text("gain: 3\n", "c.yaml");
  c.configure(q);
  EXPECT_EQ(c.state(), runtime::dds::State::kInactive);
  EXPECT_EQ(c.gain, 3.0);
}

TEST(ComponentLifecycle, configure_propagates_an_invalid_value_and_stays_unconfigured) {
  CountingComponent c("c", nullptr);
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 11\n", "c.yaml");
  const std::string msg = param_error([&] { c.configure(p); });
  EXPECT_THAT(msg, AllOf(HasSubstr("c.yaml:1:"), HasSubstr("'gain'")));
  EXPECT_EQ(c.state(), runtime::dds::State::kUnconfigured);
}

// ---------------------------------------------------------------------------------------------
// Registry

TEST(ComponentRegistry, makes_listed_components_by_name) {
  runtime::dds::Registry r;
  r.add("sim", "the simulator", [] { return std::make_unique<CountingComponent>("sim", nullptr); });
  r.add("estimator", "DR, EKF and PF",
        [] { return std::make_unique<CountingComponent>("estimator", nullptr); });
  const auto list = r.list();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0], std::make_pair(std::string("estimator"), std::string("DR, EKF and PF")));
  EXPECT_EQ(list[1], std::make_pair(std::string("sim"), std::string("the simulator")));
  auto a = r.make("sim");
  auto b = r.make("sim");
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_EQ(a->name(), "sim");
  EXPECT_NE(a.get(), b.get());  // a fresh instance every time
  EXPECT_EQ(r.make("estimator")->name(), "estimator");
}

TEST(ComponentRegistry, make_of_an_unknown_name_throws_naming_it) {
  runtime::dds::Registry r;
  r.add("sim", "the simulator", [] { return std::make_unique<CountingComponent>("sim", nullptr); });
  const std::string msg = param_error([&] { r.make("simulatr"); });
  EXPECT_THAT(msg, HasSubstr("'simulatr'"));
}

TEST(ComponentRegistry, an_old_name_makes_the_renamed_component_and_warns_naming_both) {
  runtime::dds::Registry r;
  r.add("evologics", "the modem driver",
        [] { return std::make_unique<CountingComponent>("evologics", nullptr); });
  r.alias("modem", "evologics");
  sbnav::log::init("registry_test");  // the process logger, on stderr as in sbnav component
  testing::internal::CaptureStderr();
  const auto c = r.make("modem");
  const std::string warning = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->name(), "evologics");
  EXPECT_THAT(warning, HasSubstr("'modem' is now called 'evologics'"));
  // The new name makes it without a word; the old one is not listed as a component.
  testing::internal::CaptureStderr();
  EXPECT_EQ(r.make("evologics")->name(), "evologics");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ASSERT_EQ(r.list().size(), 1u);
  EXPECT_EQ(r.aliases().at("modem"), "evologics");
}

TEST(ComponentRegistry, an_alias_of_no_component_is_refused) {
  runtime::dds::Registry r;
  EXPECT_THROW(r.alias("modem", "evologics"), runtime::dds::ParamError);
}

TEST(ComponentRegistry, an_empty_registry_lists_nothing) {
  runtime::dds::Registry r;
  EXPECT_TRUE(r.list().empty());
  EXPECT_THROW(r.make("anything"), runtime::dds::ParamError);
}

// ---------------------------------------------------------------------------------------------
// Container

struct Container {
  CallLog log;
  std::vector<std::pair<std::unique_ptr<runtime::dds::Component>, runtime::dds::Params>> list;
  std::vector<CountingComponent*> c;

  CountingComponent& add(const std::string& name, const std::string& params = "") {
    auto comp = std::make_unique<CountingComponent>(name, &log);
    c.push_back(comp.get());
    list.emplace_back(std::move(comp), runtime::dds::Params::from_text(params, name + ".yaml"));
    return *c.back();
  }
  void expect_all_released() const {
    for (const auto* x : c) {
      EXPECT_EQ(x->state(), runtime::dds::State::kReleased) << x->name();
      EXPECT_EQ(x->released, 1) << x->name();
      EXPECT_EQ(x->deactivated, x->activated) << x->name();
    }
  }
};

/// run_container with a watchdog that sets its stop flag after `limit`: a container that would
/// not return by itself fails the test (`stopped` is set) instead of hanging it.
std::string run_guarded(Container& k, bool& stopped, std::chrono::milliseconds limit = 5000ms) {
  std::atomic<bool> stop{false};
  std::mutex m;
  std::condition_variable cv;
  bool returned = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, limit, [&] { return returned; })) stop = true;
  });
  const std::string failure = runtime::dds::run_container(k.list, stop);
  {
    std::lock_guard<std::mutex> lock(m);
    returned = true;
    cv.notify_all();
  }
  watchdog.join();
  stopped = stop.load();
  return failure;
}

TEST(ComponentContainer, returns_when_finishing_components_are_done_and_releases_in_reverse_order) {
  Container k;
  k.add("service", "gain: 2\n");
  auto& sim = k.add("sim");
  sim.finishing = true;
  sim.done_after = 100ms;
  bool stopped = false;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run_guarded(k, stopped), "");
  EXPECT_FALSE(stopped);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 100ms);  // it waited for done()
  k.expect_all_released();
  EXPECT_EQ(k.c[0]->gain, 2.0);
  EXPECT_THAT(k.log.get(),
              ElementsAre("service.configure", "sim.configure", "service.activate", "sim.activate",
                          "sim.deactivate", "sim.release", "service.deactivate",
                          "service.release"));
}

TEST(ComponentContainer, waits_for_every_finishing_component) {
  Container k;
  auto& fast = k.add("fast");
  fast.finishing = true;
  fast.done_after = 0ms;
  auto& slow = k.add("slow");
  slow.finishing = true;
  slow.done_after = 150ms;
  bool stopped = false;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run_guarded(k, stopped), "");
  EXPECT_FALSE(stopped);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 150ms);
  k.expect_all_released();
}

TEST(ComponentContainer, with_only_services_returns_when_stop_is_set) {
  Container k;
  k.add("a");
  k.add("b");
  std::atomic<bool> stop{false};
  std::atomic<bool> returned{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(200ms);
    EXPECT_FALSE(returned.load());  // the services are still running when stop is set
    stop = true;
  });
  const std::string failure = runtime::dds::run_container(k.list, stop);
  returned = true;
  stopper.join();
  EXPECT_EQ(failure, "");
  EXPECT_TRUE(stop.load());  // it did not return before the flag was set
  k.expect_all_released();
  EXPECT_THAT(k.log.get(), ElementsAre("a.configure", "b.configure", "a.activate", "b.activate",
                                       "b.deactivate", "b.release", "a.deactivate", "a.release"));
}

TEST(ComponentContainer, stop_also_ends_components_that_never_finish) {
  Container k;
  auto& sim = k.add("sim");
  sim.finishing = true;
  sim.done_after = std::chrono::hours(1);
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    stop = true;
  });
  EXPECT_EQ(runtime::dds::run_container(k.list, stop), "");
  stopper.join();
  k.expect_all_released();
}

TEST(ComponentContainer, a_failing_component_makes_it_return_the_failure_and_release_all) {
  Container k;
  k.add("first");
  auto& bad = k.add("modem");
  bad.fail_after = 50ms;
  bad.failure_message = "serial port closed";
  k.add("last");
  bool stopped = false;
  EXPECT_EQ(run_guarded(k, stopped), "modem: serial port closed");
  EXPECT_FALSE(stopped);
  k.expect_all_released();
  EXPECT_THAT(k.log.get(),
              ElementsAre("first.configure", "modem.configure", "last.configure", "first.activate",
                          "modem.activate", "last.activate", "last.deactivate", "last.release",
                          "modem.deactivate", "modem.release", "first.deactivate",
                          "first.release"));
}

TEST(ComponentContainer, a_failure_wins_over_a_finishing_component_that_is_not_done) {
  Container k;
  auto& sim = k.add("sim");
  sim.finishing = true;
  sim.done_after = std::chrono::hours(1);
  auto& bad = k.add("bad");
  bad.fail_after = 20ms;
  bool stopped = false;
  EXPECT_EQ(run_guarded(k, stopped), "bad: lost the link");
  EXPECT_FALSE(stopped);
  k.expect_all_released();
}

TEST(ComponentContainer, an_exception_in_on_activate_is_returned_and_everything_is_released) {
  Container k;
  k.add("first");
  auto& bad = k.add("dvl");
  bad.throw_on_activate = true;
  k.add("last");
  bool stopped = false;
  EXPECT_THAT(run_guarded(k, stopped), HasSubstr("cannot open the device"));
  EXPECT_FALSE(stopped);
  for (const auto* x : k.c) {
    EXPECT_EQ(x->state(), runtime::dds::State::kReleased) << x->name();
    EXPECT_EQ(x->released, 1) << x->name();
  }
  EXPECT_EQ(k.c[2]->activated, 0);  // never reached
  EXPECT_THAT(k.log.get(),
              ElementsAre("first.configure", "dvl.configure", "last.configure", "first.activate",
                          "dvl.activate", "last.release", "dvl.release", "first.deactivate",
                          "first.release"));
}

TEST(ComponentContainer, an_invalid_parameter_is_returned_and_everything_is_released) {
  Container k;
  k.add("first");
  k.add("second", "gain: 1\nspeeed: 2\n");
  k.add("third");
  bool stopped = false;
  EXPECT_THAT(run_guarded(k, stopped),
              AllOf(HasSubstr("second.yaml:2:"), HasSubstr("'speeed'")));
  EXPECT_FALSE(stopped);
  for (const auto* x : k.c) {
    EXPECT_EQ(x->state(), runtime::dds::State::kReleased) << x->name();
    EXPECT_EQ(x->activated, 0) << x->name();
  }
  EXPECT_EQ(k.c[2]->configured, 0);
}

TEST(ComponentContainer, already_configured_components_are_not_configured_again) {
  Container k;
  auto& sim = k.add("sim");
  sim.finishing = true;
  runtime::dds::Params p = runtime::dds::Params::from_text("gain: 5\n", "pre.yaml");
  sim.configure(p);
  bool stopped = false;
  EXPECT_EQ(run_guarded(k, stopped), "");
  EXPECT_FALSE(stopped);
  EXPECT_EQ(sim.configured, 1);
  EXPECT_EQ(sim.gain, 5.0);
  k.expect_all_released();
}

}  // namespace
