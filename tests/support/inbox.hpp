#pragma once
// Samples received from Fast DDS's threads, with a condition variable to wait on.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace sbnav::test {

template <class T>
class Inbox {
 public:
  void push(const T& m) {
    std::lock_guard<std::mutex> lock(m_);
    items_.push_back(m);
    cv_.notify_all();
  }
  template <class Pred>
  bool wait(Pred pred, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] { return pred(items_); });
  }
  std::vector<T> all() const {
    std::lock_guard<std::mutex> lock(m_);
    return items_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<T> items_;
};

}  // namespace sbnav::test
