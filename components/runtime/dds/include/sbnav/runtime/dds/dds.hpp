#pragma once
/// @file
/// The only place that touches Fast DDS entities: an RAII participant and typed, lossless
/// writers and readers. Writers never drop silently: write() retries while the reliable
/// history is full (back-pressure) and throws when the writer is gone or stopping.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>

#include <sbnav/msg/bounds.hpp>
#include <spdlog/spdlog.h>

#include "sbnav/runtime/dds/raw.hpp"
#include "sbnav/runtime/dds/topics.hpp"

namespace sbnav::runtime::dds {

/// Loads sbnav's QoS profiles once per process: $SBNAV_QOS_FILE, else the file shipped with the
/// sources. Returns the path loaded. Fast DDS also honours FASTRTPS_DEFAULT_PROFILES_FILE.
/// Also sets Fast DDS's own log level from $SBNAV_DDS_LOG (see dds_log_level()).
std::string load_profiles();

/// Fast DDS's log level for this process: $SBNAV_DDS_LOG = error (the default), warning or info
/// (info only where the library was built with it; Debian's Release build keeps warnings and
/// errors). Its messages go to the process's stderr, so to the component's log under `sbnav run`.
/// Warnings are where Fast DDS reports shared-memory ports it found dead and regenerated.
/// Throws DdsError on another value.
std::string dds_log_level();

/// DDS domain of sbnav processes: $SBNAV_DOMAIN, else 0.
int domain_id();

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A domain participant with one publisher and one subscriber. Deletes everything it created.
class Participant {
 public:
  /// `on_writer` (optional) gets the discovery of every remote writer from the start, so
  /// none is missed.
  explicit Participant(const std::string& name, WriterDiscoveryCallback on_writer = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic of `name` for type PST (registered once).
  template <class PST>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new PST());
    const std::string type_name = type.get_type_name();
    if (!registered_.count(type_name)) {
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw DdsError("cannot register type " + type_name);
      registered_.insert({type_name, true});
    }
    auto* t = participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (!t) throw DdsError("cannot create topic " + name);
    topics_[name] = t;
    return t;
  }

  /// The topic of `name` for a raw (bytes) type of `type_name`, registered once with room
  /// for `max_sample_bytes` (the first registration's size holds).
  eprosima::fastdds::dds::Topic* raw_topic(const std::string& name, const std::string& type_name,
                                           std::uint32_t max_sample_bytes);

  eprosima::fastdds::dds::DomainParticipant* get() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  const std::string& name() const { return name_; }
  /// The DDS-Security identity in use ($SBNAV_SECURITY_DIR), empty without security.
  const std::string& security_identity() const { return security_identity_; }
  /// Samples its typed writers refused for breaking a bound of their IDL (Writer::write).
  std::uint64_t refused_out_of_bounds() const { return refused_out_of_bounds_; }
  void count_refused_out_of_bounds() { ++refused_out_of_bounds_; }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  struct DiscoveryListener;
  std::string name_;
  std::string security_identity_;
  std::unique_ptr<DiscoveryListener> listener_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, bool> registered_;
  std::atomic<std::uint64_t> refused_out_of_bounds_{0};
};

/// Why a secure participant may be refused a writer (`publish`) or reader on `topic`, from its
/// governance and permissions ("; ..."); empty without DDS-Security.
std::string permission_hint(const Participant& p, const std::string& topic, bool publish);

/// The participant part of a GUID (the first 12 bytes of an entity's instance handle): which
/// process an endpoint belongs to.
using ParticipantId = std::array<std::uint8_t, 12>;
inline ParticipantId participant_of(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  ParticipantId id{};
  const eprosima::fastrtps::rtps::octet* v = h.value;
  std::memcpy(id.data(), v, id.size());
  return id;
}

/// Counts matched remote endpoints of a writer or reader, and remembers the participants of
/// every one ever matched.
class MatchCounter {
 public:
  void add(int change, const eprosima::fastrtps::rtps::InstanceHandle_t& remote = {}) {
    std::lock_guard<std::mutex> lock(m_);
    matched_ += change;
    if (change > 0) {
      total_ += static_cast<std::uint64_t>(change);
      peers_.insert(participant_of(remote));
    }
    cv_.notify_all();
  }
  /// Participants that ever had an endpoint matched with this one.
  std::set<ParticipantId> peers() const {
    std::lock_guard<std::mutex> lock(m_);
    return peers_;
  }
  int matched() const {
    std::lock_guard<std::mutex> lock(m_);
    return matched_;
  }
  /// Matches ever made (never decreases): a peer that was replaced (a restarted process)
  /// shows as a new match even while its dead predecessor is still matched.
  std::uint64_t total() const {
    std::lock_guard<std::mutex> lock(m_);
    return total_;
  }
  bool wait_for(int n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] { return matched_ >= n; });
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  int matched_ = 0;
  std::uint64_t total_ = 0;
  std::set<ParticipantId> peers_;
};

/// Lossless typed writer on a topic.
template <class T, class PST>
class Writer {
 public:
  Writer(Participant& p, const std::string& topic_name,
         const std::string& profile = "sbnav_reliable_writer")
      : p_(p), topic_(topic_name) {
    listener_.topic = topic_name;
    writer_ = p.publisher()->create_datawriter_with_profile(p.topic<PST>(topic_name), profile,
                                                            &listener_);
    if (!writer_)
      throw DdsError("cannot create writer on " + topic_name + " (profile " + profile + ")" +
                     permission_hint(p, topic_name, true));
  }
  ~Writer() {
    writer_->set_listener(nullptr);
    p_.publisher()->delete_datawriter(writer_);
    if (blocked_ > 0)
      spdlog::info("{}: {} published, {} waits on a full reader history", topic_, published_.load(),
                   blocked_.load());
    else
      spdlog::info("{}: {} published", topic_, published_.load());
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes `sample`, waiting while the readers' history is full. Throws if the writer fails
  /// or `stop` becomes true while waiting. A sample that breaks a sequence bound of its IDL is
  /// refused: not published, counted (refused(), the participant's refused_out_of_bounds(), in
  /// every Health of its process) and logged; returns false then. fastddsgen 2.x would send it
  /// (or, beyond the type's maximum size, fail the write, which looked like a full history
  /// here and was retried for ever).
  bool write(const T& sample, const std::atomic<bool>* stop = nullptr) {
    if (const std::string why = msg::bounds::violation(sample); !why.empty()) {
      const std::uint64_t n = ++refused_;
      p_.count_refused_out_of_bounds();
      if (n == 1 || n % 1000 == 0)
        spdlog::warn("{}: sample refused, it breaks its IDL: {} ({} refused so far)", topic_, why, n);
      return false;
    }
    for (;;) {
      if (writer_->write(const_cast<T*>(&sample))) {
        ++published_;
        return true;
      }
      ++blocked_;  // max_blocking_time elapsed with the history full: a slow reader
      if (stop && stop->load()) throw DdsError("stopped while writing on " + topic_);
      if (listener_.counter.matched() == 0 && blocked_ > 600)
        throw DdsError("write on " + topic_ + " keeps failing with no reader");
    }
  }

  bool wait_for_readers(int n, std::chrono::milliseconds timeout) {
    return listener_.counter.wait_for(n, timeout);
  }
  /// Waits until every matched reader acknowledged every sample written (a process that is
  /// about to exit calls it so that no late reader, such as a recorder, misses the tail).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1'000'000'000),
                                           static_cast<uint32_t>(ns % 1'000'000'000));
    return writer_->wait_for_acknowledgments(d) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  int matched() const { return listener_.counter.matched(); }
  std::uint64_t matches_total() const { return listener_.counter.total(); }
  /// Participants whose readers ever matched this writer.
  std::set<ParticipantId> reader_participants() const { return listener_.counter.peers(); }
  std::uint64_t published() const { return published_; }
  std::uint64_t blocked() const { return blocked_; }
  /// Samples refused because they break a bound of their IDL (never published).
  std::uint64_t refused() const { return refused_; }
  const std::string& topic() const { return topic_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      counter.add(s.current_count_change, s.last_subscription_handle);
      spdlog::info("{}: {} reader{} matched", topic, s.current_count, s.current_count == 1 ? "" : "s");
    }
    MatchCounter counter;
    std::string topic;
  };
  Participant& p_;
  std::string topic_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> blocked_{0};
  std::atomic<std::uint64_t> refused_{0};
};

/// Typed reader calling `on_sample` for every valid sample, from Fast DDS's threads (callers
/// synchronise their own state).
template <class T, class PST>
class Reader {
 public:
  Reader(Participant& p, const std::string& topic_name, std::function<void(const T&)> on_sample,
         const std::string& profile = "sbnav_reliable_reader")
      : p_(p), topic_(topic_name), listener_(std::move(on_sample)) {
    listener_.topic = topic_name;
    reader_ = p.subscriber()->create_datareader_with_profile(p.topic<PST>(topic_name), profile,
                                                             &listener_);
    if (!reader_)
      throw DdsError("cannot create reader on " + topic_name + " (profile " + profile + ")" +
                     permission_hint(p, topic_name, false));
  }
  ~Reader() {
    reader_->set_listener(nullptr);
    p_.subscriber()->delete_datareader(reader_);
    spdlog::info("{}: {} received", topic_, listener_.received.load());
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  bool wait_for_writers(int n, std::chrono::milliseconds timeout) {
    return listener_.counter.wait_for(n, timeout);
  }
  int matched() const { return listener_.counter.matched(); }
  std::uint64_t matches_total() const { return listener_.counter.total(); }
  std::uint64_t received() const { return listener_.received; }
  /// Participants whose writers delivered at least one sample to this reader (a reader
  /// matched is not yet a source: its samples prove the writer's side is up).
  std::set<ParticipantId> sources() const {
    std::lock_guard<std::mutex> lock(listener_.sources_mutex);
    return listener_.sources;
  }
  const std::string& topic() const { return topic_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    explicit Listener(std::function<void(const T&)> f) : on_sample(std::move(f)) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
      T sample;
      eprosima::fastdds::dds::SampleInfo info;
      while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        ++received;
        {
          const ParticipantId from = participant_of(info.publication_handle);
          std::lock_guard<std::mutex> lock(sources_mutex);
          if (from != last_source) {
            sources.insert(from);
            last_source = from;
          }
        }
        on_sample(sample);
      }
    }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      counter.add(s.current_count_change, s.last_publication_handle);
      spdlog::info("{}: {} writer{} matched", topic, s.current_count, s.current_count == 1 ? "" : "s");
    }
    using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
    std::function<void(const T&)> on_sample;
    std::string topic;
    MatchCounter counter;
    std::atomic<std::uint64_t> received{0};
    mutable std::mutex sources_mutex;
    std::set<ParticipantId> sources;
    ParticipantId last_source{};
  };
  Participant& p_;
  std::string topic_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace sbnav::runtime::dds
