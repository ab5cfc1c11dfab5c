// Frame output: PNG files encoded on a pool of threads, and MP4 through the ffmpeg program.
#pragma once
#include <cstdint>
#include <exception>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render/image.hpp"
#include "snapshot/channels.hpp"

namespace runout::render {

// zlib level of every PNG written (stb's default is 8; 5 is about twice as fast for ~5 %
// larger frames)
inline constexpr int kPngLevel = 5;

// the image as PNG bytes (stb_image_write)
std::vector<std::uint8_t> encode_png(const Image& im);
// write `im` as a PNG file; throws Error(io) naming the path on failure
void write_png(const std::filesystem::path& path, const Image& im);

// Encodes and writes PNGs on `threads` threads, off the caller's thread. submit() hands an
// image over and waits only while `capacity` images are already queued (back-pressure, no
// frame is dropped).
class PngPool {
 public:
  explicit PngPool(int threads = 2, std::size_t capacity = 8);
  ~PngPool();  // finishes (errors are then only logged)
  PngPool(const PngPool&) = delete;
  PngPool& operator=(const PngPool&) = delete;

  void submit(std::filesystem::path path, Image im);
  // wait until every submitted image is written; throws the first write error
  void finish();
  long written() const;

 private:
  struct Job {
    std::filesystem::path path;
    Image image;
  };
  void work();

  snapshot::BoundedQueue<Job> queue_;
  std::vector<std::thread> threads_;
  mutable std::mutex m_;
  std::exception_ptr error_;
  long written_ = 0;
};

// full path of an executable found on PATH, or "" when there is none
std::string find_program(const std::string& name);
// throws Error(io) with an install hint when the ffmpeg program is not on PATH
void require_ffmpeg();

// Pipes raw RGB frames into ffmpeg, which writes H.264 (libx264, preset veryfast, crf 18)
// in yuv420p to an MP4 file. Frames must all be width x height. SIGPIPE is ignored by the
// process from the first VideoWriter on, so a dying ffmpeg is an error, not a crash.
class VideoWriter {
 public:
  VideoWriter(const std::filesystem::path& mp4, int width, int height, double fps = 30.0);
  ~VideoWriter();  // closes (errors are then only logged)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void write(const Image& im);
  // end the stream and wait for ffmpeg; throws Error(io) if it failed
  void close();
  long frames() const { return frames_; }

 private:
  std::filesystem::path path_;
  int width_, height_;
  int fd_ = -1;
  int pid_ = -1;
  long frames_ = 0;
};

}  // namespace runout::render
