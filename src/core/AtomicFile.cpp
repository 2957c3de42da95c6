#include "winnav/core/AtomicFile.h"

#include <fstream>
#include <system_error>

#include "winnav/core/Error.h"

namespace winnav {

void writeFileAtomically(const std::filesystem::path& file, const std::string& text) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    WINNAV_CHECK(out.good(), tmp.string(), ": cannot open for writing");
    out << text;
    out.flush();
    if (!out.good()) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      fail(tmp.string(), ": write failed (disk full?); ", file.string(), " is unchanged");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  WINNAV_CHECK(!ec, file.string(), ": cannot replace it with ", tmp.string(), ": ", ec.message());
}

}  // namespace winnav
