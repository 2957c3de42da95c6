#pragma once
// Helpers the viz drawings share (private to src/viz).
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "winnav/viz/RoomColours.h"
#include "winnav/world/ImageFile.h"

namespace winnav::viz {

// OpenCV wants BGR; viz writes colours RGB.
inline cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }
inline cv::Scalar rgb(int r, int g, int b) { return cv::Scalar(b, g, r); }

}  // namespace winnav::viz
