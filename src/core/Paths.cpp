#include "winnav/core/Paths.h"

#include <cstdlib>

namespace winnav {

std::optional<std::filesystem::path> sharedDataDir() {
  std::filesystem::path dir = WINNAV_DEFAULT_DATA_DIR;
  if (const char* env = std::getenv("WINNAV_SHARED_DATA")) dir = env;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir / "mp3d", ec)) return std::nullopt;
  return std::filesystem::weakly_canonical(dir);
}

std::filesystem::path sourceDir() { return WINNAV_SOURCE_DIR; }

}  // namespace winnav
