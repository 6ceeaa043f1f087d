/// @file
/// The modem roles' shared part: link callbacks, the AT decoder, packet keys, counters, health.

#include "modem_role.hpp"

namespace sbnav::drivers::evologics {

ModemRole::ModemRole(const ModemConfig& cfg, runtime::dds::Participant& participant, ReportFailure report)
    : cfg_(cfg), participant_(participant), report_(std::move(report)) {}

void ModemRole::activate(boost::asio::io_context& io, const std::atomic<bool>& stop_flag) {
  io_ = &io;
  stop_flag_ = &stop_flag;
  stopping_ = false;
  frame_.emplace(cfg_.datum);
  decoder_.emplace(cfg_.decoder);
  beacon_packet::ReceiverConfig rc;
  rc.max_age_ns = to_ns(cfg_.max_packet_age_s);
  rc.max_future_ns = to_ns(cfg_.max_packet_age_s);
  receiver_.emplace(*cfg_.key, rc);
  // Sequences must keep increasing across restarts: seeded from the UTC clock (seconds).
  sender_.emplace(*cfg_.key, static_cast<std::uint8_t>(cfg_.own_address),
                  static_cast<std::uint32_t>(utc_now_ns() / 1'000'000'000));
  on_activate();
  link_ = std::make_unique<io::DeviceLink>(
      io, cfg_.link, [this](std::string_view b) { on_bytes(b); },
      [this](bool up) { on_link(up); });
}

void ModemRole::start() {
  link_->start();
  on_start();
}

void ModemRole::stop() {
  stopping_ = true;
  link_->stop();
  on_stop();
}

void ModemRole::deactivate() {
  link_.reset();
  on_deactivate();
}

void ModemRole::on_link(bool up) {
  decoder_->reset();  // a half frame of the old connection is no prefix of the new one
  if (up) ++link_ups_;
}

void ModemRole::on_bytes(std::string_view bytes) {
  decoder_->feed(bytes, [this](const evologics::Event& ev) { on_event(ev); });
}

void ModemRole::write(const std::string& bytes, std::string_view awaited) {
  if (!link_->write(bytes)) return;
  if (!cfg_.data_mode && !awaited.empty()) decoder_->expect_reply(awaited);
}

std::map<std::string, std::uint64_t> ModemRole::all_counters() const {
  std::map<std::string, std::uint64_t> c;
  decoder_->counters().for_each(
      [&](const char* n, std::uint64_t v) { c[std::string("dec.") + n] = v; });
  receiver_->counters().for_each(
      [&](const char* n, std::uint64_t v) { c[std::string("pkt.") + n] = v; });
  link_->counters().for_each(
      [&](const char* n, std::uint64_t v) { c[std::string("link.") + n] = v; });
  add_counters(c);
  counters_.for_each([&](const char* n, std::uint64_t v) { c[n] = v; });
  c["link.connected"] = link_->connected() ? 1 : 0;
  c["link.backoff_ms"] = static_cast<std::uint64_t>(link_->backoff_s() * 1000.0);
  return c;
}

void ModemRole::health(runtime::dds::HealthState& state, std::string& why) const {
  const auto& d = decoder_->counters();
  const auto& k = receiver_->counters();
  const std::uint64_t rejected =
      d.stray_bytes + d.discarded_bytes + d.unknown + k.bad_length + k.bad_version + k.bad_mac +
      k.bad_type + k.bad_field + k.replayed + k.stale + k.future + counters_.replies_wrong_type +
      counters_.replies_wrong_sender + counters_.replies_wrong_ping + counters_.gnss_rejected +
      counters_.relay_nav_older + counters_.relay_stale + counters_.relay_invalid;
  state = runtime::dds::HealthState::kNormal;
  why.clear();
  if (!link_->connected()) {
    state = link_->counters().connects == 0 && link_->last_error().empty()
                ? runtime::dds::HealthState::kBoot
                : runtime::dds::HealthState::kError;
    why = "modem " + link_->endpoint() + " not connected" +
          (link_->last_error().empty() ? "" : ": " + link_->last_error()) + "; retry in " +
          std::to_string(link_->backoff_s()) + " s";
  } else if (rejected > 0 || faulty()) {
    state = runtime::dds::HealthState::kDegraded;
    why = "rejected input or faulty cycles, see counters";
  }
}

}  // namespace sbnav::drivers::evologics
