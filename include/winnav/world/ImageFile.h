#pragma once
// Images written as every winnav file is: encoded in memory, then written atomically.
#include <filesystem>
#include <opencv2/core.hpp>

namespace winnav::world {

/// Encodes `image` by the extension of `file` (.png, .jpg) and writes it atomically. Throws
/// Error "<file>: cannot write image[: OpenCV's reason]"; on a full disk the old file is kept.
void writeImageFile(const cv::Mat& image, const std::filesystem::path& file);

}  // namespace winnav::world
