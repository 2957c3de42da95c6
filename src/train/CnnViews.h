#pragma once
// The CNN trainer's data (internal to winnav_train): the houses of a split with the viewpoints
// to render, and their views rendered, downsampled and labelled in memory.
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/train/CnnTrainer.h"
#include "winnav/world/Renderer.h"

namespace winnav::train::cnn {

/// One house with the viewpoints to render.
struct HouseViews {
  world::House house;
  std::vector<world::SceneViewpoint> viewpoints;
  std::vector<int32_t> ownRoomClass;  // from regions/vp2room_label.json, −1 when unlabelled
};

/// Rendered views in memory: pixels [N, H, W, 4] uint8 (R, G, B, depth/10·255) and labels.
struct ViewSet {
  int32_t width = 0, height = 0;
  int64_t size = 0;
  std::vector<uint8_t> pixels;
  std::vector<int64_t> room;      // [N], −1 = no label
  std::vector<float> objects;     // [N, 42]
  std::vector<int64_t> panorama;  // [N] panorama index
  std::vector<int64_t> panoramaRoom;  // [P] own room class, −1 = unlabelled
  std::vector<float> centreDepthM;    // [N] median depth of the centre 5×5 (render size)
};

/// The scans of `split` in scans.txt order (so "the first N houses" is well defined).
std::vector<std::string> splitScans(const io::DatasetPaths& paths, const std::string& split);
/// One house of a procedural root with its viewpoints (labels: the viewpoints' own room classes).
HouseViews loadHouseViews(const io::DatasetPaths& paths, const io::RoomLabels* labels, const std::string& scan);
/// The first `maxHouses` houses of `split` (0: all).
std::vector<HouseViews> loadSplit(const io::DatasetPaths& paths, const io::RoomLabels& labels,
                                  const std::string& split, int32_t maxHouses);
/// Downsamples one rendered view into 4 uint8 channels of `w`×`h` at `dst`.
void packView(const world::ViewImage& view, int32_t w, int32_t h, uint8_t* dst);
/// Median depth of the centre 5×5 pixels of a rendered view, metres.
float centreMedianDepth(const world::ViewImage& view);
/// Renders the given views (indices into 0..35) of every viewpoint of `houses`.
ViewSet renderViews(const std::vector<HouseViews>& houses, const std::vector<int32_t>& viewIndices, int32_t width,
                    int32_t height, bool withLabels, int32_t threads, const ProgressFn& progress,
                    const std::string& what);
/// `count` horizon views spread evenly over the 12 headings.
std::vector<int32_t> horizonViews(int32_t count);
/// [B, 4, H, W] float of the views `index` (int64 [B]) of `set`.
torch::Tensor batchInput(const ViewSet& set, const torch::Tensor& index);

}  // namespace winnav::train::cnn
