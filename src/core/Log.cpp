#include "winnav/core/Log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>
#include <mutex>
#include <sstream>

namespace winnav::log {
namespace {

spdlog::level::level_enum levelFor(const std::string& module) {
  const char* env = std::getenv("WINNAV_LOG");
  spdlog::level::level_enum level = spdlog::level::info;
  if (env == nullptr) return level;
  std::stringstream items(env);
  std::string item;
  while (std::getline(items, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      level = spdlog::level::from_str(item);
    } else if (item.substr(0, eq) == module) {
      return spdlog::level::from_str(item.substr(eq + 1));
    }
  }
  return level;
}

}  // namespace

std::shared_ptr<spdlog::logger> get(const std::string& module) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  const std::string name = "winnav." + module;
  if (auto existing = spdlog::get(name)) return existing;
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  logger->set_level(levelFor(module));
  return logger;
}

}  // namespace winnav::log
