#include "winnav/train/RoomClassifier.h"

#include "winnav/core/RoomTypes.h"

#include "ModelIo.h"

#include <torch/serialize.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "winnav/core/Error.h"
#include "winnav/models/ViewCnn.h"
#include "winnav/train/CnnTrainer.h"

namespace winnav::train {
namespace fs = std::filesystem;

struct RoomClassifier::Impl {
  models::ViewCnn net{nullptr};
  int32_t imageWidth = 0, imageHeight = 0;
};

namespace {

constexpr int32_t kHorizonFirst = 12, kHorizonViews = 12;
constexpr int64_t kPanoramasPerForward = 21;

}  // namespace

RoomClassifier RoomClassifier::load(const fs::path& modelPath, int32_t threads) {
  WINNAV_CHECK(threads >= 1, "RoomClassifier: threads must be >= 1, got ", threads);
  torch::set_num_threads(threads);
  auto impl = std::make_shared<Impl>();
  detail::SavedModel saved = detail::loadSavedModel(modelPath);
  impl->net = saved.net;
  impl->imageWidth = saved.imageWidth;
  impl->imageHeight = saved.imageHeight;
  return RoomClassifier(std::move(impl));
}

int32_t RoomClassifier::imageWidth() const { return impl_->imageWidth; }
int32_t RoomClassifier::imageHeight() const { return impl_->imageHeight; }

std::pair<std::string, double> RoomClassifier::classify(
    const std::vector<world::ViewImage>& views36) const {
  return classifyBatch({views36}).front();
}

std::vector<std::pair<std::string, double>> RoomClassifier::classifyBatch(
    const std::vector<std::vector<world::ViewImage>>& panoramas) const {
  const int32_t w = impl_->imageWidth, h = impl_->imageHeight;
  const size_t viewBytes = static_cast<size_t>(w) * h * 4;
  for (size_t p = 0; p < panoramas.size(); ++p) {
    WINNAV_CHECK(panoramas[p].size() == 36, "RoomClassifier: panorama ", p, " has ",
                 panoramas[p].size(), " views, expected 36");
    for (int32_t k = 0; k < kHorizonViews; ++k) {
      const world::ViewImage& v = panoramas[p][kHorizonFirst + k];
      WINNAV_CHECK(v.widthPx > 0 && v.heightPx > 0 &&
                       v.rgb.size() == static_cast<size_t>(v.widthPx) * v.heightPx * 3 &&
                       v.depthM.size() == static_cast<size_t>(v.widthPx) * v.heightPx,
                   "RoomClassifier: panorama ", p, " view ", kHorizonFirst + k,
                   " is empty or inconsistent");
    }
  }
  std::vector<std::pair<std::string, double>> out;
  out.reserve(panoramas.size());
  torch::NoGradGuard noGrad;
  std::vector<uint8_t> pixels;
  const int64_t total = static_cast<int64_t>(panoramas.size());
  for (int64_t b = 0; b < total; b += kPanoramasPerForward) {
    const int64_t count = std::min(kPanoramasPerForward, total - b);
    pixels.assign(static_cast<size_t>(count) * kHorizonViews * viewBytes, 0);
    for (int64_t p = 0; p < count; ++p) {
      for (int32_t k = 0; k < kHorizonViews; ++k) {
        detail::packViewForModel(panoramas[b + p][kHorizonFirst + k], w, h,
                 pixels.data() + (static_cast<size_t>(p) * kHorizonViews + k) * viewBytes);
      }
    }
    const torch::Tensor input =
        torch::from_blob(pixels.data(), {count * kHorizonViews, h, w, 4}, torch::kUInt8)
            .permute({0, 3, 1, 2})
            .to(torch::kFloat32)
            .div_(255.0f);
    models::ViewCnn net = impl_->net;
    const torch::Tensor prob = torch::softmax(net->forward(input).roomLogits, 1)
                                   .view({count, kHorizonViews, kNumRoomTypes})
                                   .mean(1)
                                   .contiguous();
    const float* pr = prob.data_ptr<float>();
    for (int64_t p = 0; p < count; ++p) {
      const float* row = pr + p * kNumRoomTypes;
      const int32_t best = static_cast<int32_t>(std::max_element(row, row + kNumRoomTypes) - row);
      out.emplace_back(roomTypeCodes()[best], static_cast<double>(row[best]));
    }
  }
  return out;
}

}  // namespace winnav::train
