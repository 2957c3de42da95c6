#pragma once
/// Reading input text with a size limit that holds for any kind of file: a regular file, a
/// pipe or a device such as /dev/zero (whose size the file system cannot tell). Past the limit
/// the reader stops and throws Error naming the file, instead of growing until memory runs out.
#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>

namespace winnav {

/// The largest whole text input winnav reads (the largest real one, an R2R split, is ~4 MB).
constexpr uint64_t kMaxInputBytes = uint64_t{1} << 30;
/// The longest line of a line-based input (a TSV feature row of 36 × 2048 floats in base64 is
/// ~400 kB).
constexpr size_t kMaxLineBytes = size_t{64} << 20;

/// The whole of `file`, at most maxBytes. Throws Error naming the file when it cannot be opened
/// or read, or holds more (a regular file is refused by its size, before reading).
std::string readTextBounded(const std::filesystem::path& file, uint64_t maxBytes = kMaxInputBytes);

/// std::getline that throws Error ("<where>: line N is longer than ... bytes") once a line
/// passes maxBytes; `lineNo` is the number of the line being read, for the message.
bool getLineBounded(std::istream& in, std::string& line, const std::string& where, size_t lineNo,
                    size_t maxBytes = kMaxLineBytes);

}  // namespace winnav
