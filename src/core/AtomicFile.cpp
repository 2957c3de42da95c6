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

void writeFileAtomically(const std::filesystem::path& file, const std::string& text) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path tmp = file.string() + ".tmp";
  auto discard = [&](const std::string& why) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    fail(tmp.string(), ": ", why, "; ", file.string(), " is unchanged");
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    WINNAV_CHECK(out.good(), tmp.string(), ": cannot open for writing");
    out << text;
    out.flush();
    if (!out.good()) {
      out.close();
      discard("write failed (disk full?)");
    }
    out.close();
    if (out.fail()) discard("close failed (disk full?)");
  }
  try {
    syncFile(tmp);
  } catch (const Error& e) {
    discard(e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) discard("cannot rename it over the file: " + ec.message());
  if (file.has_parent_path()) syncFile(file.parent_path());
}

}  // namespace winnav
