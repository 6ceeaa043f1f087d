// Byte sources (file or memory) for the reader, and the buffered, CRC-tracking byte sink of
// the writer and of recover.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sbnav::recorder::mcap::detail {

class Source {
 public:
  virtual ~Source() = default;
  virtual uint64_t size() const = 0;
  // Copies exactly n bytes at `offset`; throws BagError (with the offset) otherwise.
  virtual void read(uint64_t offset, void* dst, std::size_t n) const = 0;
  // Bytes at [offset, offset + n) without a copy when the source is in memory, else null.
  virtual const uint8_t* view(uint64_t /*offset*/, std::size_t /*n*/) const { return nullptr; }
  virtual const std::string& name() const = 0;
};

std::unique_ptr<Source> open_file_source(const std::string& path);
std::unique_ptr<Source> memory_source(const uint8_t* data, std::size_t size);

// A heap buffer that grows without zero-filling (decompressed chunks of up to GiBs).
class ByteBlock {
 public:
  uint8_t* reserve(std::size_t n) {
    if (n > capacity_) {
      data_.reset(new uint8_t[n]);
      capacity_ = n;
    }
    size_ = n;
    return data_.get();
  }
  uint8_t* data() { return data_.get(); }
  const uint8_t* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  void release() {
    data_.reset();
    capacity_ = size_ = 0;
  }

 private:
  std::unique_ptr<uint8_t[]> data_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
};

// Sequential reads through a window (linear scans read records in file order).
class ReadAhead {
 public:
  explicit ReadAhead(const Source& src, std::size_t window = std::size_t{1} << 20)
      : src_(src), window_(window) {}
  // Pointer to n bytes at `offset`, valid until the next call; reads ahead up to `limit`.
  const uint8_t* get(uint64_t offset, std::size_t n, uint64_t limit = UINT64_MAX);

 private:
  const Source& src_;
  std::size_t window_;
  ByteBlock buf_;
  uint64_t buf_offset_ = 0;
  std::size_t buf_len_ = 0;
};

// Buffered output to a file descriptor or to a vector, with the running CRC32 of the bytes
// since the last crc_restart(). Every failure throws BagError with the path and strerror,
// and the sink stays failed.
class Sink {
 public:
  static std::unique_ptr<Sink> create_file(const std::string& path);
  static std::unique_ptr<Sink> memory(std::vector<uint8_t>& out);
  ~Sink();
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;

  void append(const void* p, std::size_t n);
  void append(const std::vector<uint8_t>& v) { append(v.data(), v.size()); }
  uint64_t offset() const { return offset_; }
  uint32_t crc() const { return crc_; }
  void crc_restart() { crc_ = 0; }
  // Writes the buffered bytes to the file (a no-op in memory).
  void flush();
  void sync();
  // Flushes and closes; throws if closing reports an error (deferred ENOSPC, EIO).
  void close();
  // Closes without flushing and without throwing (destructor paths).
  void abandon() noexcept;
  bool failed() const { return failed_; }
  const std::string& path() const { return path_; }

 private:
  Sink(int fd, std::vector<uint8_t>* mem, std::string path);
  [[noreturn]] void fail(const std::string& what, int err);
  void write_fd(const uint8_t* p, std::size_t n);
  int fd_ = -1;
  std::vector<uint8_t>* mem_ = nullptr;
  std::string path_;
  std::vector<uint8_t> buf_;
  uint64_t offset_ = 0;   // bytes appended
  uint64_t written_ = 0;  // bytes handed to the file
  uint32_t crc_ = 0;
  bool failed_ = false;
  bool closed_ = false;
};

}  // namespace sbnav::recorder::mcap::detail
