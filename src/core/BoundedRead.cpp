#include "winnav/core/BoundedRead.h"

#include <array>
#include <fstream>

#include "winnav/core/Error.h"

namespace winnav {

std::string readTextBounded(const std::filesystem::path& file, uint64_t maxBytes) {
  std::ifstream in(file, std::ios::binary);
  WINNAV_CHECK(in.good(), file.string(), ": cannot open file");
  std::string text;
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);  // a regular file: refused or one allocation
  WINNAV_CHECK(ec || size <= maxBytes, file.string(), ": file is ", size, " bytes, more than the ", maxBytes,
               " a winnav input may have");
  if (!ec) text.reserve(static_cast<size_t>(size));
  std::array<char, 1 << 16> chunk;
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<uint64_t>(in.gcount());
    WINNAV_CHECK(text.size() + n <= maxBytes, file.string(), ": more than ", maxBytes,
                 " bytes, more than a winnav input may have");
    text.append(chunk.data(), static_cast<size_t>(n));
  }
  WINNAV_CHECK(in.eof(), file.string(), ": read failed");
  return text;
}

bool getLineBounded(std::istream& in, std::string& line, const std::string& where, size_t lineNo, size_t maxBytes) {
  line.clear();
  std::istream::sentry ok(in, true);
  if (!ok) return false;
  std::streambuf* buf = in.rdbuf();
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(line.empty() ? std::ios::eofbit | std::ios::failbit : std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n') return true;
    WINNAV_CHECK(line.size() < maxBytes, where, ": line ", lineNo, " is longer than ", maxBytes, " bytes");
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace winnav
