#pragma once
/// Files written so that a kill or a full disk never leaves a half-written file under the real
/// name: the text goes to "<file>.tmp", is checked, and only then renamed over `file`.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace winnav {

/// Writes `text` to `file` atomically (creating its parent folder): every write and the close
/// checked, the data synced to disk, then the rename and the folder synced. Throws Error
/// naming the file when it cannot be written; the temporary is removed and the old file, if
/// any, is left as it was.
void writeFileAtomically(const std::filesystem::path& file, std::string_view text);
/// The same with the contents streamed by `write`, for files too large to hold twice in memory.
/// An exception from `write` removes the temporary and passes through.
void writeFileAtomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write);

/// Writes `text` to `file` in place (replacing it): every write and the close checked, the data
/// synced to disk. Throws Error naming the file when it cannot be written, after removing it.
void writeFileSynced(const std::filesystem::path& file, std::string_view text);

/// fsync of a file or folder that exists; throws Error naming it when the sync fails.
void syncFile(const std::filesystem::path& path);

}  // namespace winnav
