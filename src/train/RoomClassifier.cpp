#include "winnav/train/RoomClassifier.h"

#include <torch/serialize.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "winnav/core/Error.h"
#include "winnav/models/ViewCnn.h"
#include "winnav/train/CnnTrainer.h"

namespace winnav::train {
namespace fs = std::filesystem;
using Json = nlohmann::json;

struct RoomClassifier::Impl {
  models::ViewCnn net{nullptr};
  int32_t imageWidth = 0, imageHeight = 0;
};

namespace {

constexpr int32_t kHorizonFirst = 12, kHorizonViews = 12;
constexpr int64_t kPanoramasPerForward = 21;

// The CnnTrainer image pipeline: area downsampling, 4 uint8 channels (R, G, B, depth/10 m).
void packView(const world::ViewImage& view, int32_t w, int32_t h, uint8_t* dst) {
  cv::Mat rgb(view.heightPx, view.widthPx, CV_8UC3, const_cast<uint8_t*>(view.rgb.data()));
  cv::Mat depth(view.heightPx, view.widthPx, CV_32FC1, const_cast<float*>(view.depthM.data()));
  cv::Mat smallRgb, smallDepth;
  cv::resize(rgb, smallRgb, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(depth, smallDepth, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  for (int32_t v = 0; v < h; ++v) {
    const uint8_t* c = smallRgb.ptr<uint8_t>(v);
    const float* d = smallDepth.ptr<float>(v);
    for (int32_t u = 0; u < w; ++u) {
      uint8_t* out = dst + (static_cast<size_t>(v) * w + u) * 4;
      out[0] = c[3 * u], out[1] = c[3 * u + 1], out[2] = c[3 * u + 2];
      const float scaled = std::clamp(d[u] / 10.0f, 0.0f, 1.0f);
      out[3] = static_cast<uint8_t>(std::lround(scaled * 255.0f));
    }
  }
}

}  // namespace

RoomClassifier RoomClassifier::load(const fs::path& modelPath, int32_t threads) {
  WINNAV_CHECK(threads >= 1, "RoomClassifier: threads must be >= 1, got ", threads);
  torch::set_num_threads(threads);
  const fs::path sidecar = modelPath.string() + ".json";
  std::ifstream in(sidecar);
  WINNAV_CHECK(in.good(), sidecar.string(), ": cannot open the model's sidecar");
  auto impl = std::make_shared<Impl>();
  try {
    const Json doc = Json::parse(in);
    const Json& o = doc.at("options");
    const Json& c = doc.at("config");
    impl->net = models::ViewCnn(models::ViewCnnOptions{}
                                    .inChannels(o.at("inChannels").get<int64_t>())
                                    .featureDim(o.at("featureDim").get<int64_t>())
                                    .numRoomTypes(o.at("numRoomTypes").get<int64_t>())
                                    .numObjectClasses(o.at("numObjectClasses").get<int64_t>())
                                    .width(o.at("width").get<int64_t>())
                                    .numBlocks(o.at("numBlocks").get<int64_t>())
                                    .stemStride(o.at("stemStride").get<int64_t>())
                                    .dropout(o.at("dropout").get<double>()));
    impl->imageWidth = c.at("imageWidth").get<int32_t>();
    impl->imageHeight = c.at("imageHeight").get<int32_t>();
  } catch (const Json::exception& e) {
    fail(sidecar.string(), ": ", e.what());
  }
  WINNAV_CHECK(impl->net->options().inChannels() == 4 &&
                   impl->net->options().numRoomTypes() == kNumRoomClasses,
               sidecar.string(), ": options: not a 4-channel, 30-room ViewCnn");
  WINNAV_CHECK(fs::exists(modelPath), modelPath.string(), ": model file is missing");
  try {
    torch::load(impl->net, modelPath.string());
  } catch (const c10::Error& e) {
    fail(modelPath.string(), ": cannot load the model: ", e.what_without_backtrace());
  }
  impl->net->eval();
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
        packView(panoramas[b + p][kHorizonFirst + k], w, h,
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
                                   .view({count, kHorizonViews, kNumRoomClasses})
                                   .mean(1)
                                   .contiguous();
    const float* pr = prob.data_ptr<float>();
    for (int64_t p = 0; p < count; ++p) {
      const float* row = pr + p * kNumRoomClasses;
      const int32_t best = static_cast<int32_t>(std::max_element(row, row + kNumRoomClasses) - row);
      out.emplace_back(roomClassCodes()[best], static_cast<double>(row[best]));
    }
  }
  return out;
}

}  // namespace winnav::train
