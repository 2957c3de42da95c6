#pragma once
/// Files written so that a kill or a full disk never leaves a half-written file under the real
/// name: the text goes to "<file>.tmp", is checked, and only then renamed over `file`.
#include <filesystem>
#include <string>

namespace winnav {

/// Writes `text` to `file` atomically (creating its parent folder). Throws Error naming the
/// file when it cannot be written; the old file, if any, is then left as it was.
void writeFileAtomically(const std::filesystem::path& file, const std::string& text);

}  // namespace winnav
