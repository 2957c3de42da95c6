#include "Draw.h"

#include <opencv2/imgcodecs.hpp>

#include "winnav/core/Error.h"

namespace winnav::viz {

void writePng(const cv::Mat& img, const std::filesystem::path& png, const std::string& failure) {
  bool ok = false;
  std::string why;
  try {
    ok = cv::imwrite(png.string(), img);
  } catch (const cv::Exception& e) {
    why = std::string(": ") + e.what();
  }
  WINNAV_CHECK(ok, png.string(), ": ", failure, why);
}

}  // namespace winnav::viz
