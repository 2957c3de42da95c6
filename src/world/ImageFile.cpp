#include "winnav/world/ImageFile.h"

#include <png.h>

#include <csetjmp>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"

namespace winnav::world {
namespace {

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}

void noFlush(png_structp) {}

}  // namespace

std::string encodePng(const cv::Mat& image, const std::string& what) {
  int colour = 0;
  switch (image.type()) {
    case CV_8UC1:
    case CV_16UC1: colour = PNG_COLOR_TYPE_GRAY; break;
    case CV_8UC3: colour = PNG_COLOR_TYPE_RGB; break;
    case CV_8UC4: colour = PNG_COLOR_TYPE_RGB_ALPHA; break;
    default: fail(what, ": cannot write image: type ", image.type(), " is not 8-bit grey/BGR/BGRA or 16-bit grey");
  }
  WINNAV_CHECK(!image.empty(), what, ": cannot write an empty image");
  const bool wide = image.depth() == CV_16U;
  std::string bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  WINNAV_CHECK(png != nullptr, what, ": cannot write image: libpng has no memory");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    fail(what, ": cannot write image: libpng failed");
  }
  png_set_write_fn(png, &bytes, appendBytes, noFlush);
  // Fast over small: the pictures are written often and read by people (OpenCV's default too).
  png_set_compression_level(png, 1);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               wide ? 16 : 8, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.channels() >= 3) png_set_bgr(png);  // OpenCV's channel order
  if (wide) png_set_swap(png);                 // PNG is big-endian, the Mat is not
  for (int r = 0; r < image.rows; ++r) png_write_row(png, image.ptr<png_byte>(r));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

void writeImageFile(const cv::Mat& image, const std::filesystem::path& file) {
  WINNAV_CHECK(file.extension() == ".png", file.string(), ": cannot write image: pictures are PNG, name the file *.png");
  writeFileAtomically(file, encodePng(image, file.string()));
}

cv::Mat readPngBgr(const std::filesystem::path& file) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  WINNAV_CHECK(png_image_begin_read_from_file(&image, file.c_str()) != 0, file.string(),
               ": cannot read the image (", image.message, ")");
  image.format = PNG_FORMAT_BGR;
  cv::Mat out(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC3);
  const bool ok = png_image_finish_read(&image, nullptr, out.data, static_cast<png_int_32>(out.step), nullptr) != 0;
  const std::string why = image.message;
  png_image_free(&image);
  WINNAV_CHECK(ok, file.string(), ": cannot read the image (", why, ")");
  return out;
}

}  // namespace winnav::world
