#include "core/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace runout::log {
namespace {
std::atomic<Level> g_level{Level::info};
std::mutex g_mutex;
void emit(const char* prefix, const std::string& line) {
  std::lock_guard lock(g_mutex);
  std::fprintf(stderr, "runout: %s%s\n", prefix, line.c_str());
}
}  // namespace

void set_level(Level l) { g_level = l; }
Level level() { return g_level; }
void info(const std::string& line) {
  if (g_level >= Level::info) emit("", line);
}
void debug(const std::string& line) {
  if (g_level >= Level::debug) emit("", line);
}
void warn(const std::string& line) { emit("warning: ", line); }

}  // namespace runout::log
