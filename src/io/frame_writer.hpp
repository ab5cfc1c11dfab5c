// run.h5 frames written on their own thread from the snapshots the solver hands over: a
// bounded queue, so the solver waits rather than drop a frame; at a checkpoint the solver
// waits (drain) until every frame handed over is in the file. Each frame is flushed to disk
// as it is written, so a replay of the running run sees it.
#pragma once
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "io/run_file.hpp"
#include "snapshot/channels.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::io {

class FrameWriter {
 public:
  explicit FrameWriter(RunFile& file);
  ~FrameWriter() { finish(); }
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // hand a snapshot over (waits while the queue is full); false after a write failed
  bool push(snapshot::SnapshotPtr s);
  // every pushed snapshot written; rethrows the writer's error
  void drain();
  // write what is queued and stop the thread
  void finish();

 private:
  void run();
  RunFile& file_;
  snapshot::BoundedQueue<snapshot::SnapshotPtr> queue_{4};
  std::mutex m_;
  std::condition_variable cv_;
  long pushed_ = 0, written_ = 0;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace runout::io
