/// @file
/// The MCAP reader's merge read (chunks and loose messages in log-time order) and its public API.

#include <algorithm>
#include <queue>

#include "reader_impl.hpp"

namespace sbnav::recorder::mcap {

using namespace detail;

void McapReader::Impl::read(const std::function<bool(const MessageView&)>& on_message) {
  std::vector<const ChunkRef*> order;
  order.reserve(chunks.size());
  for (const ChunkRef& r : chunks) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [](const ChunkRef* a, const ChunkRef* b) {
    return a->start_time < b->start_time;
  });
  std::vector<LooseRef> loose_sorted = loose;
  std::stable_sort(loose_sorted.begin(), loose_sorted.end(),
                   [](const LooseRef& a, const LooseRef& b) { return a.log_time < b.log_time; });

  std::vector<std::unique_ptr<Slot>> slots;
  std::vector<std::size_t> free_slots;
  auto key_less = [&](std::size_t a, std::size_t b) {  // heap order: greater = later
    const Slot& x = *slots[a];
    const Slot& y = *slots[b];
    const Entry& ex = x.entries[x.next];
    const Entry& ey = y.entries[y.next];
    if (ex.log_time != ey.log_time) return ex.log_time > ey.log_time;
    if (x.chunk_offset != y.chunk_offset) return x.chunk_offset > y.chunk_offset;
    return ex.record_pos > ey.record_pos;
  };
  std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(key_less)> heap(key_less);
  std::size_t next_chunk = 0;
  std::size_t li = 0;
  std::vector<uint8_t> loose_buf;

  for (;;) {
    // The earliest message waiting; no sentinel time: a message may be logged at 2^64 - 1
    // (with UINT64_MAX for "none", such a message ended the read and was silently lost).
    bool waiting = false;
    uint64_t t_min = 0;
    if (!heap.empty()) {
      const Slot& s = *slots[heap.top()];
      t_min = s.entries[s.next].log_time;
      waiting = true;
    }
    if (li < loose_sorted.size()) {
      t_min = waiting ? std::min(t_min, loose_sorted[li].log_time) : loose_sorted[li].log_time;
      waiting = true;
    }
    if (next_chunk < order.size() && (!waiting || order[next_chunk]->start_time <= t_min)) {
      std::size_t id;
      if (!free_slots.empty()) {
        id = free_slots.back();
        free_slots.pop_back();
      } else {
        id = slots.size();
        slots.push_back(std::make_unique<Slot>());
      }
      load_chunk(*order[next_chunk++], *slots[id], false);
      if (slots[id]->entries.empty()) {
        free_slots.push_back(id);
      } else {
        heap.push(id);
      }
      continue;
    }
    if (!waiting) break;
    bool take_loose = false;
    if (li < loose_sorted.size()) {
      if (heap.empty()) {
        take_loose = true;
      } else {
        const Slot& s = *slots[heap.top()];
        const Entry& e = s.entries[s.next];
        const LooseRef& l = loose_sorted[li];
        take_loose =
            l.log_time < e.log_time || (l.log_time == e.log_time && l.offset < s.chunk_offset);
      }
    }
    MessageView v;
    if (take_loose) {
      const LooseRef& l = loose_sorted[li++];
      loose_buf.resize(static_cast<std::size_t>(l.length));
      src->read(l.offset, loose_buf.data(), loose_buf.size());
      Cursor c(loose_buf.data() + kRecordHeaderSize, loose_buf.size() - kRecordHeaderSize,
               l.offset + kRecordHeaderSize, "Message");
      const MessageHeader m = parse_message_header(c);
      auto [p, n] = c.rest();
      v.channel = m.channel_id;
      v.sequence = m.sequence;
      v.log_time_ns = m.log_time;
      v.publish_time_ns = m.publish_time;
      v.data = p;
      v.size = n;
      if (!on_message(v)) return;
      continue;
    }
    const std::size_t id = heap.top();
    heap.pop();
    Slot& s = *slots[id];
    const Entry& e = s.entries[s.next++];
    v.channel = e.channel;
    v.sequence = e.sequence;
    v.log_time_ns = e.log_time;
    v.publish_time_ns = e.publish_time;
    v.data = s.buf.data() + e.data_pos;
    v.size = e.size;
    const bool more = on_message(v);
    if (s.next < s.entries.size()) {
      heap.push(id);
    } else {
      free_slots.push_back(id);
    }
    if (!more) return;
  }
}

namespace {
class AliasSource final : public detail::Source {
 public:
  explicit AliasSource(const detail::Source& s) : s_(s) {}
  uint64_t size() const override { return s_.size(); }
  void read(uint64_t offset, void* dst, std::size_t n) const override { s_.read(offset, dst, n); }
  const uint8_t* view(uint64_t offset, std::size_t n) const override { return s_.view(offset, n); }
  const std::string& name() const override { return s_.name(); }

 private:
  const detail::Source& s_;
};
}  // namespace

std::unique_ptr<detail::Source> McapReader::Impl::memory_alias() const {
  return std::make_unique<AliasSource>(*src);
}

McapReader::McapReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
McapReader::~McapReader() = default;

std::unique_ptr<McapReader> McapReader::open(const std::string& path,
                                             const ReaderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->src = detail::open_file_source(path);
  impl->options = options;
  impl->open();
  return std::unique_ptr<McapReader>(new McapReader(std::move(impl)));
}

std::unique_ptr<McapReader> McapReader::open_memory(const uint8_t* data, std::size_t size,
                                                    const ReaderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->src = detail::memory_source(data, size);
  impl->options = options;
  impl->open();
  return std::unique_ptr<McapReader>(new McapReader(std::move(impl)));
}

std::vector<ChannelStats> McapReader::channels() const {
  std::vector<ChannelStats> out;
  for (const auto& [id, c] : impl_->channel_records) {
    ChannelStats s;
    s.id = id;
    s.channel.topic = c.topic;
    s.channel.message_encoding = c.message_encoding;
    s.channel.metadata = c.metadata;
    if (c.schema_id != 0) {
      const auto it = impl_->schemas.find(c.schema_id);
      if (it != impl_->schemas.end()) {
        s.channel.schema = Schema{it->second.name, it->second.encoding, it->second.data};
      }
    }
    const auto a = impl_->acc.find(id);
    if (a != impl_->acc.end() && a->second.count > 0) {
      s.message_count = a->second.count;
      if (a->second.timed) {
        s.first_log_time_ns = a->second.first;
        s.last_log_time_ns = a->second.last;
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::map<std::string, std::map<std::string, std::string>> McapReader::metadata() const {
  std::map<std::string, std::map<std::string, std::string>> out;
  for (const MetadataRecord& m : impl_->metadata) {
    auto& dst = out[m.name];
    for (const auto& [k, v] : m.values) dst[k] = v;
  }
  return out;
}

void McapReader::read(const std::function<bool(const MessageView&)>& on_message) {
  impl_->read(on_message);
}

const FileSummary& McapReader::summary() const { return impl_->summary; }

void McapReader::verify() { impl_->verify(); }

std::unique_ptr<Reader> open_mcap_reader(const std::string& path) { return McapReader::open(path); }

}  // namespace sbnav::recorder::mcap
