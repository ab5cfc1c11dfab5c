// The frame recorder: a consumer thread that takes snapshots from a lossless bounded queue,
// renders each requested field offscreen and writes frames/<field>_NNNNNN.png (on a PNG
// encoder pool) and/or <field>.mp4 (through ffmpeg). NNNNNN counts snapshots from 0 in
// the order they arrive.
//
// Use from the solver side:
//   snapshot::BoundedQueue<snapshot::SnapshotPtr> q(4);
//   render::FrameRecorder rec(opts, q);       // throws now if ffmpeg is missing
//   ... at each output time: if (!q.push(snap)) -> the recorder failed, call rec.join()
//   q.close(); rec.join();                    // rethrows the recorder's first error
// The GL context is created on the recorder thread and never leaves it.
#pragma once
#include <atomic>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "render/context.hpp"
#include "render/renderer.hpp"
#include "snapshot/channels.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::render {

struct RecorderOptions {
  std::filesystem::path out_dir;      // frames/ and <field>.mp4 are written here
  std::vector<Field> fields = {Field::vorticity, Field::pressure};  // one frame series per field
  int width = 1920;                   // frame size, px
  int height = 1080;
  bool png = true;                    // frames/<field>_NNNNNN.png
  bool video = false;                 // <field>.mp4 (needs the ffmpeg program)
  double fps = 30.0;                  // video frame rate
  int encoder_threads = 2;            // PNG encoder threads
  long first_index = 0;               // NNNNNN of the first snapshot (a resumed run goes on)
  RenderOptions style;                // everything but the field, which `fields` sets
  // makes the GL context on the recorder thread (default: OSMesa offscreen)
  std::function<std::unique_ptr<GlContext>()> make_context = make_offscreen_context;
};

class FrameRecorder {
 public:
  using Queue = snapshot::BoundedQueue<snapshot::SnapshotPtr>;
  // checks ffmpeg (if video) and creates the frames directory before returning, then
  // starts the recorder thread; throws Error(io) on either
  FrameRecorder(RecorderOptions opts, Queue& queue);
  // closes the queue and joins (errors are then only logged)
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  // wait until the queue is closed and drained and every file is complete; rethrows the
  // recorder thread's first error (after which the queue is closed: pushes return false)
  void join();
  // snapshots fully rendered so far
  long frames() const { return frames_.load(); }

 private:
  void run();

  RecorderOptions opts_;
  Queue& queue_;
  std::atomic<long> frames_{0};
  std::exception_ptr error_;  // written by the thread, read after join
  std::thread thread_;
};

}  // namespace runout::render
