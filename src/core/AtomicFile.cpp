#include "winnav/core/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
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

void writeFileSynced(const std::filesystem::path& file, std::string_view text) {
  auto discard = [&](const std::string& why) {
    std::error_code ec;
    std::filesystem::remove(file, ec);
    fail(file.string(), ": ", why);
  };
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    WINNAV_CHECK(out.good(), file.string(), ": cannot open for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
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

void writeFileAtomically(const std::filesystem::path& file, std::string_view text) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    WINNAV_CHECK(!ec, file.string(), ": cannot create its folder: ", ec.message());
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  try {
    writeFileSynced(tmp, text);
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

}  // namespace winnav
