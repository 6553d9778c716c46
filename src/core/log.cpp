// Levelled logging to stderr, safe to call from several threads.
#include "sphflood/core/log.hpp"

#include <atomic>
#include <iostream>
#include <mutex>

namespace sphflood::log {
namespace {

std::atomic<Level> g_level{Level::kInfo};
std::mutex g_mutex;

void emit(Level at, std::string_view prefix, std::string_view message) {
  if (at < g_level.load()) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::cerr << prefix << message << '\n';
}

}  // namespace

void set_level(Level level) { g_level.store(level); }
Level level() { return g_level.load(); }

void debug(std::string_view message) { emit(Level::kDebug, "debug: ", message); }
void info(std::string_view message) { emit(Level::kInfo, "", message); }
void warning(std::string_view message) { emit(Level::kWarning, "warning: ", message); }
void error(std::string_view message) { emit(Level::kError, "error: ", message); }

}  // namespace sphflood::log
