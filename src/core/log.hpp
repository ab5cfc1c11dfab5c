// Minimal logging to stderr, with a global verbosity.
#pragma once
#include <string>

namespace runout::log {

enum class Level { quiet = 0, info = 1, debug = 2 };

void set_level(Level level);
Level level();
// one line to stderr, prefixed with "runout: "
void info(const std::string& line);
void debug(const std::string& line);
void warn(const std::string& line);

}  // namespace runout::log
