#include "io/frame_writer.hpp"

namespace runout::io {

FrameWriter::FrameWriter(RunFile& file) : file_(file), thread_([this] { run(); }) {}

bool FrameWriter::push(snapshot::SnapshotPtr s) {
  {
    std::lock_guard<std::mutex> l(m_);
    if (error_) return false;
    ++pushed_;
  }
  return queue_.push(std::move(s));
}

void FrameWriter::drain() {
  std::unique_lock<std::mutex> l(m_);
  cv_.wait(l, [this] { return written_ == pushed_ || error_; });
  if (error_) std::rethrow_exception(error_);
}

void FrameWriter::finish() {
  queue_.close();
  if (thread_.joinable()) thread_.join();
}

void FrameWriter::run() {
  snapshot::background_priority();
  while (auto s = queue_.pop()) {
    try {
      file_.write_frame(**s);
      // on disk at once, so that a replay of the running run (runout gui RUN_DIR) sees it
      file_.flush_data();
    } catch (...) {
      std::lock_guard<std::mutex> l(m_);
      error_ = std::current_exception();
      cv_.notify_all();
      queue_.close();
      return;
    }
    std::lock_guard<std::mutex> l(m_);
    ++written_;
    cv_.notify_all();
  }
}

}  // namespace runout::io
