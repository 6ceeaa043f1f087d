/// @file
/// The EvoLogics modem driver component: lifecycle, the I/O thread, Health and the stats file.

#include "evologics_component.hpp"

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "modem_config.hpp"
#include "modem_role.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::drivers::evologics {
namespace {

namespace asio = boost::asio;

class ModemComponent : public runtime::dds::Component {
 public:
  ModemComponent() : Component("evologics") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    cfg_ = read_modem_config(p);
    const std::string who = (cfg_.ns.empty() ? "" : cfg_.ns + "/") + cfg_.vehicle;
    participant_ = std::make_unique<runtime::dds::Participant>("modem_" + cfg_.role + "_" + who);
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*participant_, "modem/" + who);
    auto report = [this](const std::string& what) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (!stop_flag_) failure_ = what;
    };
    role_ = cfg_.vehicle_role ? make_vehicle_role(cfg_, *participant_, report)
                              : make_beacon_role(cfg_, *participant_, report);
  }

  void on_activate() override {
    stop_flag_ = false;
    stopping_ = false;
    io_ = std::make_unique<asio::io_context>();
    work_.emplace(io_->get_executor());
    health_timer_ = std::make_unique<asio::steady_timer>(*io_);
    role_->activate(*io_, stop_flag_);
    asio::post(*io_, [this] {
      role_->start();
      health_tick();
    });
    thread_ = std::thread([this] {
      try {
        io_->run();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_mutex_);
        failure_ = std::string("modem: ") + e.what();
      }
    });
  }

  void on_deactivate() override {
    if (role_) role_->drop_readers();
    stop_flag_ = true;
    if (io_) {
      asio::post(*io_, [this] {
        stopping_ = true;  // handlers that completed before the cancels must not re-arm
        role_->stop();
        health_timer_->cancel();
        publish_health();
        work_.reset();
      });
      if (thread_.joinable()) thread_.join();
    }
    // The last Health (published above) must reach the recorder, which the launcher stops
    // after this process: without the wait it could still be in flight when we exit.
    if (health_) health_->wait_for_acknowledgments(std::chrono::seconds(2));
    write_stats();
    if (role_ && io_) role_->deactivate();
    health_timer_.reset();
    io_.reset();
  }

  void on_release() override {
    if (role_) role_->release();
    health_.reset();
    role_.reset();
    participant_.reset();
  }

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    return failure_;
  }

 private:
  void health_tick() {
    publish_health();
    health_timer_->expires_after(std::chrono::nanoseconds(to_ns(cfg_.health_period_s)));
    health_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (!ec && !stopping_) health_tick();
    });
  }

  void publish_health() {
    const auto c = role_->all_counters();
    runtime::dds::HealthState state = runtime::dds::HealthState::kNormal;
    std::string why;
    role_->health(state, why);
    try {
      health_->publish(state, c, why);
    } catch (const std::exception&) {
      // health is best effort; the next period tries again
    }
  }

  void write_stats() {
    if (cfg_.stats_file.empty() || !role_ || !role_->activated()) return;
    nlohmann::json j;
    j["component"] = name();
    j["role"] = cfg_.role;
    j["counters"] = role_->all_counters();
    nlohmann::json& published = j["published"];
    role_->add_published(published);
    published[health_->topic()] = health_->published();
    std::ofstream(cfg_.stats_file) << j.dump(2) << "\n";
  }

  ModemConfig cfg_;
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::unique_ptr<ModemRole> role_;

  // I/O thread and everything it alone touches
  std::unique_ptr<asio::io_context> io_;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_;
  std::thread thread_;
  std::unique_ptr<asio::steady_timer> health_timer_;
  std::atomic<bool> stop_flag_{false};
  bool stopping_ = false;  // io thread only

  mutable std::mutex failure_mutex_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_component() { return std::make_unique<ModemComponent>(); }

}  // namespace sbnav::drivers::evologics
