// The one in-memory storage of the tests. Writer and Reader for front-end tests (recorder,
// player, bag tools): a MockBag is what a
// MockWriter wrote and what a MockReader reads, with the same contracts as the MCAP storage
// (dense channel ids from 1, schema-free checks, log-time order with ties in write order,
// BagError on misuse) and an injectable write failure ("disk full").
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/recorder/storage/storage.hpp"

namespace sbnav::recorder::storage::testing {

struct StoredMessage {
  ChannelId channel = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  std::vector<uint8_t> data;
};

struct MockBag {
  std::vector<Channel> channels;  // channels[id - 1]
  std::vector<StoredMessage> messages;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  bool closed = false;
  std::size_t flushes = 0;  // Writer::flush() calls
  std::vector<std::size_t> flush_after;  // messages.size() at each flush() (chunk boundaries)
  // The write() (counting from 0) that throws BagError as a full disk would; later calls
  // throw too. Unset: never.
  std::optional<std::size_t> fail_at_write;
};

class MockWriter final : public Writer {
 public:
  explicit MockWriter(std::shared_ptr<MockBag> bag) : bag_(std::move(bag)) {}

  ChannelId add_channel(const Channel& channel) override {
    check_open();
    bag_->channels.push_back(channel);
    return static_cast<ChannelId>(bag_->channels.size());
  }

  void write(const MessageView& m) override {
    check_open();
    if (bag_->fail_at_write && writes_ >= *bag_->fail_at_write) {
      throw BagError("writing bag <mock> failed: No space left on device");
    }
    ++writes_;
    if (m.channel == 0 || m.channel > bag_->channels.size()) {
      throw BagError("write to unknown channel id " + std::to_string(m.channel));
    }
    StoredMessage s;
    s.channel = m.channel;
    s.sequence = m.sequence;
    s.log_time_ns = m.log_time_ns;
    s.publish_time_ns = m.publish_time_ns;
    s.data.assign(m.data, m.data + m.size);
    bag_->messages.push_back(std::move(s));
  }

  void flush() override {
    check_open();
    ++bag_->flushes;
    bag_->flush_after.push_back(bag_->messages.size());
  }

  void add_metadata(const std::string& name,
                    const std::map<std::string, std::string>& values) override {
    check_open();
    for (const auto& [k, v] : values) bag_->metadata[name][k] = v;
  }

  void close() override { bag_->closed = true; }

 private:
  void check_open() const {
    if (bag_->closed) throw BagError("writing bag <mock>: the writer is closed");
  }
  std::shared_ptr<MockBag> bag_;
  std::size_t writes_ = 0;
};

class MockReader final : public Reader {
 public:
  explicit MockReader(std::shared_ptr<const MockBag> bag) : bag_(std::move(bag)) {}

  std::vector<ChannelStats> channels() const override {
    std::vector<ChannelStats> out;
    for (std::size_t i = 0; i < bag_->channels.size(); ++i) {
      ChannelStats s;
      s.id = static_cast<ChannelId>(i + 1);
      s.channel = bag_->channels[i];
      for (const StoredMessage& m : bag_->messages) {
        if (m.channel != s.id) continue;
        if (s.message_count == 0 || m.log_time_ns < s.first_log_time_ns) {
          s.first_log_time_ns = m.log_time_ns;
        }
        s.last_log_time_ns = std::max(s.last_log_time_ns, m.log_time_ns);
        ++s.message_count;
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  std::map<std::string, std::map<std::string, std::string>> metadata() const override {
    return bag_->metadata;
  }

  void read(const std::function<bool(const MessageView&)>& on_message) override {
    std::vector<const StoredMessage*> order;
    for (const StoredMessage& m : bag_->messages) order.push_back(&m);
    std::stable_sort(order.begin(), order.end(),
                     [](const StoredMessage* a, const StoredMessage* b) {
                       return a->log_time_ns < b->log_time_ns;
                     });
    for (const StoredMessage* m : order) {
      MessageView v;
      v.channel = m->channel;
      v.sequence = m->sequence;
      v.log_time_ns = m->log_time_ns;
      v.publish_time_ns = m->publish_time_ns;
      v.data = m->data.data();
      v.size = m->data.size();
      if (!on_message(v)) return;
    }
  }

 private:
  std::shared_ptr<const MockBag> bag_;
};

}  // namespace sbnav::recorder::storage::testing
