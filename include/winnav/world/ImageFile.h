#pragma once
// PNG files, written as every winnav file is: encoded in memory, then written atomically. libpng
// directly rather than OpenCV's imgcodecs, whose Debian build loads GDAL and some ninety other
// libraries at start-up (0.1 s for every `winnav` command, the lean ones included).
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace winnav::world {

/// PNG bytes of an 8-bit grey, BGR or BGRA image, or a 16-bit grey one (depth in mm). Throws
/// Error naming `what` for any other type.
std::string encodePng(const cv::Mat& image, const std::string& what);

/// Encodes `image` as PNG and writes it atomically. Throws Error "<file>: ..." for an extension
/// other than .png or an image type encodePng does not take; on a full disk the old file is
/// kept.
void writeImageFile(const cv::Mat& image, const std::filesystem::path& file);

/// An 8-bit BGR image from a PNG file (grey and alpha converted). Throws Error naming the file
/// when it cannot be read or is not a PNG.
cv::Mat readPngBgr(const std::filesystem::path& file);

}  // namespace winnav::world
