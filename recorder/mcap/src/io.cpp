#include "io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "records.hpp"

namespace sbnav::recorder::mcap::detail {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

class FileSource final : public Source {
 public:
  explicit FileSource(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw BagError("cannot open bag " + path + ": " + errno_text(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const int err = errno;
      ::close(fd_);
      throw BagError("cannot stat bag " + path + ": " + errno_text(err));
    }
    if (S_ISDIR(st.st_mode)) {
      ::close(fd_);
      throw BagError("cannot read bag " + path + ": is a directory");
    }
    size_ = static_cast<uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  uint64_t size() const override { return size_; }
  const std::string& name() const override { return path_; }
  void read(uint64_t offset, void* dst, std::size_t n) const override {
    if (offset > size_ || n > size_ - offset) {
      throw BagError(path_ + ": read of " + std::to_string(n) + " bytes at offset " +
                         std::to_string(offset) + " passes the end of the file (" +
                         std::to_string(size_) + " bytes)",
                     offset);
    }
    auto* out = static_cast<uint8_t*>(dst);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t got = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) {
        throw BagError(path_ + ": read failed at offset " + std::to_string(offset + done) + ": " +
                           errno_text(errno),
                       offset + done);
      }
      if (got == 0) {
        throw BagError(
            path_ + ": file shrank while reading, at offset " + std::to_string(offset + done),
            offset + done);
      }
      done += static_cast<std::size_t>(got);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

class MemorySource final : public Source {
 public:
  MemorySource(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  uint64_t size() const override { return size_; }
  const std::string& name() const override { return name_; }
  void read(uint64_t offset, void* dst, std::size_t n) const override {
    const uint8_t* p = view(offset, n);
    if (p == nullptr) {
      throw BagError(name_ + ": read of " + std::to_string(n) + " bytes at offset " +
                         std::to_string(offset) + " passes the end (" + std::to_string(size_) +
                         " bytes)",
                     offset);
    }
    if (n > 0) std::memcpy(dst, p, n);
  }
  const uint8_t* view(uint64_t offset, std::size_t n) const override {
    if (offset > size_ || n > size_ - offset) return nullptr;
    return data_ + offset;
  }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::string name_ = "<memory>";
};

}  // namespace

std::unique_ptr<Source> open_file_source(const std::string& path) {
  return std::make_unique<FileSource>(path);
}

std::unique_ptr<Source> memory_source(const uint8_t* data, std::size_t size) {
  return std::make_unique<MemorySource>(data, size);
}

const uint8_t* ReadAhead::get(uint64_t offset, std::size_t n, uint64_t limit) {
  if (const uint8_t* p = src_.view(offset, n)) return p;
  if (offset >= buf_offset_ && offset - buf_offset_ <= buf_len_ &&
      n <= buf_len_ - (offset - buf_offset_)) {
    return buf_.data() + (offset - buf_offset_);
  }
  // Refill from `offset`: at least n bytes, up to the window, never past the end.
  const uint64_t size = std::min(src_.size(), limit);
  std::size_t len = n;
  if (offset < size) {
    len = static_cast<std::size_t>(std::min<uint64_t>(std::max(n, window_), size - offset));
    len = std::max(len, n);
  }
  buf_.reserve(std::max(len, buf_.capacity()));
  src_.read(offset, buf_.data(), n);  // throws when n bytes are not there
  if (len > n) src_.read(offset + n, buf_.data() + n, len - n);
  buf_offset_ = offset;
  buf_len_ = len;
  return buf_.data();
}

Sink::Sink(int fd, std::vector<uint8_t>* mem, std::string path)
    : fd_(fd), mem_(mem), path_(std::move(path)) {
  if (fd_ >= 0) buf_.reserve(std::size_t{4} << 20);
}

Sink::~Sink() { abandon(); }

std::unique_ptr<Sink> Sink::create_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw BagError("cannot create bag " + path + ": " + errno_text(errno));
  return std::unique_ptr<Sink>(new Sink(fd, nullptr, path));
}

std::unique_ptr<Sink> Sink::memory(std::vector<uint8_t>& out) {
  return std::unique_ptr<Sink>(new Sink(-1, &out, "<memory>"));
}

void Sink::fail(const std::string& what, int err) {
  failed_ = true;
  throw BagError("writing bag " + path_ + " failed: " + what + ": " + errno_text(err));
}

void Sink::write_fd(const uint8_t* p, std::size_t n) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t put = ::write(fd_, p + done, n - done);
    if (put < 0 && errno == EINTR) continue;
    if (put < 0) fail("write at offset " + std::to_string(written_ + done), errno);
    if (put == 0) fail("write at offset " + std::to_string(written_ + done), EIO);
    done += static_cast<std::size_t>(put);
  }
  written_ += n;
}

void Sink::append(const void* p, std::size_t n) {
  if (failed_) throw BagError("writing bag " + path_ + ": an earlier write failed");
  if (closed_) throw BagError("writing bag " + path_ + ": the bag is closed");
  const auto* b = static_cast<const uint8_t*>(p);
  crc_ = crc32_update(crc_, b, n);
  offset_ += n;
  if (mem_ != nullptr) {
    mem_->insert(mem_->end(), b, b + n);
    return;
  }
  if (n >= buf_.capacity() / 2) {  // large payloads go straight to the file
    if (!buf_.empty()) {
      write_fd(buf_.data(), buf_.size());
      buf_.clear();
    }
    write_fd(b, n);
    return;
  }
  if (buf_.size() + n > buf_.capacity()) flush();
  buf_.insert(buf_.end(), b, b + n);
}

void Sink::flush() {
  if (failed_) throw BagError("writing bag " + path_ + ": an earlier write failed");
  if (mem_ != nullptr || buf_.empty()) return;
  write_fd(buf_.data(), buf_.size());
  buf_.clear();
}

void Sink::sync() {
  flush();
  if (fd_ >= 0 && ::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) fail("fsync", errno);
}

void Sink::close() {
  if (closed_) return;
  flush();
  closed_ = true;
  if (fd_ >= 0) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("close", errno);
  }
}

void Sink::abandon() noexcept {
  closed_ = true;
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace sbnav::recorder::mcap::detail
