// The exchange channels between the solver thread and its consumers (DESIGN.md section 2):
//  - LatestSlot: the producer overwrites, a consumer takes the newest value and may skip
//    some (the window);
//  - BoundedQueue: lossless and ordered; a full queue blocks the producer (back-pressure,
//    the solver waits rather than drop a frame); close() ends the stream.
// Both are safe for any number of producer and consumer threads.
#pragma once
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace runout::snapshot {

// Lower the calling thread below the solver (nice +10; threads it starts afterwards, such as
// llvmpipe's rasterizers, inherit it). Snapshot consumers call it so that rendering, encoding
// and writing take the cores the solver leaves, rather than preempting one of its OpenMP
// threads and stalling the whole team at the next barrier. Best effort: errors are ignored.
void background_priority();

template <class T>
class LatestSlot {
 public:
  // store v as the newest value (replaces an unread one)
  void publish(T v) {
    std::lock_guard lock(m_);
    value_ = std::move(v);
    ++version_;
  }
  // the newest value if it is newer than `seen` (a version returned before; start at 0),
  // and advance `seen`; nullopt when nothing new was published
  std::optional<T> take_newer(std::uint64_t& seen) const {
    std::lock_guard lock(m_);
    if (version_ == seen || !value_) return std::nullopt;
    seen = version_;
    return value_;
  }
  // the newest value, if any
  std::optional<T> latest() const {
    std::lock_guard lock(m_);
    return value_;
  }
  // how many values were published so far
  std::uint64_t version() const {
    std::lock_guard lock(m_);
    return version_;
  }

 private:
  mutable std::mutex m_;
  std::optional<T> value_;
  std::uint64_t version_ = 0;
};

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity ? capacity : 1) {}

  // append v, waiting while the queue is full; false (v dropped) once the queue is closed
  bool push(T v) {
    std::unique_lock lock(m_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(v));
    not_empty_.notify_one();
    return true;
  }
  // the oldest item, waiting while the queue is empty and open; nullopt when closed and
  // drained (items pushed before close() are still delivered)
  std::optional<T> pop() {
    std::unique_lock lock(m_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return take(lock);
  }
  // the oldest item if one is there now
  std::optional<T> try_pop() {
    std::unique_lock lock(m_);
    return take(lock);
  }
  // no more pushes; wakes every waiting producer and consumer
  void close() {
    std::lock_guard lock(m_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }
  bool closed() const {
    std::lock_guard lock(m_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard lock(m_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  std::optional<T> take(std::unique_lock<std::mutex>&) {
    if (items_.empty()) return std::nullopt;
    std::optional<T> v(std::move(items_.front()));
    items_.pop_front();
    not_full_.notify_one();
    return v;
  }

  const std::size_t capacity_;
  mutable std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false;
};

}  // namespace runout::snapshot
