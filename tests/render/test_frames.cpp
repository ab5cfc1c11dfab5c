// Frame files: PNG round trip, the encoder pool, the ffmpeg pipe, the recorder thread.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>

#include "core/error.hpp"
#include "render/frames.hpp"
#include "render/recorder.hpp"
#include "snapshot/channels.hpp"
#include "snapshot/snapshot.hpp"

namespace fs = std::filesystem;
using namespace runout;
using render::Image;

namespace {

Image pattern(int w, int h, int k) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto* p = im.pixel(x, y);
      p[0] = std::uint8_t(x + 3 * k);
      p[1] = std::uint8_t(y * 2);
      p[2] = std::uint8_t((x ^ y) + k);
    }
  return im;
}

Image load_png(const fs::path& p) {
  int w = 0, h = 0, c = 0;
  unsigned char* d = stbi_load(p.c_str(), &w, &h, &c, 3);
  if (!d) return {};
  Image im(w, h);
  std::copy(d, d + std::size_t(w) * h * 3, im.rgb.begin());
  stbi_image_free(d);
  return im;
}

// an empty directory of this test process under the temporary directory (never the
// working directory: the tests may be run from the source tree)
struct TempRoot {
  fs::path path = fs::path(testing::TempDir()) / ("runout_frames_test_" + std::to_string(getpid()));
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
fs::path fresh_dir(const std::string& name) {
  static TempRoot root;  // removed when the test program ends
  const fs::path d = root.path / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// ffprobe's count of decoded video frames and the stream's codec, size, pixel format
std::string probe(const fs::path& mp4) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=codec_name,width,height,pix_fmt,nb_read_frames -of csv=p=0 '" + mp4.string() + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  if (!p) return "";
  char buf[256] = {};
  std::string out;
  while (std::fgets(buf, sizeof buf, p.get())) out += buf;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace

TEST(Frames, PngRoundTripIsLossless) {
  const auto d = fresh_dir("png");
  const Image im = pattern(97, 31, 1);  // odd sizes: no row padding assumptions
  render::write_png(d / "a.png", im);
  const Image back = load_png(d / "a.png");
  ASSERT_EQ(back.width, 97);
  ASSERT_EQ(back.height, 31);
  EXPECT_EQ(back.rgb, im.rgb);
  EXPECT_THROW(render::write_png(d / "missing_dir" / "a.png", im), Error);
}

fs::path numbered(const fs::path& dir, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "f%d.png", k);
  return dir / name;
}

TEST(Frames, PngPoolWritesEveryFrame) {
  const auto d = fresh_dir("pool");
  {
    render::PngPool pool(2, 2);
    for (int k = 0; k < 7; ++k) pool.submit(numbered(d, k), pattern(64, 48, k));
    pool.finish();
    EXPECT_EQ(pool.written(), 7);
  }
  for (int k = 0; k < 7; ++k) EXPECT_EQ(load_png(numbered(d, k)).rgb, pattern(64, 48, k).rgb) << k;
}

TEST(Frames, PngPoolReportsAFailedWrite) {
  render::PngPool pool(1, 1);
  pool.submit("/nonexistent-dir-for-runout-test/x.png", pattern(8, 8, 0));
  EXPECT_THROW(pool.finish(), Error);
}

TEST(Frames, Mp4OfTenFramesIsReadable) {
  const auto d = fresh_dir("mp4");
  {
    render::VideoWriter v(d / "t.mp4", 320, 240, 10.0);
    for (int k = 0; k < 10; ++k) v.write(pattern(320, 240, k));
    EXPECT_THROW(v.write(pattern(32, 24, 0)), Error);  // another size
    v.close();
    EXPECT_EQ(v.frames(), 10);
  }
  EXPECT_EQ(probe(d / "t.mp4"), "h264,320,240,yuv420p,10");
}

TEST(Frames, MissingFfmpegIsAClearErrorAtStart) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent-runout-path", 1);
  EXPECT_TRUE(render::find_program("ffmpeg").empty());
  try {
    render::require_ffmpeg();
    ADD_FAILURE() << "require_ffmpeg did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::io);
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos);
  }
  snapshot::BoundedQueue<snapshot::SnapshotPtr> q(2);
  render::RecorderOptions o;
  o.out_dir = fresh_dir("noffmpeg");
  o.video = true;
  EXPECT_THROW(render::FrameRecorder(o, q), Error);  // before any frame
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(render::find_program("ffmpeg").empty());
}

TEST(Frames, RecorderWritesPngsAndVideosFromAQueue) {
  snapshot::BoundedQueue<snapshot::SnapshotPtr> q(2);
  render::RecorderOptions o;
  o.out_dir = fresh_dir("recorder");
  o.fields = {render::Field::vorticity, render::Field::speed};
  o.width = 320;
  o.height = 180;
  o.video = true;
  o.fps = 10.0;
  o.encoder_threads = 2;
  render::FrameRecorder rec(o, q);
  snapshot::SyntheticSpec spec;
  spec.grains = 500;
  spec.nx = 80;
  spec.ny = 20;
  for (int k = 0; k < 4; ++k) {
    auto s = std::make_shared<snapshot::Snapshot>(snapshot::synthetic(spec));
    s->t_tau = 0.5 * k;
    ASSERT_TRUE(q.push(std::move(s)));
  }
  q.close();
  rec.join();
  EXPECT_EQ(rec.frames(), 4);
  for (const char* f : {"vorticity", "speed"}) {
    for (int k = 0; k < 4; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "%s_%06d.png", f, k);
      const Image im = load_png(o.out_dir / "frames" / name);
      EXPECT_EQ(im.width, 320) << name;
      EXPECT_EQ(im.height, 180) << name;
    }
    EXPECT_EQ(probe(o.out_dir / (std::string(f) + ".mp4")), "h264,320,180,yuv420p,4") << f;
  }
  EXPECT_FALSE(fs::exists(o.out_dir / "frames" / "vorticity_000004.png"));
}
