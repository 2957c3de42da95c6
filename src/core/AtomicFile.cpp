#include "winnav/core/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <system_error>

#include "winnav/core/Error.h"

namespace winnav {

void syncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  WINNAV_CHECK(fd >= 0, path.string(), ": cannot open to sync: ", std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot sync a folder (EINVAL); the data itself was synced.
  WINNAV_CHECK(rc == 0 || err == EINVAL, path.string(), ": sync failed: ", std::strerror(err));
}

namespace {

// `write` fills `file` (replaced), every write and the close checked, the data synced; on any
// failure the file is removed and Error names it.
void writeSynced(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write) {
  auto discard = [&](const std::string& why) {
    std::error_code ec;
    std::filesystem::remove(file, ec);
    fail(file.string(), ": ", why);
  };
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    WINNAV_CHECK(out.good(), file.string(), ": cannot open for writing");
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(file, ec);
      throw;
    }
    out.flush();
    if (!out.good()) {
      out.close();
      discard("write failed (disk full?)");
    }
    out.close();
    if (out.fail()) discard("close failed (disk full?)");
  }
  try {
    syncFile(file);
  } catch (const Error& e) {
    discard(e.what());
  }
}

std::function<void(std::ostream&)> writerOf(std::string_view text) {
  return [text](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); };
}

}  // namespace

void writeFileSynced(const std::filesystem::path& file, std::string_view text) { writeSynced(file, writerOf(text)); }

void writeFileAtomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& write) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    WINNAV_CHECK(!ec, file.string(), ": cannot create its folder: ", ec.message());
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  try {
    writeSynced(tmp, write);
  } catch (const Error& e) {
    fail(e.what(), "; ", file.string(), " is unchanged");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail(tmp.string(), ": cannot rename it over the file: ", ec.message(), "; ", file.string(), " is unchanged");
  }
  if (file.has_parent_path()) syncFile(file.parent_path());
}

void writeFileAtomically(const std::filesystem::path& file, std::string_view text) {
  writeFileAtomically(file, writerOf(text));
}

}  // namespace winnav
