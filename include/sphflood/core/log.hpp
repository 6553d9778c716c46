// Minimal levelled logging to stderr; the CLI sets the level once (--quiet).
#pragma once

#include <string_view>

namespace sphflood::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kSilent = 4 };

void set_level(Level level);
Level level();

void debug(std::string_view message);
void info(std::string_view message);
void warning(std::string_view message);
void error(std::string_view message);

}  // namespace sphflood::log
