#include "sbnav/runtime/dds/raw.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "raw_type.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::runtime::dds {
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::uint64_t time_ns(const rtps::Time_t& t) {
  if (t.seconds() < 0) return 0;
  return static_cast<std::uint64_t>(t.seconds()) * 1'000'000'000ull + t.nanosec();
}

dds::ReliabilityQosPolicyKind to_dds(Reliability r) {
  return r == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS
                                     : dds::BEST_EFFORT_RELIABILITY_QOS;
}

eprosima::fastrtps::Duration_t duration(std::chrono::milliseconds d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                          static_cast<std::uint32_t>(ns % 1'000'000'000));
}

}  // namespace

const char* to_string(Reliability r) {
  return r == Reliability::kReliable ? "reliable" : "best_effort";
}

const char* to_string(Durability d) {
  switch (d) {
    case Durability::kVolatile: return "volatile";
    case Durability::kTransientLocal: return "transient_local";
    case Durability::kTransient: return "transient";
    case Durability::kPersistent: return "persistent";
  }
  return "unknown";
}

std::string guid_string(const Guid& g) {
  std::ostringstream s;
  s << from_guid(g);
  return s.str();
}

struct RawReader::Impl : dds::DataReaderListener {
  void on_data_available(dds::DataReader* r) override {
    // May run before create_datareader() returned and `reader` was set.
    dds::DataReader* none = nullptr;
    reader.compare_exchange_strong(none, r);
    if (on_data) on_data(*self);
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    spdlog::info("{}: {} writer{} matched (raw)", topic, s.current_count, s.current_count == 1 ? "" : "s");
    if (on_matched) on_matched(s.current_count);
  }
  RawReader* self = nullptr;
  Participant* participant = nullptr;
  std::string topic;
  std::function<void(RawReader&)> on_data;
  std::function<void(int)> on_matched;
  std::atomic<dds::DataReader*> reader{nullptr};
  RawSample sample;
};

RawReader::RawReader(Participant& p, const std::string& topic, const std::string& type_name,
                     const RawQos& qos, std::function<void(RawReader&)> on_data,
                     std::function<void(int)> on_matched)
    : impl_(std::make_unique<Impl>()) {
  impl_->self = this;
  impl_->participant = &p;
  impl_->topic = topic;
  impl_->on_data = std::move(on_data);
  impl_->on_matched = std::move(on_matched);
  auto* t = p.raw_topic(topic, type_name, qos.max_sample_bytes);
  dds::DataReaderQos q;
  const std::string profile = qos.profile.empty() ? "sbnav_reliable_reader" : qos.profile;
  if (p.subscriber()->get_datareader_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = to_dds(qos.reliability);
  q.durability().kind = to_dds(qos.durability);
  // Payloads of any size: grow the history's buffers on demand.
  q.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  auto* r = p.subscriber()->create_datareader(t, q, impl_.get());
  if (!r)
    throw DdsError("cannot create a reader on " + topic + permission_hint(p, topic, false));
  impl_->reader = r;
}

RawReader::~RawReader() {
  dds::DataReader* r = impl_->reader.load();
  r->set_listener(nullptr);
  impl_->participant->subscriber()->delete_datareader(r);
}

bool RawReader::take(std::vector<std::uint8_t>& bytes, RawSampleInfo& info) {
  dds::SampleInfo si;
  while (impl_->reader.load()->take_next_sample(&impl_->sample, &si) == ReturnCode_t::RETCODE_OK) {
    if (!si.valid_data) continue;
    bytes.swap(impl_->sample.bytes);  // both buffers keep their capacity
    info.writer = to_guid(si.sample_identity.writer_guid());
    info.sequence = si.sample_identity.sequence_number().to64long();
    info.source_time_ns = time_ns(si.source_timestamp);
    return true;
  }
  return false;
}

void RawReader::stop_listening() { impl_->reader.load()->set_listener(nullptr); }

const std::string& RawReader::topic() const { return impl_->topic; }

struct RawWriter::Impl : dds::DataWriterListener {
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    spdlog::info("{}: {} reader{} matched (raw)", topic, s.current_count, s.current_count == 1 ? "" : "s");
    std::lock_guard<std::mutex> lock(m);
    matched = s.current_count;
    cv.notify_all();
  }
  Participant* participant = nullptr;
  std::string topic;
  dds::DataWriter* writer = nullptr;
  RawSample sample;
  mutable std::mutex m;
  std::condition_variable cv;
  int matched = 0;
};

RawWriter::RawWriter(Participant& p, const std::string& topic, const std::string& type_name,
                     const RawQos& qos)
    : impl_(std::make_unique<Impl>()) {
  impl_->participant = &p;
  impl_->topic = topic;
  auto* t = p.raw_topic(topic, type_name, qos.max_sample_bytes);
  dds::DataWriterQos q;
  const std::string profile = qos.profile.empty() ? "sbnav_reliable_writer" : qos.profile;
  if (p.publisher()->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = to_dds(qos.reliability);
  q.durability().kind = to_dds(qos.durability);
  q.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  if (qos.history_samples > 0) {
    q.resource_limits().max_samples = qos.history_samples;
    q.resource_limits().max_samples_per_instance = qos.history_samples;
    q.resource_limits().allocated_samples = std::min(16, qos.history_samples);
  }
  impl_->writer = p.publisher()->create_datawriter(t, q, impl_.get());
  if (!impl_->writer)
    throw DdsError("cannot create a writer on " + topic + permission_hint(p, topic, true));
}

RawWriter::~RawWriter() {
  impl_->writer->set_listener(nullptr);
  impl_->participant->publisher()->delete_datawriter(impl_->writer);
}

std::vector<std::uint8_t>& RawWriter::buffer() { return impl_->sample.bytes; }

bool RawWriter::write() { return impl_->writer->write(&impl_->sample); }

bool RawWriter::write(const std::uint8_t* data, std::size_t size) {
  impl_->sample.bytes.assign(data, data + size);
  return write();
}

int RawWriter::matched() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->matched;
}

bool RawWriter::wait_for_readers(int n, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->m);
  return impl_->cv.wait_for(lock, timeout, [&] { return impl_->matched >= n; });
}

bool RawWriter::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  return impl_->writer->wait_for_acknowledgments(duration(timeout)) == ReturnCode_t::RETCODE_OK;
}

const std::string& RawWriter::topic() const { return impl_->topic; }

}  // namespace sbnav::runtime::dds
