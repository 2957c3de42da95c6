#pragma once
/// Logging: one spdlog logger per module, writing to stderr (library code never prints to
/// stdout; only the CLI does). Levels come from the environment variable WINNAV_LOG, either one
/// level for all ("debug") or per module ("info,sim=debug,io=warn"). Default: info.
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace winnav::log {

/// The logger of `module` ("io", "graph", "sim", ...), created on first use.
std::shared_ptr<spdlog::logger> get(const std::string& module);

}  // namespace winnav::log

#define WINNAV_LOG_DEBUG(module, ...) ::winnav::log::get(module)->debug(__VA_ARGS__)
#define WINNAV_LOG_INFO(module, ...) ::winnav::log::get(module)->info(__VA_ARGS__)
#define WINNAV_LOG_WARN(module, ...) ::winnav::log::get(module)->warn(__VA_ARGS__)
