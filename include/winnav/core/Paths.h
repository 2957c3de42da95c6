#pragma once
/// Where winnav finds things it was not told about explicitly.
#include <filesystem>
#include <optional>

namespace winnav {

/// The shared real-data folder (holding mp3d/ and bert-base-uncased/): $WINNAV_SHARED_DATA if
/// set, else the build-time default (../shared/data beside the source tree). Empty optional when
/// that folder does not exist (tests then skip with a message).
std::optional<std::filesystem::path> sharedDataDir();

/// The source tree the binary was built from (for scripts such as bench/eval_networkx.py).
std::filesystem::path sourceDir();

}  // namespace winnav
