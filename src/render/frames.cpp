#include "render/frames.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stb_image_write.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "core/log.hpp"

extern char** environ;

namespace runout::render {

namespace {

void set_png_level() {
  // stb reads this global on every call: set it once, before any encoder thread runs
  static std::once_flag once;
  // no per-row filter: rendered frames are mostly flat colour, where "none" compresses as
  // well as stb's five-way filter search (smaller here) at half the encoding time
  std::call_once(once, [] {
    stbi_write_png_compression_level = kPngLevel;
    stbi_write_force_png_filter = 0;
  });
}

void append(void* ctx, void* data, int size) {
  auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
  const auto* p = static_cast<const std::uint8_t*>(data);
  v->insert(v->end(), p, p + size);
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& im) {
  set_png_level();
  std::vector<std::uint8_t> out;
  out.reserve(im.rgb.size() / 2);
  if (!stbi_write_png_to_func(&append, &out, im.width, im.height, 3, im.rgb.data(), im.width * 3))
    throw io_error("PNG encoding failed");
  return out;
}

void write_png(const std::filesystem::path& path, const Image& im) {
  const auto bytes = encode_png(im);
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw io_error("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw io_error("cannot rename " + tmp + " to " + path.string() + ": " + ec.message());
}

PngPool::PngPool(int threads, std::size_t capacity) : queue_(capacity) {
  set_png_level();
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { work(); });
}

PngPool::~PngPool() {
  try {
    finish();
  } catch (const std::exception& e) {
    log::warn(std::string("PNG writer: ") + e.what());
  }
}

void PngPool::submit(std::filesystem::path path, Image im) {
  {
    std::lock_guard lock(m_);
    if (error_) std::rethrow_exception(error_);
  }
  if (!queue_.push(Job{std::move(path), std::move(im)})) throw io_error("PNG writer: submit after finish");
}

void PngPool::work() {
  snapshot::background_priority();
  while (auto job = queue_.pop()) {
    try {
      write_png(job->path, job->image);
      std::lock_guard lock(m_);
      ++written_;
    } catch (...) {
      std::lock_guard lock(m_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void PngPool::finish() {
  queue_.close();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  std::lock_guard lock(m_);
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

long PngPool::written() const {
  std::lock_guard lock(m_);
  return written_;
}

std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    const std::string dir = end > start ? p.substr(start, end - start) : ".";
    const std::string full = dir + "/" + name;
    if (access(full.c_str(), X_OK) == 0 && !std::filesystem::is_directory(full)) return full;
    start = end + 1;
  }
  return "";
}

void require_ffmpeg() {
  if (find_program("ffmpeg").empty())
    throw io_error("video output needs the ffmpeg program, which is not on PATH (Debian: apt-get install ffmpeg; "
                   "or run without video)");
}

VideoWriter::VideoWriter(const std::filesystem::path& mp4, int width, int height, double fps)
    : path_(mp4), width_(width), height_(height) {
  const std::string ffmpeg = find_program("ffmpeg");
  if (ffmpeg.empty()) require_ffmpeg();
  signal(SIGPIPE, SIG_IGN);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw io_error(std::string("cannot create a pipe to ffmpeg: ") + std::strerror(errno));
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const std::string rate = std::to_string(fps);
  const std::string out = mp4.string();
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                                   "-pix_fmt", "rgb24", "-s", size, "-r", rate, "-i", "pipe:0", "-an",
                                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset",
                                   "veryfast", "-crf", "18", "-pix_fmt", "yuv420p", "-movflags", "+faststart", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);  // dup2 clears O_CLOEXEC on stdin
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    throw io_error("cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  fd_ = fds[1];
  pid_ = pid;
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    log::warn(std::string("video writer: ") + e.what());
  }
}

void VideoWriter::write(const Image& im) {
  if (fd_ < 0) throw io_error("video " + path_.string() + ": write after close");
  if (im.width != width_ || im.height != height_)
    throw io_error("video " + path_.string() + ": frame size differs from the first frame");
  const std::uint8_t* p = im.rgb.data();
  std::size_t left = im.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      close();
      throw io_error("video " + path_.string() + ": ffmpeg stopped reading frames (" + why + ")");
    }
    p += n;
    left -= std::size_t(n);
  }
  ++frames_;
}

void VideoWriter::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ > 0) {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw io_error("ffmpeg failed writing " + path_.string() + " (exit status " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
}

}  // namespace runout::render
