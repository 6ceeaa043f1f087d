#include "sbnav/drivers/evologics/ranging.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sbnav::drivers::evologics {

namespace {
constexpr std::string_view kSendIm = "AT*SENDIM";
constexpr std::string_view kQueryTime = "AT?T";
}  // namespace

const char* to_string(CycleOutcome outcome) {
  switch (outcome) {
    case CycleOutcome::kMeasured:
      return "measured";
    case CycleOutcome::kSendRejected:
      return "send_rejected";
    case CycleOutcome::kFailedIm:
      return "failed_im";
    case CycleOutcome::kDeliveryTimeout:
      return "delivery_timeout";
    case CycleOutcome::kQueryRejected:
      return "query_rejected";
    case CycleOutcome::kQueryTimeout:
      return "query_timeout";
    case CycleOutcome::kBadPropagationTime:
      return "bad_propagation_time";
    case CycleOutcome::kNoReply:
      return "no_reply";
    case CycleOutcome::kOverrun:
      return "overrun";
  }
  return "?";
}

RangingCycle::RangingCycle(RangingConfig cfg, ReplyFilter accept_reply)
    : cfg_(cfg), accept_reply_(std::move(accept_reply)) {
  if (cfg_.beacon_address < 1 || cfg_.beacon_address > 254) {
    throw std::invalid_argument("ranging: beacon_address outside 1..254");
  }
  if (!(cfg_.sound_speed_mps >= 1300.0 && cfg_.sound_speed_mps <= 1700.0)) {
    throw std::invalid_argument("ranging: sound_speed_mps outside 1300..1700");
  }
  if (cfg_.cycle_timeout_ns <= 0 || cfg_.query_timeout_ns <= 0) {
    throw std::invalid_argument("ranging: timeouts must be positive");
  }
  if (!(cfg_.max_range_m > 0.0)) throw std::invalid_argument("ranging: max_range_m <= 0");
}

std::string RangingCycle::start(std::int64_t now_ns, std::string_view ping) {
  std::string cmd = encode_send_im(cfg_.beacon_address, ping, true, cfg_.framing);
  if (busy()) end(CycleOutcome::kOverrun);
  cur_ = CycleResult{};
  cur_.cycle = next_cycle_++;
  cur_.transmit_ns = now_ns;
  cycle_deadline_ns_ = now_ns + cfg_.cycle_timeout_ns;
  state_ = State::kAwaitDelivery;
  ++counters_.cycles;
  return cmd;
}

bool RangingCycle::answers(const Event& ev, std::string_view command) const {
  // Data mode names the command; in command mode it is what the decoder was told to expect,
  // or empty if it was told nothing.
  return ev.command == command || ev.command.empty();
}

std::string RangingCycle::on_event(const Event& ev, std::int64_t now_ns) {
  on_time(now_ns);
  switch (ev.kind) {
    case EventKind::kError:
    case EventKind::kBusy:
      if (state_ == State::kAwaitDelivery && answers(ev, kSendIm)) {
        end(CycleOutcome::kSendRejected);
      } else if (state_ == State::kAwaitTime && answers(ev, kQueryTime)) {
        end(CycleOutcome::kQueryRejected);
      }
      break;
    case EventKind::kDeliveredIm:
      if (state_ == State::kAwaitDelivery && ev.address == cfg_.beacon_address) {
        cur_.delivered_ns = now_ns;
        query_deadline_ns_ = now_ns + cfg_.query_timeout_ns;
        state_ = State::kAwaitTime;
        return encode_command(kQueryTime, cfg_.framing);
      }
      ++counters_.unexpected_events;
      break;
    case EventKind::kFailedIm:
      if (state_ == State::kAwaitDelivery && ev.address == cfg_.beacon_address) {
        end(CycleOutcome::kFailedIm);
      } else {
        ++counters_.unexpected_events;
      }
      break;
    case EventKind::kPropagationTime: {
      if (state_ != State::kAwaitTime) {
        ++counters_.unexpected_events;
        break;
      }
      const double t_s = ev.propagation_time_s;
      const double range_m = cfg_.sound_speed_mps * t_s;
      if (!(t_s > 0.0) || !(range_m <= cfg_.max_range_m)) {
        end(CycleOutcome::kBadPropagationTime);
        break;
      }
      cur_.travel_time_s = t_s;
      cur_.range_m = range_m;
      cur_.stamp_ns = cur_.transmit_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
      if (cur_.reply_size > 0) {
        end(CycleOutcome::kMeasured);
      } else {
        state_ = State::kAwaitReply;
      }
      break;
    }
    case EventKind::kRecvIm:
    case EventKind::kRecvIms:
    case EventKind::kRecvPbm: {
      if (!busy() || ev.im.source != cfg_.beacon_address) {
        ++counters_.foreign_messages;
        break;
      }
      if (cur_.reply_size > 0 || ev.im.data.empty() || ev.im.data.size() > cur_.reply.size() ||
          (accept_reply_ && !accept_reply_(ev.im.data))) {
        ++counters_.replies_rejected;
        break;
      }
      std::copy(ev.im.data.begin(), ev.im.data.end(), cur_.reply.begin());
      cur_.reply_size = ev.im.data.size();
      cur_.reply_ns = now_ns;
      if (state_ == State::kAwaitReply) end(CycleOutcome::kMeasured);
      break;
    }
    default:
      break;
  }
  return {};
}

void RangingCycle::on_time(std::int64_t now_ns) {
  if (!busy() || now_ns < deadline_ns()) return;
  switch (state_) {
    case State::kAwaitDelivery:
      end(CycleOutcome::kDeliveryTimeout);
      break;
    case State::kAwaitTime:
      end(now_ns >= query_deadline_ns_ ? CycleOutcome::kQueryTimeout
                                       : CycleOutcome::kDeliveryTimeout);
      break;
    case State::kAwaitReply:
      end(CycleOutcome::kNoReply);
      break;
    case State::kIdle:
      break;
  }
}

std::int64_t RangingCycle::deadline_ns() const {
  switch (state_) {
    case State::kIdle:
      return std::numeric_limits<std::int64_t>::max();
    case State::kAwaitTime:
      return std::min(cycle_deadline_ns_, query_deadline_ns_);
    default:
      return cycle_deadline_ns_;
  }
}

std::string_view RangingCycle::awaited_reply() const {
  switch (state_) {
    case State::kAwaitDelivery:
      return kSendIm;
    case State::kAwaitTime:
      return kQueryTime;
    default:
      return {};
  }
}

std::vector<CycleResult> RangingCycle::take_results() {
  std::vector<CycleResult> out;
  out.swap(done_);
  return out;
}

void RangingCycle::end(CycleOutcome outcome) {
  cur_.outcome = outcome;
  if (outcome != CycleOutcome::kMeasured && outcome != CycleOutcome::kNoReply) {
    // Whatever partial range there was is not a measurement of this cycle.
    cur_.travel_time_s = std::numeric_limits<double>::quiet_NaN();
    cur_.range_m = std::numeric_limits<double>::quiet_NaN();
    cur_.stamp_ns = -1;
  }
  switch (outcome) {
    case CycleOutcome::kMeasured:
      ++counters_.measured;
      break;
    case CycleOutcome::kSendRejected:
      ++counters_.send_rejected;
      break;
    case CycleOutcome::kFailedIm:
      ++counters_.failed_im;
      break;
    case CycleOutcome::kDeliveryTimeout:
      ++counters_.delivery_timeouts;
      break;
    case CycleOutcome::kQueryRejected:
      ++counters_.query_rejected;
      break;
    case CycleOutcome::kQueryTimeout:
      ++counters_.query_timeouts;
      break;
    case CycleOutcome::kBadPropagationTime:
      ++counters_.bad_propagation_time;
      break;
    case CycleOutcome::kNoReply:
      ++counters_.no_reply;
      break;
    case CycleOutcome::kOverrun:
      ++counters_.overruns;
      break;
  }
  done_.push_back(cur_);
  state_ = State::kIdle;
}

}  // namespace sbnav::drivers::evologics
