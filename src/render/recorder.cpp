#include "render/recorder.hpp"

#include <cstdio>
#include <map>

#include "core/error.hpp"
#include "core/log.hpp"
#include "render/frames.hpp"

namespace runout::render {

FrameRecorder::FrameRecorder(RecorderOptions opts, Queue& queue) : opts_(std::move(opts)), queue_(queue) {
  if (opts_.video) require_ffmpeg();
  if (opts_.fields.empty()) throw config_error("frame recorder: no field to render");
  std::error_code ec;
  std::filesystem::create_directories(opts_.out_dir / "frames", ec);
  if (ec) throw io_error("cannot create " + (opts_.out_dir / "frames").string() + ": " + ec.message());
  thread_ = std::thread([this] { run(); });
}

FrameRecorder::~FrameRecorder() {
  queue_.close();
  try {
    join();
  } catch (const std::exception& e) {
    log::warn(std::string("frame recorder: ") + e.what());
  }
}

void FrameRecorder::join() {
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void FrameRecorder::run() {
  snapshot::background_priority();
  try {
    auto ctx = opts_.make_context();
    ctx->make_current();
    Renderer renderer(*ctx, opts_.width, opts_.height);
    std::unique_ptr<PngPool> pngs;
    if (opts_.png) pngs = std::make_unique<PngPool>(opts_.encoder_threads, 2 * std::size_t(opts_.encoder_threads) + 2);
    std::map<Field, std::unique_ptr<VideoWriter>> videos;
    long index = opts_.first_index;
    while (auto snap = queue_.pop()) {
      for (Field f : opts_.fields) {
        RenderOptions ro = opts_.style;
        ro.field = f;
        renderer.draw(**snap, ro);
        Image im = renderer.read_back();
        if (opts_.video) {
          auto& v = videos[f];
          if (!v) v = std::make_unique<VideoWriter>(opts_.out_dir / (std::string(field_name(f)) + ".mp4"), im.width, im.height, opts_.fps);
          v->write(im);
        }
        if (pngs) {
          char name[64];
          std::snprintf(name, sizeof name, "%s_%06ld.png", field_name(f), index);
          pngs->submit(opts_.out_dir / "frames" / name, std::move(im));
        }
      }
      ++index;
      frames_.fetch_add(1);
    }
    for (auto& [f, v] : videos) v->close();
    if (pngs) pngs->finish();
  } catch (...) {
    error_ = std::current_exception();
    queue_.close();  // the producer's next push returns false instead of blocking
  }
}

}  // namespace runout::render
